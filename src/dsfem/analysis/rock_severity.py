"""Stick-slip and bit-bounce severity with the regenerative bit, and recommendations
(docs/guide/regenerative_bit.md, docs/theory/regenerative_bit.md).

    res = rock_sweep(config, [10, 20, 40], [60, 120], "constant_speed", "out/rgd",
                     compare_law="paper")
    rec = rock_recommend(config, ["constant_speed", "soft"], [10, 20, 40], [60, 120], "out/rec")

The map's first axis is the config's feed: the rate of penetration (``rop_m_per_h``, m/h) when
the bit is fed at a rate (top.feed = "rate", or bit.axial = "fixed"), the weight on bit
(``wob_n``, N) under a constant hook load (top.feed = "weight"). The other quantity of each
point is that of steady drilling there, W0 = ζ ε a d + σ a l with d = 2π V/Ω. A rate-fed point
is simulated with bit.wob set to its steady WOB (the string's static tension is that of steady
drilling there). Each point is a simulation of the full axial-torsional model
(dsfem.analysis.stickslip.simulate) run by the sweep engine (dsfem.distributed.engine: durable
per-point records, resume, a lock per folder, Ctrl-C keeps what finished), as the
velocity-weakening maps of dsfem.analysis.severity are.

Metrics per point: those of the velocity-weakening maps (SSI, stick fraction, ...), and
``bounce_fraction``, the share of the metrics window in which the depth of cut is zero (the bit
off the rock). The linear map beside them is the delay system's (dsfem.analysis.delay_stability).

Criterion (the velocity-weakening maps' one, with bit bounce): a point is *free* when its
simulation finished, the bit never stuck in the window (stick_fraction = 0), SSI < ``ssi_max``,
the bit never left the rock (bounce_fraction = 0) and, with a top drive, the motor stayed below
its torque limit. The *envelope* at an RPM is the largest axis value reached from the grid's
lowest upwards through free points only; the *recommended point* is the point inside the
envelope with the largest rate of penetration of steady drilling (the axis itself for a rate-fed
bit; V = Ω (W0 − σ a l)/(2π ζ ε a) under a constant hook load: with this law the rate follows
from the weight and speed, no drill-off proxy is needed).

The comparison (``compare_law``): the same string with a velocity-weakening [bit.friction] law
(its default parameters) in place of [bit.rock], simulated at the same points: the same table
speed and the same weight on bit, the steady WOB of the regenerative point. Both maps then share
their axes, so a user sees what each law predicts at the same operating point.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from dsfem.analysis import delay_stability as ds
from dsfem.analysis.severity import (METRIC_COLUMNS, SEVERITY_COLUMNS, SweepSettings,
                                     bottom_up_envelope, config_digest, controller_list,
                                     point_task, warm_up)
from dsfem.distributed import engine
from dsfem.errors import InputError, RangeError
from dsfem.io.plots import (RockEnvelopeData, RockSeverityData, plot_law_comparison,
                            plot_rock_envelopes, plot_rock_severity)
from dsfem.io.results import ReportSpec, Result, Row, json_number, json_ready, output_dir, write_json
from dsfem.laws.control import with_controller
from dsfem.model.config import Config, config_from_dict
from dsfem.model.drillstring import Model
from dsfem.model.options import ALL_CONTROLLERS, FRICTION_LAWS, MAX_RPM

#: the map's first axis by feed: name -> (unit, meaning)
AXES = {"rop_m_per_h": ("m/h", "rate of penetration of steady drilling"),
        "wob_n": ("N", "weight on bit W0 (the constant hook load's)")}
#: the delay-stability boundary on the SSI map: a BOUNDARY_GRID x BOUNDARY_GRID delay map
BOUNDARY_GRID = 24
#: metrics the regenerative points add to the velocity-weakening maps' (severity.csv columns)
ROCK_METRICS = {
    "bounce_fraction": ("-", "share of the window with the depth of cut zero (bit off the rock)"),
    "depth_of_cut_mean_m": ("m", "mean depth of cut per revolution in the window"),
    "rop_mean_m_per_h": ("m/h", "mean rate of penetration of the bit in the window"),
    "steady_wob_n": ("N", "WOB of steady drilling at the point (the weight the point is simulated at)"),
    "steady_rop_m_per_h": ("m/h", "rate of penetration of steady drilling at the point"),
}
ROCK_METRIC_COLUMNS = METRIC_COLUMNS[:-2] + list(ROCK_METRICS) + METRIC_COLUMNS[-2:]


def rock_axis(config) -> str:
    """The first axis of a [bit.rock] config's maps: "wob_n" under a constant hook load
    (top.feed = "weight"), else "rop_m_per_h"."""
    return "wob_n" if getattr(config.top, "feed", None) == "weight" else "rop_m_per_h"


def steady_wob(rock, rop_m_per_h: float, rpm: float) -> float:
    """WOB of steady drilling (N) at ``rop_m_per_h`` (m/h) and ``rpm`` (rev/min):
    W0 = ζ ε a d + σ a l, d = 2π V/Ω."""
    depth = 2 * math.pi * (rop_m_per_h / 3600.0) / (rpm * math.pi / 30)
    return float(rock.cutting_ratio * rock.intrinsic_specific_energy * rock.radius * depth
                 + rock.wear_flat_weight)


def steady_rop(rock, wob: float, rpm: float) -> float:
    """Rate of penetration of steady drilling (m/h) at ``wob`` (N) and ``rpm`` (rev/min),
    V = Ω (W0 − σ a l)/(2π ζ ε a); 0 when W0 <= σ a l (the bit does not cut)."""
    depth = max(wob - rock.wear_flat_weight, 0.0) / (
        rock.cutting_ratio * rock.intrinsic_specific_energy * rock.radius)
    return float(rpm * math.pi / 30 * depth / (2 * math.pi) * 3600.0)


def check_rock_grid(config, values, rpm) -> tuple[np.ndarray, np.ndarray]:
    """The grid of a [bit.rock] map, sorted: axis values (rop m/h > 0 and < 10 000, or wob N >
    σ a l, the wear-flat force) and rpm (> 0, < MAX_RPM), no repeats. One-line RangeError naming
    the field and its range."""
    axis = rock_axis(config)
    name, unit = ("rop_m_per_h", "m/h") if axis == "rop_m_per_h" else ("wob", "N")
    try:
        values = np.atleast_1d(np.asarray(values, dtype=float))
        rpm = np.atleast_1d(np.asarray(rpm, dtype=float))
    except (TypeError, ValueError):
        raise RangeError(f"{name}, rpm: must be lists of numbers ({unit}, rev/min)", name) from None
    for field, v, u in ((name, values, unit), ("rpm", rpm, "rev/min")):
        if v.ndim != 1 or v.size < 1:
            raise RangeError(f"{field}: must be one or more numbers ({u})", field)
        if not np.all(np.isfinite(v)):
            raise RangeError(f"{field}: values must be finite numbers ({u})", field, rule="finite")
        if np.unique(v).size != v.size:
            raise RangeError(f"{field}: values must not repeat", field, rule="unique")
    if np.any(rpm <= 0) or np.any(rpm >= MAX_RPM):
        raise RangeError(f"rpm: values must be > 0 and < {MAX_RPM:g} rev/min", "rpm", rule="below",
                         bound=MAX_RPM, unit="rev/min")
    if axis == "rop_m_per_h":
        if np.any(values <= 0) or np.any(values >= 1e4):
            raise RangeError("rop_m_per_h: values must be > 0 and < 10000 m/h", name,
                             rule="positive", unit=unit)
    else:
        flat = config.bit.rock.wear_flat_weight
        if np.any(values <= flat):
            raise RangeError(f"wob: values must be > the wear-flat force sigma a l = {flat:.6g} N "
                             "(else the bit does not cut)", name, rule="minimum", bound=flat, unit="N")
    return np.sort(values), np.sort(rpm)


def velocity_weakening_config(config, law: str):
    """The same string with the velocity-weakening ``law`` ([bit.friction], its default
    parameters) in place of [bit.rock] (top.feed and bit.rop_m_per_h dropped)."""
    if law not in FRICTION_LAWS:
        raise InputError(f"compare_law = {law!r}: must be one of {', '.join(FRICTION_LAWS)}")
    d = config.to_dict()
    d["bit"] = {k: v for k, v in d["bit"].items() if k not in ("rock", "rop_m_per_h")}
    d["bit"]["friction"] = {"law": law}
    d["top"] = {k: v for k, v in d["top"].items() if k != "feed"}
    return config_from_dict(d)


def rock_point_config(config, axis_value: float, rpm: float, controller: str):
    """The config of one point: the table speed, the axis value and the steady WOB there (a
    rate-fed bit: bit.rop_m_per_h and bit.wob = its steady WOB; weight-fed: bit.wob)."""
    axis = rock_axis(config)
    if axis == "wob_n":
        cfg = config.with_bit(wob=float(axis_value))
    else:
        cfg = config.with_bit(rop_m_per_h=float(axis_value),
                              wob=steady_wob(config.bit.rock, float(axis_value), float(rpm)))
    return with_controller(cfg.with_top(rpm=float(rpm)), controller)


def rock_point_task(point: dict, config: dict, settings: dict, law: str = "rgd") -> dict:
    """One point of a regenerative map (runs on a Dask worker): the velocity-weakening maps'
    point (dsfem.analysis.severity.point_task) at the point's steady WOB, with the bit-bounce
    metrics; law: "rgd" (the config's [bit.rock]) or a velocity-weakening law simulated at the
    same WOB and speed."""
    cfg = config_from_dict(config)
    rock = cfg.bit.rock
    axis = rock_axis(cfg)
    rpm = float(point["rpm"])
    if axis == "wob_n":
        wob = float(point["wob_n"])
        rop = steady_rop(rock, wob, rpm)
    else:
        rop = float(point["rop_m_per_h"])
        wob = steady_wob(rock, rop, rpm)
        if law == "rgd":
            cfg = cfg.with_bit(rop_m_per_h=rop)
    if law != "rgd":
        cfg = velocity_weakening_config(cfg, law)
    m = point_task({"wob_n": wob, "rpm": rpm, "controller": point["controller"]}, cfg.to_dict(),
                   settings)
    m["steady_wob_n"], m["steady_rop_m_per_h"] = wob, rop
    return m


def _is_free(metrics: dict, ssi_max: float) -> bool:
    ssi = metrics.get("ssi")
    return (ssi is not None and ssi < ssi_max and metrics.get("stick_fraction") == 0.0
            and not metrics.get("bounce_fraction") and not metrics.get("torque_limited", False))


@dataclass
class RockSeverityMap(Result):
    """Stick-slip and bit-bounce severity of the regenerative bit (or, ``law`` a
    velocity-weakening law, of the same string at the same points) over the config's axis x rpm
    (rock_sweep).

    axis: "rop_m_per_h" or "wob_n"; values (nv,) in its unit and rpm (nr,) rev/min: the grid;
    records: the sweep engine's record of every point (row-major, axis outer); ssi,
    stick_fraction, bounce_fraction (nv, nr): NaN where a point failed or buckled; free (nv, nr):
    free of stick-slip and bit bounce (module docstring); status: "ok" | "error" | "buckled";
    steady_wob (N), steady_rop (m/h) (nv, nr): of steady drilling at each point; stability: the
    delay system's DelayStabilityMap on the grid (None for a velocity-weakening law), boundary:
    the same on a finer grid; compare: the velocity-weakening law's map at the same points (or
    None); buckling_wob (N); computed, skipped, wall_time_s; settings, ssi_max.

    write(dir) writes severity.csv (columns), delay_stability.csv, ssi_map.png (SSI and bit
    bounce, with the delay system's stability boundary), law_comparison.png (with compare) and
    summary.json."""

    law: str
    axis: str
    controller: str
    values: np.ndarray
    rpm: np.ndarray
    records: list[dict]
    ssi: np.ndarray
    stick_fraction: np.ndarray
    bounce_fraction: np.ndarray
    free: np.ndarray
    status: np.ndarray
    steady_wob: np.ndarray
    steady_rop: np.ndarray
    stability: object = None
    boundary: object = None
    compare: "RockSeverityMap | None" = None
    computed: int = 0
    skipped: int = 0
    wall_time_s: float = 0.0
    buckling_wob: float = math.inf
    settings: SweepSettings | None = None
    ssi_max: float = 0.5

    kind = "rock_severity"

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of severity.csv."""
        cols = {self.axis: AXES[self.axis]}
        cols.update({k: v for k, v in SEVERITY_COLUMNS.items() if k != "wob_n"})
        cols.update(ROCK_METRICS)
        return cols

    @property
    def failed(self) -> int:
        return int((self.status == "error").sum())

    @property
    def buckled(self) -> int:
        return int((self.status == "buckled").sum())

    def envelope(self) -> np.ndarray:
        """(nr,) the largest axis value free of stick-slip and bit bounce from the bottom of the
        grid upwards; NaN if the lowest already is not."""
        return bottom_up_envelope(self.values, self.free)

    def _data(self) -> RockSeverityData:
        lin = self.boundary if self.boundary is not None else self.stability
        growth = None if lin is None else (
            np.asarray(lin.wob_n[:, 0] if self.axis == "wob_n" else lin.rop_m_per_h[:, 0]),
            np.asarray(lin.rpm), np.asarray(lin.growth_rate))
        return RockSeverityData(self.axis, self.values, self.rpm, self.ssi, self.stick_fraction,
                                self.bounce_fraction, self.status, self.controller,
                                _law_title(self.law), growth)

    def plot(self, ax=None):
        """SSI and bit bounce over the grid with the delay system's stability boundary."""
        return plot_rock_severity(self._data(), ax=ax)

    def figures(self) -> dict:
        figs = {"ssi_map": self.plot()}
        if self.compare is not None:
            figs["law_comparison"] = plot_law_comparison(self._data(), self.compare._data())
        return figs

    def summary(self) -> dict:
        """summary.json: the law, the axis, the point counts, the criterion, the envelope."""
        lin = self.stability
        out = {
            "law": self.law, "axis": self.axis, "axis_unit": AXES[self.axis][0],
            "controller": self.controller, "points": int(self.ssi.size),
            "computed": self.computed, "skipped": self.skipped, "failed": self.failed,
            "buckled_points": self.buckled, "buckling_wob_n": json_number(self.buckling_wob),
            "stick_slip_points": int(np.nansum(self.stick_fraction > 0)),
            "bounce_points": int(np.nansum(self.bounce_fraction > 0)),
            "free_points": int(self.free.sum()), "ssi_max": self.ssi_max,
            "linearly_unstable_points": None if lin is None else int(np.nansum(lin.growth_rate > 0)),
            "settings": asdict(self.settings or SweepSettings()), "wall_time_s": self.wall_time_s,
            "envelope": _envelope_rows(self.axis, self.rpm, self.envelope()),
        }
        if self.compare is not None:
            c = self.compare
            out["compare"] = {"law": c.law, "stick_slip_points": int(np.nansum(c.stick_fraction > 0)),
                              "free_points": int(c.free.sum()), "failed": c.failed,
                              "folder": f"compare_{c.law}"}
        return out

    def to_dict(self) -> dict:
        return {**self.summary(), **json_ready({
            self.axis: self.values, "rpm": self.rpm, "ssi": self.ssi,
            "stick_fraction": self.stick_fraction, "bounce_fraction": self.bounce_fraction,
            "free": self.free, "steady_wob_n": self.steady_wob,
            "steady_rop_m_per_h": self.steady_rop, "status": self.status.tolist(),
            "records": self.records})}

    def report_spec(self) -> ReportSpec:
        figures = [("ssi_map.png", "SSI and the share of time the bit is off the rock over "
                                   f"{_axis_label(self.axis)} × rpm"
                    + (", with the delay system's linear stability boundary." if self.law == "rgd"
                       else "."))]
        if self.compare is not None:
            figures.append(("law_comparison.png", "The regenerative bit beside the "
                            f"{_law_title(self.compare.law)} at the same points (same speed, "
                            "same weight on bit)."))
        return ReportSpec(
            "rock_severity", "Regenerative bit: stick-slip and bit bounce (sweep)",
            intro="One simulation per grid point with the regenerative bit (or the "
                  "velocity-weakening law it is compared with, at the same speed and WOB); a "
                  "point is free when the bit neither sticks nor leaves the rock in the metrics "
                  "window and its SSI is below the criterion.",
            rows=(Row("bit law", "law", None), Row("map axis", "axis", None),
                  Row("controller", "controller", None), Row("points", "points", "d"),
                  Row("computed in the last run", "computed", "d"),
                  Row("already done (resumed)", "skipped", "d"), Row("failed", "failed", "d"),
                  Row("with stick-slip", "stick_slip_points", "d"),
                  Row("with bit bounce", "bounce_points", "d"),
                  Row("free of both", "free_points", "d"),
                  Row("linearly unstable (delay system)", "linearly_unstable_points", "d"),
                  Row("simulated time per point", "settings.duration_s", ".3g", 1.0, " s"),
                  Row("wall time", "wall_time_s", ".1f", 1.0, " s")),
            figures=tuple(figures))

    def write(self, out_dir) -> list[Path]:
        """severity.csv, delay_stability.csv (regenerative), the figures and summary.json."""
        out = output_dir(out_dir)
        engine.write_records_csv(self.records, out / "severity.csv", ROCK_METRIC_COLUMNS)
        paths = [out / "severity.csv"]
        if self.stability is not None:
            # not stability.csv: the report's stability section lists those of dsfem stability
            self.stability.to_csv(out / "delay_stability.csv")
            paths.append(out / "delay_stability.csv")
        paths += self._save_figures(out)
        return paths + [write_json(out / "summary.json", self.summary())]


def _law_title(law: str) -> str:
    return "regenerative bit" if law == "rgd" else f"velocity-weakening law {law!r}"


def _axis_label(axis: str) -> str:
    return "ROP" if axis == "rop_m_per_h" else "WOB"


def _envelope_rows(axis: str, rpm, env) -> list[dict]:
    return [{"rpm": float(r), f"max_{axis}": None if np.isnan(v) else float(v)}
            for r, v in zip(rpm, env)]


def _map_of(law, axis, controller, values, rpm, outcome, settings, ssi_max, buckling_wob,
            stability=None, boundary=None) -> RockSeverityMap:
    by_key = {engine.point_key(r["point"]): r for r in outcome.records}
    shape = (values.size, rpm.size)
    ssi, stick, bounce = (np.full(shape, np.nan) for _ in range(3))
    wob, rop = np.full(shape, np.nan), np.full(shape, np.nan)
    free = np.zeros(shape, bool)
    status = np.full(shape, "error", dtype=object)
    records = []
    for i, v in enumerate(values):
        for j, r in enumerate(rpm):
            rec = by_key[engine.point_key({axis: float(v), "rpm": float(r), "controller": controller})]
            records.append(rec)
            status[i, j] = rec["status"]
            if rec["status"] == "ok":
                met = rec["metrics"]
                ssi[i, j] = np.nan if met.get("ssi") is None else met["ssi"]
                stick[i, j] = met["stick_fraction"]
                # a velocity-weakening law has no depth of cut: NaN (not modelled)
                b = met.get("bounce_fraction")
                bounce[i, j] = np.nan if b is None else b
                free[i, j] = _is_free(met, ssi_max)
    return RockSeverityMap(law=law, axis=axis, controller=controller, values=values, rpm=rpm,
                           records=records, ssi=ssi, stick_fraction=stick, bounce_fraction=bounce,
                           free=free, status=status, steady_wob=wob, steady_rop=rop,
                           stability=stability, boundary=boundary, computed=outcome.computed,
                           skipped=outcome.skipped, wall_time_s=outcome.wall_time_s,
                           buckling_wob=buckling_wob, settings=settings, ssi_max=ssi_max)


def _steady_grids(config, axis, values, rpm) -> tuple[np.ndarray, np.ndarray]:
    rock = config.bit.rock
    if axis == "wob_n":
        wob = np.broadcast_to(values[:, None], (values.size, rpm.size)).astype(float)
        rop = np.array([[steady_rop(rock, w, r) for r in rpm] for w in values])
    else:
        rop = np.broadcast_to(values[:, None], (values.size, rpm.size)).astype(float)
        wob = np.array([[steady_wob(rock, v, r) for r in rpm] for v in values])
    return wob, rop


def rock_sweep(config, values, rpm, controller: str, out_dir,
               settings: SweepSettings | None = None, *, compare_law: str | None = None,
               scheduler: str | None = None, n_workers: int = 2, progress=None,
               retry_failed: bool = False, ssi_max: float = 0.5, notice=None,
               compare_progress=None) -> RockSeverityMap:
    """Simulate every (axis value, rpm) of a [bit.rock] config with ``controller``; values: rates
    of penetration (m/h) for a rate-fed bit or weights on bit (N) under a constant hook load
    (rock_axis). compare_law: also simulate the same points with that velocity-weakening law, in
    out_dir/compare_<law>/ (its own resumable sweep, reported to compare_progress). Writes
    records, CSV, maps and summary."""
    if not isinstance(config, Config):
        raise TypeError(f"config: expected a dsfem Config (dsfem.load_config), got "
                        f"{type(config).__name__}")
    if config.bit.rock is None:
        raise InputError("rock_sweep: the config has no [bit.rock] table (the regenerative bit); "
                         "dsfem.analysis.severity.severity_sweep maps the other laws")
    if settings is not None and not isinstance(settings, SweepSettings):
        raise TypeError(f"settings: expected SweepSettings, got {type(settings).__name__}")
    if controller not in ALL_CONTROLLERS:
        raise InputError(f"controller = {controller!r}: must be one of {', '.join(ALL_CONTROLLERS)}")
    if not (math.isfinite(ssi_max) and ssi_max > 0):
        raise InputError(f"ssi_max = {ssi_max}: must be a finite number > 0")
    if compare_law is not None and compare_law not in FRICTION_LAWS:
        raise InputError(f"compare_law = {compare_law!r}: must be one of {', '.join(FRICTION_LAWS)}")
    settings = settings or SweepSettings()
    axis = rock_axis(config)
    values, rpm = check_rock_grid(config, values, rpm)
    # the controller on this config, checked before any worker starts, and the linear map
    lin_model = Model(with_controller(config, controller), lateral=False)
    kw = "wob" if axis == "wob_n" else "rop_m_per_h"
    lin = ds.delay_stability_map(lin_model, rpm, **{kw: values})
    fine = ds.delay_stability_map(
        lin_model, np.linspace(rpm[0], rpm[-1], BOUNDARY_GRID) if rpm.size > 1 else rpm,
        **{kw: np.linspace(values[0], values[-1], BOUNDARY_GRID) if values.size > 1 else values})
    buckling_wob = float(Model(config, lateral=False).buckling_wob)
    points = [{axis: float(v), "rpm": float(r), "controller": controller} for v in values for r in rpm]
    out = Path(out_dir)

    def sweep(law, folder, progress):
        meta = {"config_sha256": config_digest(config), "controller": controller, "law": law,
                "settings": asdict(settings)}
        task = functools.partial(rock_point_task, config=config.to_dict(),
                                 settings=asdict(settings), law=law)
        if scheduler != engine.SERIAL:
            warm_up(config, points[0], settings, notice, task=task)
        return engine.run_sweep(task, points, folder, meta=meta, scheduler=scheduler,
                                n_workers=n_workers, progress=progress, retry_failed=retry_failed)

    outcome = sweep("rgd", out, progress)
    wob, rop = _steady_grids(config, axis, values, rpm)
    res = _map_of("rgd", axis, controller, values, rpm, outcome, settings, ssi_max, buckling_wob,
                  lin, fine)
    res.steady_wob, res.steady_rop = wob, rop
    if compare_law is not None:
        folder = out / f"compare_{compare_law}"
        other = _map_of(compare_law, axis, controller, values, rpm, sweep(compare_law, folder, compare_progress),
                        settings, ssi_max, buckling_wob)
        other.steady_wob, other.steady_rop = wob, rop
        other.write(folder)
        res.compare = other
    res.write(out)
    return res


@dataclass
class RockRecommendation(Result):
    """Envelopes of several controllers with the regenerative bit and the recommended points
    (rock_recommend). axis: "rop_m_per_h" or "wob_n"; maps: {controller: RockSeverityMap};
    best: per controller the recommended point (the axis value, rpm, steady ROP and WOB, SSI)
    or None. write(dir): recommendation.json and envelopes.png."""

    axis: str
    maps: dict
    best: dict
    ssi_max: float

    kind = "rock_recommendation"

    def to_dict(self) -> dict:
        out = {
            "axis": self.axis, "axis_unit": AXES[self.axis][0],
            "criterion": {
                "free": f"simulation ok, stick_fraction = 0, bounce_fraction = 0 and SSI < "
                        f"{self.ssi_max:g} in the metrics window, motor below its torque limit",
                "envelope": f"largest {self.axis} at each RPM reached from the lowest grid value "
                            "through free points only",
                "recommended": "the point inside the envelope with the largest rate of "
                               "penetration of steady drilling (steady_rop_m_per_h)",
                "best_controller": "the largest recommended rate of penetration; ties go to the "
                                   "controller with more free points",
            },
            "controllers": {},
        }
        for name, m in self.maps.items():
            out["controllers"][name] = {
                "envelope": _envelope_rows(self.axis, m.rpm, m.envelope()),
                "recommended": self.best[name], "free_points": int(m.free.sum()),
                "points": int(m.free.size), "failed": m.failed, "buckled_points": m.buckled}
        ranked = [(b["steady_rop_m_per_h"], int(self.maps[n].free.sum()), n)
                  for n, b in self.best.items() if b is not None]
        out["best_controller"] = max(ranked)[2] if ranked else None
        return out

    def summary(self) -> dict:
        d = self.to_dict()
        return {"axis": self.axis, "best_controller": d["best_controller"],
                "recommended": {n: c["recommended"] for n, c in d["controllers"].items()}}

    def plot(self, ax=None):
        maps = list(self.maps.values())
        return plot_rock_envelopes(RockEnvelopeData(
            self.axis, {n: (m.rpm, m.envelope(), self.best[n]) for n, m in self.maps.items()},
            float(np.min(maps[0].values)), float(np.max(maps[0].values)), self.ssi_max), ax=ax)

    def figures(self) -> dict:
        return {"envelopes": self.plot()}

    def report_spec(self) -> ReportSpec:
        unit = AXES[self.axis][0]
        scale = 1e-3 if self.axis == "wob_n" else 1.0
        shown = " kN" if self.axis == "wob_n" else " m/h"
        return ReportSpec(
            "rock_recommendation", "Regenerative bit: recommended operating point",
            "recommendation.json",
            intro="Per controller the envelope free of stick-slip and bit bounce and, inside it, "
                  f"the point with the largest rate of penetration (axis: {self.axis}, {unit}).",
            rows=(Row("axis", "axis", None), Row("best controller", "best_controller", None))
            + tuple(r for name in self.maps for r in (
                Row(f"{name}: free points", f"controllers.{name}.free_points", "d"),
                Row(f"{name}: recommended {_axis_label(self.axis)}",
                    f"controllers.{name}.recommended.{self.axis}", ".3g", scale, shown),
                Row(f"{name}: recommended speed", f"controllers.{name}.recommended.rpm", ".0f",
                    1.0, " rpm"),
                Row(f"{name}: steady ROP there",
                    f"controllers.{name}.recommended.steady_rop_m_per_h", ".3g", 1.0, " m/h"))),
            figures=(("envelopes.png", "Envelopes free of stick-slip and bit bounce per "
                                       "controller, with the recommended points."),))

    def write(self, out_dir) -> list[Path]:
        out = output_dir(out_dir)
        return [write_json(out / "recommendation.json", self.to_dict())] + self._save_figures(out)


def _best_point(m: RockSeverityMap) -> dict | None:
    env = m.envelope()
    best = None
    for i, v in enumerate(m.values):
        for j, r in enumerate(m.rpm):
            if np.isnan(env[j]) or v > env[j]:
                continue
            rop = float(m.steady_rop[i, j])
            if best is None or rop > best["steady_rop_m_per_h"]:
                met = m.records[i * m.rpm.size + j]["metrics"]
                best = {m.axis: float(v), "rpm": float(r), "steady_rop_m_per_h": rop,
                        "steady_wob_n": float(m.steady_wob[i, j]), "ssi": met["ssi"],
                        "bit_speed_min_rad_s": met["bit_speed_min_rad_s"],
                        "surface_torque_mean_nm": met["surface_torque_mean_nm"]}
    return best


def rock_recommend(config, controllers, values, rpm, out_dir,
                   settings: SweepSettings | None = None, *, ssi_max: float = 0.5,
                   scheduler: str | None = None, n_workers: int = 2, progress=None,
                   notice=None) -> RockRecommendation:
    """Sweep each controller (resumable, out_dir/<controller>/) over the [bit.rock] config's
    axis (rock_axis) x rpm, then envelopes and best points."""
    controllers = controller_list(controllers)
    out = Path(out_dir)
    maps, best = {}, {}
    for c in controllers:
        m = rock_sweep(config, values, rpm, c, out / c, settings, scheduler=scheduler,
                       n_workers=n_workers, ssi_max=ssi_max, notice=notice,
                       progress=None if progress is None else functools.partial(progress, c))
        maps[c], best[c] = m, _best_point(m)
    rec = RockRecommendation(axis=rock_axis(config), maps=maps, best=best, ssi_max=ssi_max)
    rec.write(out)
    return rec
