"""Start-up stick-slip of an off-bottom string in a curved well over rpm, and the stick-free
rpm (docs/guide/well_dynamics.md, docs/theory/well_dynamics.md).

    res = held_sweep(config, [10, 30, 60], "stiff", "out/rpm")         # one start-up per rpm
    rec = held_recommend(config, ["stiff"], [10, 30, 60], "out/rec")  # the stick-free rpm

The config is a held-lateral model ([dynamics] lateral = "held": the lateral DOFs held at the
stiff string's static state in the hole, the wall's static and kinetic friction acting on the
axial and torsional DOFs) with the bit off bottom ([bit] on_bottom = false): the wall, not the
bit, loads the string, so the map has one axis, the top drive's set speed. Each point is a
simulation of that model (dsfem.analysis.stickslip.simulate), by default from standstill (the
string at rest in the hole, the top drive ramping its set speed over top.ramp_time), run by the
sweep engine (dsfem.distributed.engine: durable per-point records, resume, a lock per folder,
Ctrl-C keeps what finished), as the maps of dsfem.analysis.severity are.

Metrics per point (severity.csv, HELD_COLUMNS): the stick-slip severity of the bit speed (SSI,
stick fraction, ...) over the metrics window (the last ``window_s`` seconds), the surface
torque's mean, min, max and swing (max − min) over the window and its peak over the whole run
(from standstill: the break-away), and the mean hook load.

Criterion (that of the other maps, without a bit): a point is *free* when its simulation
finished, the bit never stuck in the window (stick_fraction = 0), SSI < ``ssi_max`` and the
motor stayed below its torque limit. The *stick-free rpm* (held_recommend) is the lowest swept
rpm from which every higher swept rpm is free: start-up stick-slip stops above it within the
range. None when the highest rpm of the range is not free.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from dsfem.analysis.severity import SweepSettings, config_digest, controller_list, warm_up
from dsfem.analysis.stickslip import simulate
from dsfem.distributed import engine
from dsfem.errors import InputError, RangeError
from dsfem.io.plots import HeldSeverityData, plot_held_recommendation, plot_held_severity
from dsfem.io.results import ReportSpec, Result, Row, json_ready, output_dir, write_json
from dsfem.laws.control import with_controller
from dsfem.model.config import Config, config_from_dict
from dsfem.model.drillstring import Model
from dsfem.model.options import ALL_CONTROLLERS, MAX_RPM

#: columns of severity.csv after the point (rpm, controller), its status and error
HELD_METRICS = {
    "ssi": ("-", "stick-slip index of the bit speed (ω_max − ω_min) / (2 ω_mean) over the window"),
    "ssi_peak_to_peak": ("-", "SSI from the peak-to-peak bit speed"),
    "stick_fraction": ("-", "share of the window the bit sticks"),
    "stick_slip": ("-", "whether the bit sticks in the window"),
    "regime": ("-", "stick-slip, oscillating, steady, ... (dsfem.analysis.metrics)"),
    "bit_speed_min_rad_s": ("rad/s", "lowest bit speed in the window"),
    "bit_speed_max_rad_s": ("rad/s", "highest bit speed in the window"),
    "bit_speed_mean_rad_s": ("rad/s", "mean bit speed in the window"),
    "period_s": ("s", "stick-slip period"),
    "surface_torque_mean_nm": ("N m", "mean string torque at the top in the window"),
    "surface_torque_min_nm": ("N m", "lowest string torque at the top in the window"),
    "surface_torque_max_nm": ("N m", "highest string torque at the top in the window"),
    "surface_torque_swing_nm": ("N m", "surface torque max − min in the window"),
    "surface_torque_peak_nm": ("N m", "largest |surface torque| of the whole run (the break-away)"),
    "hook_load_mean_n": ("N", "mean hook load in the window"),
    "motor_torque_max_nm": ("N m", "peak top-drive motor torque (empty for a rotary table)"),
    "torque_limited": ("-", "the motor reached its torque limit"),
    "window_s": ("s", "length of the metrics window"),
    "solver_status": ("-", "the integrator's message"),
    "wall_time_s": ("s", "wall time of the point's simulation"),
}
HELD_COLUMNS = {
    "controller": ("-", "top-drive controller"),
    "rpm": ("rev/min", "top-drive set speed"),
    "status": ("-", "ok or error (the simulation failed)"),
    "error": ("-", "why the point failed"),
    **HELD_METRICS,
}
#: the start of each point unless told otherwise: the field's off-bottom start-up
DEFAULT_START = "standstill"


def is_held_offbottom(config) -> bool:
    """Whether ``config`` is the kind this module sweeps: the held-lateral model with the bit off
    bottom."""
    return config.dynamics.lateral == "held" and not config.bit.on_bottom


def check_held_config(config) -> None:
    """One-line InputError unless ``config`` is a held-lateral model with the bit off bottom and a
    top drive (a rotary table at constant speed cannot start the string from standstill)."""
    if not isinstance(config, Config):
        raise TypeError(f"config: expected a dsfem Config (dsfem.load_config), got "
                        f"{type(config).__name__}")
    if config.dynamics.lateral != "held":
        raise InputError(f'dynamics.lateral = "{config.dynamics.lateral}": the rpm sweep of a '
                         'string in a curved well needs "held"')
    if config.bit.on_bottom:
        raise InputError("bit.on_bottom = true: the rpm sweep is for an off-bottom bit "
                         "(bit.on_bottom = false)")


def check_rpm(rpm) -> np.ndarray:
    """The sweep's rpm (rev/min, > 0 and < MAX_RPM, finite, no repeats), sorted; one-line
    RangeError naming the field."""
    try:
        rpm = np.atleast_1d(np.asarray(rpm, dtype=float))
    except (TypeError, ValueError):
        raise RangeError("rpm: must be a list of numbers (rev/min)", "rpm") from None
    if rpm.ndim != 1 or rpm.size < 1:
        raise RangeError("rpm: must be one or more numbers (rev/min)", "rpm")
    if not np.all(np.isfinite(rpm)):
        raise RangeError("rpm: values must be finite numbers (rev/min)", "rpm", rule="finite")
    if np.unique(rpm).size != rpm.size:
        raise RangeError("rpm: values must not repeat", "rpm", rule="unique")
    if np.any(rpm <= 0) or np.any(rpm >= MAX_RPM):
        raise RangeError(f"rpm: values must be > 0 and < {MAX_RPM:g} rev/min", "rpm",
                         rule="below", bound=MAX_RPM, unit="rev/min")
    return np.sort(rpm)


def held_point_config(config, rpm: float, controller: str):
    """The config of one point: the top drive's set speed ``rpm`` (rev/min) with ``controller``."""
    return with_controller(config.with_top(rpm=float(rpm)), controller)


