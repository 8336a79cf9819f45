"""Stick-slip severity over WOB x RPM, and operating recommendations (docs/theory/control.md and
metrics.md).

    res = severity_sweep(config, wob, rpm, "soft", "out/soft")     # each point a simulation
    rec = recommend(config, ["stiff", "soft", "torque_feedback"], wob, rpm, "out/recommend")

Each (WOB, RPM) point is an independent nonlinear simulation (dsfem.analysis.stickslip.simulate, all
axial and torsional DOFs; the lateral ones are left out because stick-slip of the vertical
string never moves them, see dsfem.model.drillstring.Model) run on Dask distributed through dsfem.distributed.engine: durable per-point records, resume, failures
recorded. The map of SSI is drawn with the linear stability boundary of the same controller
(dsfem.analysis.stability) on it.

Recommendation criterion (the literature leaves the proxy open; this is the choice):
- a point is *free of stick-slip* when its simulation finished, the bit never dropped below the
  stick threshold in the metrics window (stick_fraction = 0) and SSI < ``ssi_max`` (default 0.5,
  SSI = (ω_max − ω_min)/(2 ω_mean)), and, with a top drive, the motor stayed below its torque limit;
- the *envelope* at an RPM is the largest WOB reached from the lowest grid WOB upwards through
  free points only (an engineer raising the weight stops at the first stick-slip);
- the *recommended point* maximises the rate-of-penetration proxy ROP ∝ WOB × RPM (the linear
  drill-off model, exponents 1) over the points inside the envelope.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from dsfem.errors import InputError
from dsfem.distributed import engine
from dsfem.model.config import config_from_dict
from dsfem.laws.control import with_controller
from dsfem.model.options import ALL_CONTROLLERS, check_grid as _check_grid, check_start, check_times
from dsfem.model.drillstring import Model
from dsfem.dynamics.system import needs_borehole
from dsfem.analysis.stickslip import simulate
from dsfem.model.drillstring import BucklingError
from dsfem.io.plots import EnvelopeData, GrowthMap, SeverityData, plot_severity
from dsfem.analysis.stability import stability_map
from dsfem.model.config import Config
from dsfem.io.plots import plot_envelopes
from dsfem.io.results import ReportSpec, Result, Row, json_number, json_ready, output_dir, write_json
from dsfem.io.window import last_window

BOUNDARY_GRID = 60  # the linear stability boundary on the SSI map: 60 x 60 eigenproblems (~2 s)

#: columns of severity.csv, one row per point: the point, its status, then METRIC_COLUMNS
SEVERITY_COLUMNS = {
    "controller": ("-", "top-drive controller (constant_speed: rotary table)"),
    "rpm": ("rev/min", "table speed"),
    "wob_n": ("N", "weight on bit W0"),
    "status": ("-", "ok, error (the simulation failed) or buckled (outside the model)"),
    "error": ("-", "why the point failed or is buckled"),
    "ssi": ("-", "stick-slip index (ω_max − ω_min) / (2 ω_mean) over the window"),
    "ssi_peak_to_peak": ("-", "SSI from the peak-to-peak bit speed"),
    "stick_fraction": ("-", "share of the window the bit sticks"),
    "stick_slip": ("-", "whether the bit sticks in the window"),
    "regime": ("-", "stick-slip, oscillating, steady, ... (dsfem.analysis.metrics)"),
    "peak_ratio": ("-", "peak bit speed / table speed"),
    "bit_speed_min_rad_s": ("rad/s", "lowest bit speed"),
    "bit_speed_max_rad_s": ("rad/s", "highest bit speed"),
    "bit_speed_mean_rad_s": ("rad/s", "mean bit speed"),
    "period_s": ("s", "stick-slip period"),
    "tob_mean_nm": ("N m", "mean torque on bit"),
    "tob_min_nm": ("N m", "lowest torque on bit"),
    "tob_max_nm": ("N m", "highest torque on bit"),
    "surface_torque_mean_nm": ("N m", "mean string torque at the top"),
    "surface_torque_range_nm": ("N m", "range of the string torque at the top"),
    "motor_torque_max_nm": ("N m", "peak top-drive motor torque (empty for a rotary table)"),
    "torque_limited": ("-", "the motor reached its torque limit"),
    "window_s": ("s", "length of the metrics window"),
    # lateral severity in a borehole (empty without a wall): dsfem.analysis.whirl
    "contact_fraction": ("-", "share of the (walled node, time) pairs in contact with the wall"),
    "max_contact_force_n": ("N", "largest wall side force on any node"),
    "impacts_per_s": ("1/s", "new wall-contact patches per second (blows), all nodes (dsfem.analysis.whirl)"),
    "solver_status": ("-", "the integrator's message"),
    "wall_time_s": ("s", "wall time of the point's simulation"),
}
#: per-point metrics written to the CSV (after wob_n, rpm, controller, status, error)
METRIC_COLUMNS = list(SEVERITY_COLUMNS)[5:]


@dataclass(frozen=True)
class SweepSettings:
    """How each point is simulated (full model)."""

    duration_s: float = 60.0  # as dsfem simulate: the soft controller's slowest mode decays in ~14 s
    window_s: float = 20.0
    start: str = "rest"  # "rest": the paper's start; "steady": steady drilling (linear check)
    dt_out_s: float = 0.01

    def __post_init__(self):
        check_times(self.duration_s, self.window_s, self.dt_out_s, window_within_duration=True,
                    names=("duration_s", "window_s", "dt_out_s"))
        check_start(self.start)


def check_grid(wob, rpm) -> tuple[np.ndarray, np.ndarray]:
    """The sweep's grid (dsfem.model.options.check_grid, no repeats), sorted."""
    wob, rpm = _check_grid(wob, rpm, unique=True)
    return np.sort(wob), np.sort(rpm)


