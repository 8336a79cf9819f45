"""The well path as a result: the station table and the plan, vertical-section and 3D views
(``dsfem well``; the maths is dsfem.model.well, docs/theory/wells.md)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dsfem.io.plots import _pyplot, save
from dsfem.io.results import Result, output_dir, write_json
from dsfem.model.units import display_factor
from dsfem.model.well import WellPath, path_of

#: keys of WellSurvey.to_dict()["stations"]: (unit, meaning)
STATION_COLUMNS = {
    "md_m": ("m", "measured depth"),
    "inclination_deg": ("deg", "inclination from vertical"),
    "azimuth_deg": ("deg", "azimuth from north, clockwise"),
    "tvd_m": ("m", "true vertical depth"),
    "north_m": ("m", "north of the surface location"),
    "east_m": ("m", "east of the surface location"),
    "dls_deg_per_30m": ("deg/30 m", "dogleg severity of the course ending at the station"),
}


@dataclass
class WellSurvey(Result):
    """The config's well path (a WellPath: the survey stations with their minimum-curvature
    positions, tangents and doglegs) and its title. to_dict() is ``dsfem well --json`` (the
    stations in SI, STATION_COLUMNS); table() the printed table in SI or field units; write(dir)
    writes well.json, well.csv and the plan / vertical-section and 3D figures."""

    title: str
    path: WellPath = field(repr=False)
    samples: int = 400

    @property
    def columns(self):
        return dict(STATION_COLUMNS)

    #: its files go into the folder's manifest (the torque & drag section shows its figures)
    kind = "well"

    def to_dict(self) -> dict:
        return {"stations": self.path.table()}

    def table(self, units: str = "si") -> str:
        """The station table as text, in SI (m, °/30 m) or field units (ft, °/100 ft)."""
        fl, ll = display_factor("length", units)
        fd, ld = display_factor("dls", units)
        p = self.path
        head = (f"{'MD':>10} {'inc':>7} {'azi':>7} {'TVD':>10} {'north':>10} {'east':>10} {'DLS':>8}\n"
                f"{'(' + ll + ')':>10} {'(deg)':>7} {'(deg)':>7} {'(' + ll + ')':>10} {'(' + ll + ')':>10} "
                f"{'(' + ll + ')':>10} {'(' + ld + ')':>8}")
        rows = [head]
        pos = p.position_at_stations
        for i in range(len(p.md)):
            rows.append(f"{p.md[i] * fl:10.2f} {np.degrees(p.inclination[i]):7.2f} "
                        f"{np.degrees(p.azimuth[i]):7.2f} {pos[i, 2] * fl:10.2f} {pos[i, 0] * fl:10.2f} "
                        f"{pos[i, 1] * fl:10.2f} {p.dogleg_severity[i] * fd:8.2f}")
        return "\n".join(rows)

    def _sampled(self):
        s = np.union1d(np.linspace(0.0, self.path.total_depth, self.samples), self.path.md)
        return s, self.path.position(s)

    def plot(self, ax=None, units: str = "si"):
        """Plan view (east against north) and vertical section (TVD against the horizontal
        displacement along the closure azimuth), side by side."""
        plt = _pyplot()
        if ax is not None:
            axes = list(ax)
            fig = axes[0].figure
        else:
            fig = plt.figure(figsize=(11, 5.5), layout="constrained")
            axes = fig.subplots(1, 2)
        fl, ll = display_factor("length", units)
        s, pos = self._sampled()
        st = self.path.position_at_stations
        axes[0].plot(pos[:, 1] * fl, pos[:, 0] * fl)
        axes[0].plot(st[:, 1] * fl, st[:, 0] * fl, "k.", ms=4, label="stations")
        axes[0].set_xlabel(f"east ({ll})")
        axes[0].set_ylabel(f"north ({ll})")
        axes[0].set_aspect("equal", adjustable="datalim")
        axes[0].set_title("plan view")
        axes[0].legend(fontsize=8)
        closure = np.arctan2(st[-1, 1], st[-1, 0]) if np.hypot(st[-1, 0], st[-1, 1]) > 0 else 0.0
        vs = pos[:, 0] * np.cos(closure) + pos[:, 1] * np.sin(closure)
        vs_st = st[:, 0] * np.cos(closure) + st[:, 1] * np.sin(closure)
        axes[1].plot(vs * fl, pos[:, 2] * fl)
        axes[1].plot(vs_st * fl, st[:, 2] * fl, "k.", ms=4)
        axes[1].invert_yaxis()
        axes[1].set_aspect("equal", adjustable="datalim")
        axes[1].set_xlabel(f"vertical section along {np.degrees(closure) % 360:.1f}° ({ll})")
        axes[1].set_ylabel(f"TVD ({ll})")
        axes[1].set_title("vertical section")
        fig.suptitle(self.title)
        return fig

    def plot_3d(self, units: str = "si"):
        """The path in 3D (east, north, TVD down)."""
        plt = _pyplot()
        fig = plt.figure(figsize=(7, 7), layout="constrained")
        ax = fig.add_subplot(projection="3d")
        fl, ll = display_factor("length", units)
        _, pos = self._sampled()
        ax.plot(pos[:, 1] * fl, pos[:, 0] * fl, -pos[:, 2] * fl)
        ax.set_xlabel(f"east ({ll})")
        ax.set_ylabel(f"north ({ll})")
        ax.set_zlabel(f"−TVD ({ll})")
        ax.set_title(self.title)
        return fig

    def figures(self, units: str = "si") -> dict:
        return {"well_path": self.plot(units=units), "well_3d": self.plot_3d(units=units)}

    def write(self, out_dir, units: str = "si") -> list[Path]:
        """well.json (to_dict), well.csv (the stations, SI) and the two figures."""
        out = output_dir(out_dir)
        table = self.path.table()
        keys = list(table)
        lines = [",".join(keys)] + [",".join(repr(float(table[k][i])) for k in keys)
                                    for i in range(len(table["md_m"]))]
        (out / "well.csv").write_text("\n".join(lines) + "\n")
        figs = [save(fig, out / f"{name}.png") for name, fig in self.figures(units).items()]
        return [write_json(out / "well.json", self.to_dict()), out / "well.csv"] + figs


def well_survey(config) -> WellSurvey:
    """The config's well path (survey stations, or its straight hole) as a result."""
    return WellSurvey(config.title, path_of(config))