def held_point_task(point: dict, config: dict, settings: dict) -> dict:
    """One point (runs on a Dask worker): simulate the held model at the point's rpm and return
    its metrics (HELD_METRICS)."""
    s = SweepSettings(**settings)
    cfg = held_point_config(config_from_dict(config), point["rpm"], point["controller"])
    result = simulate(Model(cfg), duration=s.duration_s, window_s=s.window_s,
                      dt_out=s.dt_out_s, start=s.start)
    resp = result.response
    if resp.status != 0:
        raise RuntimeError(f"{resp.message} at t = {resp.stats['t_reached']:.3g} s")
    summary = result.summary()
    m = {k: v for k, v in result.metrics.items() if k in HELD_METRICS}
    for key in ("surface_torque_mean_nm", "surface_torque_min_nm", "surface_torque_max_nm",
                "surface_torque_peak_nm", "hook_load_mean_n", "motor_torque_max_nm"):
        m[key] = summary.get(key)
    hi, lo = m["surface_torque_max_nm"], m["surface_torque_min_nm"]
    m["surface_torque_swing_nm"] = None if hi is None or lo is None else float(hi - lo)
    m["torque_limited"] = bool(result.gains is not None and m["motor_torque_max_nm"] is not None
                               and m["motor_torque_max_nm"] >= result.gains.torque_limit * (1 - 1e-9))
    m["solver_status"] = resp.message
    m["wall_time_s"] = float(resp.wall_time_s)
    return json_ready(m)


def is_free(metrics: dict, ssi_max: float) -> bool:
    """The criterion of the module docstring on one point's metrics."""
    ssi = metrics.get("ssi")
    return (ssi is not None and ssi < ssi_max and metrics.get("stick_fraction") == 0.0
            and not metrics.get("torque_limited", False))