def point_config(config, wob: float, rpm: float, controller: str):
    return with_controller(config.with_bit(wob=float(wob)).with_top(rpm=float(rpm)), controller)


def point_task(point: dict, config: dict, settings: dict) -> dict:
    """One sweep point: simulate and return its metrics (runs on a Dask worker)."""
    s = SweepSettings(**settings)
    cfg = point_config(config_from_dict(config), point["wob_n"], point["rpm"], point["controller"])
    # without a borehole, axial and torsional DOFs only: exact, the lateral motion of
    # stick-slip is identically zero (dsfem.model.drillstring.Model), and 2x faster (the
    # buckling check still uses the lateral stiffness). In a hole the lateral DOFs move.
    model = Model(cfg, lateral=needs_borehole(cfg))
    if not cfg.has_wall:  # past buckling, outside the model: recorded as such
        try:
            model.check_buckling()
        except BucklingError as err:
            raise engine.PointStatus("buckled", str(err)) from None
    result = simulate(model, duration=s.duration_s, window_s=s.window_s,
                      dt_out=s.dt_out_s, start=s.start)
    resp = result.response
    if resp.status != 0:
        raise RuntimeError(f"{resp.message} at t = {resp.stats['t_reached']:.3g} s")
    m = dict(result.metrics)
    series = result.series
    keep = last_window(series["t_s"], m["window_s"])
    surface = series["surface_torque_nm"][keep]
    m["surface_torque_mean_nm"] = float(surface.mean())
    m["surface_torque_range_nm"] = float(surface.max() - surface.min())
    m["motor_torque_max_nm"] = result.summary().get("motor_torque_max_nm")
    m["torque_limited"] = bool(result.gains is not None and m["motor_torque_max_nm"] is not None
                               and m["motor_torque_max_nm"] >= result.gains.torque_limit * (1 - 1e-9))
    if result.lateral is not None:  # a string in a hole: lateral severity beside the SSI
        for key in ("contact_fraction", "max_contact_force_n", "impacts_per_s"):
            m[key] = result.lateral[key]
    m["solver_status"] = resp.message
    m["wall_time_s"] = float(resp.wall_time_s)
    return json_ready(m)