def stick_free_rpm(rpm, free) -> float | None:
    """The lowest rpm of ``rpm`` (sorted ascending) from which every higher one is ``free``
    (bool, same length; a failed point is not free); None when the highest is not free."""
    rpm, free = np.asarray(rpm, dtype=float), np.asarray(free, dtype=bool)
    if rpm.shape != free.shape or rpm.ndim != 1 or rpm.size < 1:
        raise InputError("rpm, free: must be 1-D of one length")
    if np.any(np.diff(rpm) <= 0):
        raise InputError("rpm: must be sorted ascending without repeats")
    if not free[-1]:
        return None
    k = rpm.size - 1
    while k > 0 and free[k - 1]:
        k -= 1
    return float(rpm[k])


def _column(records, key):
    """(n,) the metric ``key`` of each record, NaN where a point failed or has none."""
    out = np.full(len(records), np.nan)
    for i, rec in enumerate(records):
        if rec["status"] == "ok":
            v = rec["metrics"].get(key)
            out[i] = np.nan if v is None else float(v)
    return out


@dataclass
class HeldSeverityMap(Result):
    """Start-up stick-slip of an off-bottom string in a curved well over rpm for one controller
    (held_sweep).

    rpm (n,) rev/min: the swept set speeds; records: the sweep engine's record of every point;
    ssi, stick_fraction (n,); torque_mean, torque_swing, torque_peak (n,) N m: the surface
    torque's mean and max − min over the window and |peak| over the run; NaN where a point
    failed; free (n,): free of stick-slip (module docstring); status (n,): "ok" | "error";
    computed, skipped: points run now and found done; wall_time_s: of the sweep; settings,
    ssi_max: how the points were simulated and judged.

    write(dir) writes severity.csv (HELD_COLUMNS), rpm_map.png and summary.json."""

    controller: str
    rpm: np.ndarray
    records: list[dict]
    ssi: np.ndarray
    stick_fraction: np.ndarray
    torque_mean: np.ndarray
    torque_swing: np.ndarray
    torque_peak: np.ndarray
    free: np.ndarray
    status: np.ndarray
    computed: int = 0
    skipped: int = 0
    wall_time_s: float = 0.0
    settings: SweepSettings | None = None
    ssi_max: float = 0.5

    kind = "held_severity"

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of severity.csv."""
        return dict(HELD_COLUMNS)

    @property
    def failed(self) -> int:
        return int((self.status == "error").sum())

    def stick_free_rpm(self) -> float | None:
        """The lowest swept rpm from which every higher swept rpm is free (None: not in range)."""
        return stick_free_rpm(self.rpm, self.free)

    def _data(self) -> HeldSeverityData:
        return HeldSeverityData(self.rpm, self.ssi, self.stick_fraction, self.torque_mean,
                                self.torque_swing, self.status, self.controller,
                                self.stick_free_rpm(), self.ssi_max)

    def plot(self, ax=None):
        """SSI and stick fraction, and the surface torque's mean and swing, against rpm."""
        return plot_held_severity(self._data(), ax=ax)

    def figures(self) -> dict:
        return {"rpm_map": self.plot()}

    def summary(self) -> dict:
        """summary.json: point counts, the criterion, the stick-free rpm, the settings."""
        free_rpm = self.stick_free_rpm()
        return {
            "map": "rpm sweep, off bottom, held-lateral model", "controller": self.controller,
            "points": int(self.rpm.size), "computed": self.computed, "skipped": self.skipped,
            "failed": self.failed, "stick_slip_points": int(np.nansum(self.stick_fraction > 0)),
            "free_points": int(self.free.sum()), "ssi_max": self.ssi_max,
            "rpm_min": float(self.rpm[0]), "rpm_max": float(self.rpm[-1]),
            "stick_free_rpm": free_rpm,
            "settings": asdict(self.settings or SweepSettings(start=DEFAULT_START)),
            "wall_time_s": self.wall_time_s,
        }

    def to_dict(self) -> dict:
        return {**self.summary(), **json_ready({
            "rpm": self.rpm, "ssi": self.ssi, "stick_fraction": self.stick_fraction,
            "surface_torque_mean_nm": self.torque_mean,
            "surface_torque_swing_nm": self.torque_swing,
            "surface_torque_peak_nm": self.torque_peak, "free": self.free,
            "status": self.status.tolist(), "records": self.records})}

    def report_spec(self) -> ReportSpec:
        return ReportSpec(
            "held_severity", "Off bottom in a curved well: start-up stick-slip over rpm (sweep)",
            intro="One start-up per set speed with the held-lateral model (the lateral DOFs held "
                  "at the string's static state in the hole, the bit off bottom); a point is free "
                  "when the bit never sticks in the metrics window and its SSI is below the "
                  "criterion. The stick-free rpm is the lowest swept speed from which every "
                  "higher one is free.",
            rows=(Row("controller", "controller", None), Row("points", "points", "d"),
                  Row("computed in the last run", "computed", "d"),
                  Row("already done (resumed)", "skipped", "d"), Row("failed", "failed", "d"),
                  Row("with stick-slip", "stick_slip_points", "d"),
                  Row("free of stick-slip", "free_points", "d"),
                  Row("stick-free rpm", "stick_free_rpm", ".0f", 1.0, " rpm"),
                  Row("start", "settings.start", None),
                  Row("simulated time per point", "settings.duration_s", ".3g", 1.0, " s"),
                  Row("metrics window", "settings.window_s", ".3g", 1.0, " s"),
                  Row("wall time", "wall_time_s", ".1f", 1.0, " s")),
            figures=(("rpm_map.png", "Bit-speed stick-slip (SSI, stick fraction) and the surface "
                                     "torque's mean and swing over the window, against rpm."),))

    def write(self, out_dir) -> list[Path]:
        """severity.csv, rpm_map.png and summary.json."""
        out = output_dir(out_dir)
        engine.write_records_csv(self.records, out / "severity.csv", list(HELD_METRICS))
        paths = [out / "severity.csv"] + self._save_figures(out)
        return paths + [write_json(out / "summary.json", self.summary())]