def config_digest(config) -> str:
    text = json.dumps(config.to_dict(), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass
class SeverityMap(Result):
    """Stick-slip severity over a WOB x rpm grid for one controller (severity_sweep).

    controller: the top's controller; wob (nw,) N and rpm (nr,) rev/min: the grid; records:
    the sweep engine's record of every point (row-major, WOB outer), with its metrics; ssi,
    stick_fraction (nw, nr): NaN where a point failed or buckled; free (nw, nr): free of
    stick-slip (module docstring); status (nw, nr): "ok" | "error" | "buckled"; stability: the
    linear StabilityMap on the same grid, boundary: the same on a fine grid (for the drawn
    boundary); computed, skipped: points run now and found done; wall_time_s: of the sweep;
    buckling_wob: the string's buckling WOB (N); settings, ssi_max: how the points were
    simulated and judged.

    summary() is summary.json; write(dir) writes severity.csv (SEVERITY_COLUMNS),
    stability.csv, ssi_map.png and summary.json.
    """

    controller: str
    wob: np.ndarray  # (nw,) N
    rpm: np.ndarray  # (nr,) rev/min
    records: list[dict]
    ssi: np.ndarray  # (nw, nr), NaN where a point failed
    stick_fraction: np.ndarray
    free: np.ndarray  # (nw, nr) bool: free of stick-slip (module docstring)
    #: (nw, nr) "ok" | "error" | "buckled" (docs/theory/borehole.md: outside the model)
    status: np.ndarray
    stability: object  # dsfem.analysis.stability.StabilityMap on the same grid
    boundary: object = None  # the same on a fine grid over the same range, to draw the boundary
    computed: int = 0
    skipped: int = 0
    wall_time_s: float = 0.0
    buckling_wob: float = math.inf  # N, the string's buckling WOB (dsfem.model.drillstring.Model.buckling_wob)
    settings: SweepSettings | None = None
    ssi_max: float = 0.5

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of severity.csv."""
        return dict(SEVERITY_COLUMNS)

    @property
    def failed(self) -> int:
        return int((self.status == "error").sum())

    @property
    def buckled(self) -> int:
        return int((self.status == "buckled").sum())

    def envelope(self) -> np.ndarray:
        """(nr,) largest WOB free of stick-slip from the bottom of the grid upwards; NaN if the
        lowest WOB already sticks (or failed)."""
        return bottom_up_envelope(self.wob, self.free)

    def plot(self, ax=None):
        """The SSI map with the linear stability boundary (plots.plot_severity)."""
        lin = self.boundary if self.boundary is not None else self.stability
        return plot_severity(SeverityData(
            self.wob, self.rpm, self.ssi, self.stick_fraction, self.status, self.controller,
            self.buckling_wob, GrowthMap(lin.wob, lin.rpm, lin.growth_rate),
            bool(self.stability.stable.all())), ax=ax)

    def figures(self) -> dict:
        return {"ssi_map": self.plot()}

    def summary(self) -> dict:
        """summary.json: point counts, the criterion's ssi_max, the settings, the envelope."""
        return {
            "controller": self.controller, "points": int(self.ssi.size), "computed": self.computed,
            "skipped": self.skipped, "failed": self.failed, "buckled_points": self.buckled,
            "buckling_wob_n": json_number(self.buckling_wob),
            "stick_slip_points": int(np.nansum(self.stick_fraction > 0)),
            "free_points": int(self.free.sum()), "ssi_max": self.ssi_max,
            "linearly_unstable_points": int((~self.stability.stable & ~self.stability.buckled).sum()),
            "settings": asdict(self.settings or SweepSettings()), "wall_time_s": self.wall_time_s,
            "envelope": _envelope_rows(self.rpm, self.envelope()),
        }

    def to_dict(self) -> dict:
        """summary() and the grids (rows: WOB, columns: rpm; NaN as null) and the records."""
        return {**self.summary(), **json_ready({
            "wob_n": self.wob, "rpm": self.rpm, "ssi": self.ssi,
            "stick_fraction": self.stick_fraction, "free": self.free,
            "status": self.status.tolist(), "records": self.records})}

    kind = "severity"

    def report_spec(self) -> ReportSpec:
        return ReportSpec(
            "severity", "Stick-slip severity over WOB × rpm (sweep)",
            intro="One simulation per grid point; a point is free of stick-slip when its bit "
                  "never sticks in the metrics window and its SSI is below the criterion.",
            rows=(Row("controller", "controller", None), Row("points", "points", "d"),
                  Row("computed in the last run", "computed", "d"),
                  Row("already done (resumed)", "skipped", "d"), Row("failed", "failed", "d"),
                  Row("buckled (outside the model)", "buckled_points", "d"),
                  Row("buckling WOB", "buckling_wob_n", ".1f", 1e-3, " kN"),
                  Row("with stick-slip", "stick_slip_points", "d"),
                  Row("free of stick-slip", "free_points", "d"),
                  Row("SSI criterion", "ssi_max", ".3g"),
                  Row("linearly unstable", "linearly_unstable_points", "d"),
                  Row("simulated time per point", "settings.duration_s", ".3g", 1.0, " s"),
                  Row("metrics window", "settings.window_s", ".3g", 1.0, " s"),
                  Row("wall time", "wall_time_s", ".1f", 1.0, " s")),
            figures=(("ssi_map.png", "SSI over WOB × rpm with the linear stability boundary."),))

    def write(self, out_dir) -> list[Path]:
        """severity.csv, stability.csv, ssi_map.png and summary.json."""
        out = output_dir(out_dir)
        engine.write_records_csv(self.records, out / "severity.csv", METRIC_COLUMNS)
        self.stability.to_csv(out / "stability.csv")
        paths = [out / "severity.csv", out / "stability.csv"] + self._save_figures(out)
        return paths + [write_json(out / "summary.json", self.summary())]


def _is_free(metrics: dict, ssi_max: float) -> bool:
    ssi = metrics.get("ssi")
    return (ssi is not None and ssi < ssi_max and metrics.get("stick_fraction") == 0.0
            and not metrics.get("torque_limited", False))


#: seconds of a warm-up after which the sweep says it is compiling
WARM_UP_NOTICE_S = 1.0


def warm_up(config, point: dict, settings: SweepSettings, notice=None, task=None) -> None:
    """Run one point for a few output steps in this process before the workers start, so that
    the compiled integrators are in numba's cache (cache=True) and every worker loads them
    instead of compiling them itself (on a fresh install each worker would sit at "0/N points"
    for a minute or two). Measured 0.2 s with a warm cache. notice(text) is called once if it
    takes longer than WARM_UP_NOTICE_S (it is compiling). task: the sweep's point task called as
    task(point, settings=...) (default point_task with this config)."""
    import threading

    short = SweepSettings(duration_s=5 * settings.dt_out_s, window_s=5 * settings.dt_out_s,
                          start=settings.start, dt_out_s=settings.dt_out_s)
    timer = None
    if notice is not None:
        timer = threading.Timer(WARM_UP_NOTICE_S, notice, args=(
            "compiling the integrators, once per machine (a minute or two; the numba cache "
            "keeps them), before the workers start",))
        timer.daemon = True
        timer.start()
    try:
        if task is None:
            point_task(point, config.to_dict(), asdict(short))
        else:
            task(point, settings=asdict(short))
    except Exception:  # noqa: BLE001 - the point itself is judged by the sweep, not here
        pass
    finally:
        if timer is not None:
            timer.cancel()


def severity_sweep(config, wob, rpm, controller: str, out_dir, settings: SweepSettings | None = None,
                   *, scheduler: str | None = None, n_workers: int = 2, progress=None,
                   retry_failed: bool = False, ssi_max: float = 0.5,
                   notice=None) -> SeverityMap:
    """Simulate every (WOB, RPM) with `controller`; write records, CSV, map and summary.
    notice(text): told, when compiling the integrators for this machine keeps the sweep from
    starting for more than a second (see warm_up)."""
    _refuse_regenerative(config, "sweep")
    if not isinstance(config, Config):
        raise TypeError(f"config: expected a dsfem Config (dsfem.load_config), got "
                        f"{type(config).__name__}")
    if settings is not None and not isinstance(settings, SweepSettings):
        raise TypeError(f"settings: expected SweepSettings, got {type(settings).__name__}")
    if controller not in ALL_CONTROLLERS:
        raise InputError(f"controller = {controller!r}: must be one of {', '.join(ALL_CONTROLLERS)}")
    if not (math.isfinite(ssi_max) and ssi_max > 0):
        raise InputError(f"ssi_max = {ssi_max}: must be a finite number > 0")
    settings = settings or SweepSettings()
    wob, rpm = check_grid(wob, rpm)
    # validate the controller on this config before any worker starts (and for the linear map)
    lin_model = Model(point_config(config, wob[0], rpm[0], controller))
    lin = stability_map(lin_model, wob, rpm)
    fine = stability_map(lin_model, np.linspace(wob[0], wob[-1], BOUNDARY_GRID) if wob.size > 1 else wob,
                         np.linspace(rpm[0], rpm[-1], BOUNDARY_GRID) if rpm.size > 1 else rpm)
    out = Path(out_dir)
    points = [{"wob_n": float(w), "rpm": float(r), "controller": controller} for w in wob for r in rpm]
    meta = {"config_sha256": config_digest(config), "controller": controller,
            "settings": asdict(settings)}
    task = functools.partial(point_task, config=config.to_dict(), settings=asdict(settings))
    if scheduler != engine.SERIAL:
        warm_up(config, points[0], settings, notice)
    outcome = engine.run_sweep(task, points, out, meta=meta, scheduler=scheduler,
                               n_workers=n_workers, progress=progress, retry_failed=retry_failed)
    by_key = {engine.point_key(r["point"]): r for r in outcome.records}
    shape = (wob.size, rpm.size)
    ssi, stick = np.full(shape, np.nan), np.full(shape, np.nan)
    free = np.zeros(shape, bool)
    status = np.full(shape, "error", dtype=object)
    records = []
    for i, w in enumerate(wob):
        for j, r in enumerate(rpm):
            rec = by_key[engine.point_key({"wob_n": float(w), "rpm": float(r), "controller": controller})]
            records.append(rec)
            status[i, j] = rec["status"]
            if rec["status"] == "ok":
                met = rec["metrics"]
                ssi[i, j] = np.nan if met.get("ssi") is None else met["ssi"]
                stick[i, j] = met["stick_fraction"]
                free[i, j] = _is_free(met, ssi_max)
    res = SeverityMap(controller=controller, wob=wob, rpm=rpm, records=records, ssi=ssi,
                      stick_fraction=stick, free=free, status=status, stability=lin, boundary=fine,
                      computed=outcome.computed, skipped=outcome.skipped,
                      wall_time_s=outcome.wall_time_s, buckling_wob=lin.buckling_wob,
                      settings=settings, ssi_max=ssi_max)
    res.write(out)
    return res


# --- the regenerative bit ([bit.rock]): its maps are dsfem.analysis.rock_severity's -----------
def _refuse_regenerative(config, what: str) -> None:
    """One-line InputError for a [bit.rock] config: its maps run over ROP or WOB x RPM in
    dsfem.analysis.rock_severity (rock_sweep, rock_recommend; `dsfem sweep` and `dsfem
    recommend` take either config)."""
    if getattr(getattr(config, "bit", None), "rock", None) is not None:
        raise InputError(f"{what}: a [bit.rock] config (the regenerative bit) is mapped over ROP "
                         f"or WOB x RPM by dsfem.analysis.rock_severity.rock_{what}")
# --- end of the regenerative bit's part ------------------------------------------------------


def _envelope_rows(rpm, env) -> list[dict]:
    return [{"rpm": float(r), "max_wob_n": None if np.isnan(w) else float(w)} for r, w in zip(rpm, env)]


def bottom_up_envelope(wob: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """(nr,) per column of ok (nw, nr): the largest wob reached from wob[0] upwards through ok
    points only; NaN where ok[0] is already False."""
    run = np.logical_and.accumulate(ok, axis=0)  # True while every point below is ok
    count = run.sum(axis=0)
    return np.where(count > 0, wob[np.maximum(count - 1, 0)], np.nan)


def linear_envelope(stab) -> np.ndarray:
    """(nr,) largest WOB that is linearly stable from the bottom of the grid upwards."""
    return bottom_up_envelope(stab.wob, stab.stable)


@dataclass
class Recommendation(Result):
    """The stick-slip envelopes of several controllers and the recommended points (recommend).

    maps: {controller: SeverityMap} on the same grid; best: per controller the recommended
    point (wob_n N, rpm rev/min, rop_proxy N rev/min, ssi, bit_speed_min_rad_s,
    surface_torque_mean_nm) or None; ssi_max: the SSI below which a point is free.

    to_dict() is recommendation.json (criterion, per controller RECOMMENDATION_COLUMNS, best
    controller); write(dir) writes recommendation.json and envelopes.png (each map writes its
    own folder as it is swept).
    """

    maps: dict[str, SeverityMap]
    best: dict[str, dict | None]  # per controller: wob_n, rpm, rop_proxy, ssi, ...
    ssi_max: float

    def to_dict(self) -> dict:
        out = {
            "criterion": {
                "free_of_stick_slip": f"simulation ok, stick_fraction = 0 and SSI < {self.ssi_max:g} "
                                      "in the metrics window, motor below its torque limit",
                "envelope": "largest WOB at each RPM reached from the lowest grid WOB through "
                            "free points only (below the buckling WOB: a buckled point is not free)",
                "rop_proxy": "WOB x RPM (linear drill-off model), in N rev/min",
                "recommended": "the point inside the envelope with the largest ROP proxy",
                "best_controller": "the largest recommended ROP proxy; ties go to the controller "
                                   "with more free points",
            },
            "controllers": {},
        }
        for name, m in self.maps.items():
            out["controllers"][name] = {
                "envelope": _envelope_rows(m.rpm, m.envelope()),
                "linear_envelope": _envelope_rows(m.rpm, linear_envelope(m.stability)),
                "recommended": self.best[name],
                "free_points": int(m.free.sum()), "points": int(m.free.size), "failed": m.failed,
                "buckled_points": m.buckled, "buckling_wob_n": json_number(m.buckling_wob),
            }
        buckling = [m.buckling_wob for m in self.maps.values()]
        out["buckling_wob_n"] = json_number(min(buckling)) if buckling else None
        # ties (e.g. several controllers reach the same buckling-limited point) go to the
        # controller with more stick-slip-free points, then by name
        ranked = [(b["rop_proxy"], int(self.maps[n].free.sum()), n)
                  for n, b in self.best.items() if b is not None]
        out["best_controller"] = max(ranked)[2] if ranked else None
        return out

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{key: (unit, meaning)} of one controller in to_dict()["controllers"]."""
        return dict(RECOMMENDATION_COLUMNS)

    def summary(self) -> dict:
        """The best controller and each controller's recommended point."""
        d = self.to_dict()
        return {"best_controller": d["best_controller"], "buckling_wob_n": d["buckling_wob_n"],
                "recommended": {n: c["recommended"] for n, c in d["controllers"].items()}}

    def plot(self, ax=None):
        """The envelopes per controller with the recommended points (plots.plot_envelopes)."""
        maps = list(self.maps.values())
        return plot_envelopes(EnvelopeData(
            {name: (m.rpm, m.envelope(), self.best[name]) for name, m in self.maps.items()},
            min(m.buckling_wob for m in maps), float(np.min(maps[0].wob)),
            float(np.max(maps[0].wob)), self.ssi_max), ax=ax)

    def figures(self) -> dict:
        return {"envelopes": self.plot()}

    kind = "recommendation"

    def report_spec(self) -> ReportSpec:
        return ReportSpec(
            "recommendation", "Recommended operating point per controller",
            "recommendation.json",
            intro="Per controller the envelope free of stick-slip and, inside it, the point with "
                  "the largest ROP proxy (WOB × rpm).",
            rows=(Row("best controller", "best_controller", None),
                  Row("buckling WOB", "buckling_wob_n", ".1f", 1e-3, " kN"))
            + tuple(r for name in self.maps for r in (
                Row(f"{name}: free points", f"controllers.{name}.free_points", "d"),
                Row(f"{name}: recommended WOB", f"controllers.{name}.recommended.wob_n", ".0f",
                    1e-3, " kN"),
                Row(f"{name}: recommended speed", f"controllers.{name}.recommended.rpm", ".0f",
                    1.0, " rpm"),
                Row(f"{name}: SSI there", f"controllers.{name}.recommended.ssi", ".2f"))),
            figures=(("envelopes.png", "Stick-slip envelopes per controller with the "
                                       "recommended points."),))

    def write(self, out_dir) -> list[Path]:
        """recommendation.json and envelopes.png."""
        out = output_dir(out_dir)
        return [write_json(out / "recommendation.json", self.to_dict())] + self._save_figures(out)


#: keys of one controller in Recommendation.to_dict()["controllers"]
RECOMMENDATION_COLUMNS = {
    "envelope": ("N", "per rpm the largest WOB free of stick-slip from the bottom of the grid"),
    "linear_envelope": ("N", "the same for linear stability"),
    "recommended": ("-", "the recommended point (wob_n, rpm, rop_proxy, ssi, ...) or null"),
    "free_points": ("-", "points free of stick-slip"),
    "points": ("-", "points of the grid"),
    "failed": ("-", "points whose simulation failed"),
    "buckled_points": ("-", "points at or past the buckling WOB"),
    "buckling_wob_n": ("N", "the string's buckling WOB (null: none)"),
}


def controller_list(controllers) -> list[str]:
    """The controllers to sweep, each once in the order given; an empty list or an unknown name
    is refused in one line."""
    controllers = list(dict.fromkeys(controllers))
    if not controllers:
        raise InputError("controllers: name at least one of " + ", ".join(ALL_CONTROLLERS))
    for c in controllers:
        if c not in ALL_CONTROLLERS:
            raise InputError(f"controllers: {c!r} is not one of {', '.join(ALL_CONTROLLERS)}")
    return controllers


def recommend(config, controllers, wob, rpm, out_dir, settings: SweepSettings | None = None, *,
              ssi_max: float = 0.5, scheduler: str | None = None, n_workers: int = 2,
              progress=None, notice=None) -> Recommendation:
    """Sweep each controller (resumable, out_dir/<controller>/), then envelopes and best points."""
    _refuse_regenerative(config, "recommend")
    controllers = controller_list(controllers)
    out = Path(out_dir)
    maps, best = {}, {}
    for c in controllers:
        m = severity_sweep(config, wob, rpm, c, out / c, settings, scheduler=scheduler,
                           notice=notice,
                           n_workers=n_workers, ssi_max=ssi_max,
                           progress=None if progress is None else functools.partial(progress, c))
        maps[c] = m
        best[c] = _best_point(m)
    rec = Recommendation(maps=maps, best=best, ssi_max=ssi_max)
    rec.write(out)
    return rec


def _best_point(m: SeverityMap) -> dict | None:
    env = m.envelope()
    best = None
    for i, w in enumerate(m.wob):
        for j, r in enumerate(m.rpm):
            if np.isnan(env[j]) or w > env[j]:
                continue
            rop = float(w * r)
            if best is None or rop > best["rop_proxy"]:
                rec = m.records[i * m.rpm.size + j]["metrics"]
                best = {"wob_n": float(w), "rpm": float(r), "rop_proxy": rop,
                        "ssi": rec["ssi"], "bit_speed_min_rad_s": rec["bit_speed_min_rad_s"],
                        "surface_torque_mean_nm": rec["surface_torque_mean_nm"]}
    return best