def _map_of(controller, rpm, outcome, settings, ssi_max) -> HeldSeverityMap:
    by_key = {engine.point_key(r["point"]): r for r in outcome.records}
    records = [by_key[engine.point_key({"rpm": float(r), "controller": controller})] for r in rpm]
    status = np.array([rec["status"] for rec in records], dtype=object)
    free = np.array([rec["status"] == "ok" and is_free(rec["metrics"], ssi_max)
                     for rec in records], dtype=bool)
    return HeldSeverityMap(
        controller=controller, rpm=rpm, records=records, ssi=_column(records, "ssi"),
        stick_fraction=_column(records, "stick_fraction"),
        torque_mean=_column(records, "surface_torque_mean_nm"),
        torque_swing=_column(records, "surface_torque_swing_nm"),
        torque_peak=_column(records, "surface_torque_peak_nm"), free=free, status=status,
        computed=outcome.computed, skipped=outcome.skipped, wall_time_s=outcome.wall_time_s,
        settings=settings, ssi_max=ssi_max)


def held_sweep(config, rpm, controller: str, out_dir, settings: SweepSettings | None = None, *,
               scheduler: str | None = None, n_workers: int = 2, progress=None,
               retry_failed: bool = False, ssi_max: float = 0.5, notice=None) -> HeldSeverityMap:
    """Simulate an off-bottom held-lateral ``config`` at every ``rpm`` (rev/min) with
    ``controller`` (settings default: 60 s from standstill, a 20 s window). Writes the records,
    severity.csv, rpm_map.png and summary.json into ``out_dir``; resumes what it finds there."""
    check_held_config(config)
    if settings is not None and not isinstance(settings, SweepSettings):
        raise TypeError(f"settings: expected SweepSettings, got {type(settings).__name__}")
    if controller not in ALL_CONTROLLERS:
        raise InputError(f"controller = {controller!r}: must be one of {', '.join(ALL_CONTROLLERS)}")
    settings = settings or SweepSettings(start=DEFAULT_START)
    if settings.start == "standstill" and controller == "constant_speed":
        raise InputError("controller = 'constant_speed': a rotary table at constant speed cannot "
                         "start the string from standstill; use a top drive (stiff, soft, "
                         "torque_feedback)")
    if not (math.isfinite(ssi_max) and ssi_max > 0):
        raise InputError(f"ssi_max = {ssi_max}: must be a finite number > 0")
    rpm = check_rpm(rpm)
    # the controller's tuning on this string, checked before any worker starts
    Model(held_point_config(config, rpm[0], controller))
    points = [{"rpm": float(r), "controller": controller} for r in rpm]
    meta = {"config_sha256": config_digest(config), "controller": controller,
            "kind": "held_rpm", "settings": asdict(settings)}
    task = functools.partial(held_point_task, config=config.to_dict(), settings=asdict(settings))
    if scheduler != engine.SERIAL:
        warm_up(config, points[0], settings, notice, task=task)
    outcome = engine.run_sweep(task, points, Path(out_dir), meta=meta, scheduler=scheduler,
                               n_workers=n_workers, progress=progress, retry_failed=retry_failed)
    res = _map_of(controller, rpm, outcome, settings, ssi_max)
    res.write(out_dir)
    return res


@dataclass
class HeldRecommendation(Result):
    """The stick-free rpm of an off-bottom string in a curved well per controller
    (held_recommend). maps: {controller: HeldSeverityMap}; stick_free: {controller: rpm or
    None}. write(dir): recommendation.json and stick_free.png."""

    maps: dict
    ssi_max: float

    kind = "held_recommendation"

    def to_dict(self) -> dict:
        out = {
            "criterion": {
                "free": f"simulation ok, stick_fraction = 0 and SSI < {self.ssi_max:g} in the "
                        "metrics window, motor below its torque limit",
                "stick_free_rpm": "the lowest swept rpm from which every higher swept rpm is "
                                  "free (null: the highest swept rpm still sticks)",
                "best_controller": "the lowest stick-free rpm; ties go to the controller with "
                                   "more free points",
            },
            "controllers": {},
        }
        for name, m in self.maps.items():
            r = m.stick_free_rpm()
            below = None if r is None or r == m.rpm[0] else float(m.rpm[m.rpm < r][-1])
            out["controllers"][name] = {
                "stick_free_rpm": r, "highest_not_free_rpm": below,
                "free_below_range": bool(r is not None and r == m.rpm[0]),
                "free_points": int(m.free.sum()), "points": int(m.rpm.size),
                "failed": m.failed, "rpm_min": float(m.rpm[0]), "rpm_max": float(m.rpm[-1])}
        ranked = [(-c["stick_free_rpm"], c["free_points"], n)
                  for n, c in out["controllers"].items() if c["stick_free_rpm"] is not None]
        out["best_controller"] = max(ranked)[2] if ranked else None
        return out

    def summary(self) -> dict:
        d = self.to_dict()
        return {"best_controller": d["best_controller"],
                "stick_free_rpm": {n: c["stick_free_rpm"] for n, c in d["controllers"].items()}}

    def plot(self, ax=None):
        return plot_held_recommendation({n: m._data() for n, m in self.maps.items()}, ax=ax)

    def figures(self) -> dict:
        return {"stick_free": self.plot()}

    def report_spec(self) -> ReportSpec:
        return ReportSpec(
            "held_recommendation", "Off bottom in a curved well: the stick-free rpm",
            "recommendation.json",
            intro="Per controller the lowest swept set speed from which every higher one starts "
                  "up from standstill without stick-slip in the metrics window.",
            rows=(Row("best controller", "best_controller", None),)
            + tuple(r for name in self.maps for r in (
                Row(f"{name}: free points", f"controllers.{name}.free_points", "d"),
                Row(f"{name}: stick-free rpm", f"controllers.{name}.stick_free_rpm", ".0f", 1.0,
                    " rpm"),
                Row(f"{name}: highest rpm not free",
                    f"controllers.{name}.highest_not_free_rpm", ".0f", 1.0, " rpm"))),
            figures=(("stick_free.png", "Stick fraction against rpm per controller, with the "
                                        "stick-free rpm marked."),))

    def write(self, out_dir) -> list[Path]:
        out = output_dir(out_dir)
        return [write_json(out / "recommendation.json", self.to_dict())] + self._save_figures(out)


def held_recommend(config, controllers, rpm, out_dir, settings: SweepSettings | None = None, *,
                   ssi_max: float = 0.5, scheduler: str | None = None, n_workers: int = 2,
                   progress=None, notice=None) -> HeldRecommendation:
    """Sweep each controller (resumable, out_dir/<controller>/) over ``rpm`` and give the
    stick-free rpm of each."""
    controllers = controller_list(controllers)
    out = Path(out_dir)
    maps = {}
    for c in controllers:
        maps[c] = held_sweep(config, rpm, c, out / c, settings, scheduler=scheduler,
                             n_workers=n_workers, ssi_max=ssi_max, notice=notice,
                             progress=None if progress is None else functools.partial(progress, c))
    rec = HeldRecommendation(maps=maps, ssi_max=ssi_max)
    rec.write(out)
    return rec


__all__ = ["held_sweep", "held_recommend", "stick_free_rpm", "is_free", "check_rpm",
           "HeldSeverityMap", "HeldRecommendation", "HELD_COLUMNS", "HELD_METRICS"]
