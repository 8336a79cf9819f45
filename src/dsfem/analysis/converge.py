"""Mesh convergence of the stick-slip answer (docs/theory/damping.md): `dsfem converge CONFIG`.

The case runs at 1x, 2x, 4x, 8x ... the elements of every section (`levels` of them), with the
integrator's tolerance tightened tenfold per level as well, so that numerical dissipation of the
integrator cannot hide a mode the model leaves undamped. Each level gives the stick-slip metrics
of dsfem.analysis.metrics over the last `window` seconds and the dominant frequency of the bit speed.

Verdict: "converged" when every metric moved by less than 1 % between the last two levels (the
stick fraction, itself a fraction of the window, by less than 0.01 of it), else "not
converged", with the reasons visible in the rows: a frequency of the bit speed that rises with
refinement (a mode the mesh resolves only as it is refined, left undamped by the model), or the
metrics that moved, or an integration that stopped. Two frequencies are watched: the largest
spectral peak (on the paper case it stays the 0.26 Hz limit cycle even at 8x, where a 13 Hz
mode rides on it) and 1/period of the time-domain detector (0.26 -> 0.26 -> 0.47 -> 12.9 Hz
there, measured).

In a borehole (a config with a wall) each level also carries the lateral answer (``row["lateral"]``,
dsfem.analysis.whirl.lateral_summary over the same window): the string-wide contact share, impacts
per second and peak side force, and at each monitored node its orbit RMS and whirl label. They
enter the verdict: a lateral metric that moves by 1 % or more between the last two levels (relative,
LATERAL_METRICS), or a whirl label that changes, makes it "not converged", with that reason. The
finest level's window is also split in halves (of whole stick-slip periods, which load the lateral
motion once each); when the verdict is "not converged" on lateral grounds and the lateral metrics
(or an orbit RMS) differ between the halves by 1 % or more, the reason says so: the lateral motion is not a steady state over the window (a
start-up transient, or impacting motion that is irregular), which a finer mesh cannot converge.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dsfem.errors import InputError
from dsfem.io.plots import plot_convergence
from dsfem.io.results import ReportSpec, Result, json_ready, output_dir, write_json
from dsfem.io.window import last_window
from dsfem.model.borehole import Borehole
from dsfem.model.config import config_from_dict
from dsfem.dynamics.integrate import STATUS_INTERRUPTED
from dsfem.model.drillstring import Model, check_history_memory
from dsfem.model.options import check_times
from dsfem.analysis.stickslip import DEFAULT_TOLERANCES, DT_OUT, simulate
from dsfem.dynamics.registry import resolve
from dsfem.analysis.whirl import lateral_summary, wall_forces

#: metric keys of a level row that the verdict compares, relative change unless noted
METRICS = ("peak_ratio", "ssi", "stick_fraction", "period_s", "tob_mean_nm",
           "dominant_frequency_hz")
THRESHOLD = 0.01
#: a run stops before its last level (stop_early) once a metric moved by this many times
#: THRESHOLD between two levels: the answer is already far from converged, and each finer level
#: costs several times the last one
STOP_FACTOR = 10.0
#: the most levels a run may ask for: 2**9 = 512 times the elements of every section
MAX_LEVELS = 10
#: cost of a level over the one before when only one is known: twice the DOF, and at least
#: twice the steps (explicit schemes: the highest element mode rises; implicit: the tolerance)
FIRST_GROWTH = 4.0
#: the surface torque's metrics of a level (simulate's surface_torque_*_nm over the window),
#: relative change; judged with METRICS where the row has them (a top drive turns the string)
TORQUE_METRICS = ("surface_torque_mean_nm", "surface_torque_min_nm", "surface_torque_max_nm")
TORQUE_COLUMNS = {k: ("N m", f"the string torque at the top over the window: its {k.split('_')[2]}")
                  for k in TORQUE_METRICS}
#: string-wide lateral metrics of a level in a borehole (row["lateral"]), relative change
LATERAL_METRICS = ("contact_fraction", "impacts_per_s", "max_contact_force_n")


def refined(config, factor: int):
    """The config with every section's element count multiplied by factor. Monitored nodes
    ([output] nodes) keep their place on the string: node k becomes factor (k − 1) + 1."""
    data = config.to_dict()
    for s in data["sections"]:
        s["elements"] = int(s["elements"]) * int(factor)
    if "output" in data:
        data["output"]["nodes"] = [int(factor) * (k - 1) + 1 for k in data["output"]["nodes"]]
    return config_from_dict(data, source=config.source)


def dominant_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """Frequency (Hz) of the largest spectral peak of x (mean removed, Hann window), refined by
    a parabola through the log magnitudes of the peak bin and its neighbours. NaN if x is flat."""
    x = np.asarray(x, float) - np.mean(x)
    if x.size < 8 or not np.any(x != 0.0):
        return float("nan")
    dt = float(t[1] - t[0])
    spec = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    k = int(np.argmax(spec[1:])) + 1
    shift = 0.0
    if 1 <= k < spec.size - 1 and spec[k - 1] > 0 and spec[k + 1] > 0:
        a, b, c = np.log(spec[k - 1]), np.log(spec[k]), np.log(spec[k + 1])
        den = a - 2 * b + c
        shift = 0.5 * (a - c) / den if den != 0 else 0.0
    return float((k + shift) / (x.size * dt))


def change(key: str, old: float, new: float) -> float:
    """Change of a metric between two levels as the verdict measures it."""
    if np.isnan(old) and np.isnan(new):
        return 0.0
    if np.isnan(old) or np.isnan(new):
        return float("inf")
    if key == "stick_fraction":
        return abs(new - old)
    scale = max(abs(old), abs(new))
    return abs(new - old) / scale if scale > 0 else 0.0


#: keys of one level row (ConvergenceResult.levels, convergence.json)
LEVEL_COLUMNS = {
    "level": ("-", "1-based mesh level"),
    "factor": ("-", "elements of every section multiplied by this (2**(level-1))"),
    "elements": ("-", "elements of the whole string"),
    "dof": ("-", "free degrees of freedom"),
    "rtol": ("-", "relative tolerance of the integrator at this level"),
    "atol": ("-", "absolute tolerance of the integrator at this level"),
    "peak_ratio": ("-", "peak bit speed / table speed over the window"),
    "ssi": ("-", "stick-slip index (ω_max − ω_min) / (2 ω_mean)"),
    "stick_fraction": ("-", "share of the window the bit sticks"),
    "period_s": ("s", "stick-slip period (time-domain detector)"),
    "tob_mean_nm": ("N m", "mean torque on bit"),
    "dominant_frequency_hz": ("Hz", "largest spectral peak of the bit speed"),
    "wall_time_s": ("s", "wall time of the level's simulation"),
    "steps": ("-", "integrator steps"),
    "status": ("-", "'ok' or the integrator's message"),
}
#: the key a level row has in a borehole only (after LEVEL_COLUMNS)
LATERAL_COLUMN = {
    "lateral": ("-", "{contact_fraction, impacts_per_s, max_contact_force_n, window_s, nodes: "
                     "[{node, depth_m, orbit_rms_m, whirl}], halves: the same over the window's "
                     "last two stretches of whole stick-slip periods}"),
}


@dataclass
class ConvergenceResult(Result):
    """The stick-slip metrics at each mesh level and the verdict (converge).

    levels: one dict per level (LEVEL_COLUMNS); verdict: "converged" or "not converged";
    reason: why not (empty when converged); changes: {metric: change between the last two
    levels} as the verdict measures it (relative, the stick fraction absolute).

    write(dir) writes convergence.json (to_dict) and convergence.txt (table()); plot() draws
    each metric relative to the finest level against the DOF.
    """

    levels: list[dict]
    verdict: str
    reason: str
    changes: dict
    #: levels asked for (more than len(levels) when the run stopped early or was interrupted)
    levels_requested: int | None = None
    #: "ok", "stopped early" (stop_early) or "interrupted" (Ctrl-C: the finished levels only)
    status: str = "ok"

    #: `dsfem converge --out` writes the JSON and the table only, as before plot() existed
    writes_figures = False
    kind = "convergence"

    def report_spec(self) -> ReportSpec:
        return ReportSpec("convergence", "Mesh convergence", "convergence.json")

    def write_status(self) -> str:
        return self.status

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{key: (unit, meaning)} of one level row (with ``lateral`` in a borehole)."""
        walled = any("lateral" in r for r in self.levels)
        driven = any(TORQUE_METRICS[0] in r for r in self.levels)
        return {**LEVEL_COLUMNS, **(LATERAL_COLUMN if walled else {}),
                **(TORQUE_COLUMNS if driven else {})}

    def to_dict(self) -> dict:
        """JSON-ready: NaN and infinite numbers become None."""
        out = {"levels": self.levels, "verdict": self.verdict, "reason": self.reason,
               "changes_last_two_levels": self.changes}
        if self.status != "ok":  # a finished run's file stays as it was
            out.update(status=self.status, levels_requested=self.levels_requested)
        return json_ready(out)

    def summary(self) -> dict:
        """The verdict, its reason, the changes and the finest level's DOF."""
        return json_ready({"verdict": self.verdict, "reason": self.reason,
                           "levels": len(self.levels), "status": self.status,
                           "levels_requested": self.levels_requested or len(self.levels),
                           "finest_dof": self.levels[-1]["dof"] if self.levels else None,
                           "changes_last_two_levels": self.changes})

    def plot(self, ax=None):
        """Each compared metric relative to its finest-level value against the DOF."""
        return plot_convergence(self.levels, METRICS, ax=ax)

    def figures(self) -> dict:
        return {"convergence": self.plot()}

    def write(self, out_dir) -> list[Path]:
        """convergence.json and convergence.txt (``dsfem converge --out``)."""
        out = output_dir(out_dir)
        path = out / "convergence.txt"
        path.write_text(self.table() + "\n")
        return [write_json(out / "convergence.json", self.to_dict()), path]

    def table(self) -> str:
        head = (f"{'level':>5} {'x':>3} {'elem':>5} {'DOF':>5} {'rtol':>7} {'peak':>7} {'SSI':>7} "
                f"{'stick':>6} {'period s':>9} {'TOB mean':>9} {'f_dom Hz':>9} {'wall s':>7}")
        lines = [head]
        for r in self.levels:
            lines.append(
                f"{r['level']:>5} {r['factor']:>3} {r['elements']:>5} {r['dof']:>5} {r['rtol']:>7.0e} "
                f"{r['peak_ratio']:>7.4f} {r['ssi']:>7.4f} {r['stick_fraction']:>6.3f} "
                f"{r['period_s']:>9.4f} {r['tob_mean_nm']:>9.1f} {r['dominant_frequency_hz']:>9.4f} "
                f"{r['wall_time_s']:>7.2f}" + ("" if r["status"] == "ok" else f"  {r['status']}"))
        lines += _lateral_table(self.levels)
        if self.levels and self.levels[0].get(TORQUE_METRICS[0]) is not None:
            lines.append("surface torque over the window, N m (mean, min, max):")
            lines += [f"{r['level']:>5} " + " ".join(f"{r[k]:>10.1f}" for k in TORQUE_METRICS)
                      for r in self.levels if r.get(TORQUE_METRICS[0]) is not None]
        if self.changes:
            lines.append("change between the last two levels: " + ", ".join(
                f"{k} {v * 100:.3g} %" if k != "stick_fraction" else f"{k} {v:.3g}"
                for k, v in self.changes.items()))
        if self.status == "interrupted":
            lines.append(f"interrupted: {len(self.levels)} of {self.levels_requested} levels "
                         "finished (the rows above)")
        lines.append(f"verdict: {self.verdict}" + (f" ({self.reason})" if self.reason else ""))
        return "\n".join(lines)


def _lateral_table(rows: list[dict]) -> list[str]:
    """The lateral rows of a borehole config (none without a wall): string-wide contact share,
    impacts per s, peak side force, and orbit RMS (mm) and whirl label at each monitored node."""
    if not rows or rows[0].get("lateral") is None:
        return []
    nodes = rows[0]["lateral"]["nodes"]
    labels = [f"{n['depth_m']:.0f} m: mm, whirl" for n in nodes]
    head = (f"{'level':>5} {'contact':>8} {'impacts/s':>9} {'F_max N':>8}"
            + "".join(f" {label:>22}" for label in labels))
    lines = ["lateral (over the same window):", head]
    for r in rows:
        lat = r.get("lateral")
        if lat is None:
            continue
        rms = ["n/a" if n["orbit_rms_m"] is None else f"{1e3 * n['orbit_rms_m']:.3f}"
               for n in lat["nodes"]]
        cells = "".join(f" {x:>12} {str(n['whirl']):>9}" for x, n in zip(rms, lat["nodes"]))
        lines.append(f"{r['level']:>5} {lat['contact_fraction']:>8.5f} {lat['impacts_per_s']:>9.3f} "
                     f"{lat['max_contact_force_n']:>8.0f}" + cells)
    return lines


def lateral_changes(a: dict, b: dict) -> dict:
    """{metric: relative change} of the lateral metrics between two levels' row["lateral"]:
    LATERAL_METRICS and, per monitored node (matched by position), "orbit_rms_m@<depth> m"."""
    out = {k: change(k, a[k], b[k]) for k in LATERAL_METRICS}
    for na, nb in zip(a["nodes"], b["nodes"]):
        ra = float("nan") if na["orbit_rms_m"] is None else na["orbit_rms_m"]
        rb = float("nan") if nb["orbit_rms_m"] is None else nb["orbit_rms_m"]
        out[f"orbit_rms_m@{nb['depth_m']:.0f} m"] = change("orbit_rms_m", ra, rb)
    return out


def _lateral_reasons(rows: list[dict]) -> tuple[list[str], dict]:
    """Reasons of the verdict from the lateral metrics of the last two levels (none without a
    wall) and their changes."""
    a, b = rows[-2].get("lateral"), rows[-1].get("lateral")
    if a is None or b is None:
        return [], {}
    changes = lateral_changes(a, b)
    reasons = []
    moved = [k for k, v in changes.items() if v >= THRESHOLD]
    if moved:
        reasons.append("lateral metrics moved by 1 % or more between the last two levels: "
                       + ", ".join(moved))
        window = b.get("window_s")
        if "impacts_per_s" in moved and window and abs(
                a["impacts_per_s"] - b["impacts_per_s"]) * window <= 1.0 + 1e-9:
            reasons.append(f"the impacts differ by one blow in the {window:g} s window: rare "
                           "events, which a longer window counts")
    flips = [f"{nb['depth_m']:.0f} m ({na['whirl']} -> {nb['whirl']})"
             for na, nb in zip(a["nodes"], b["nodes"]) if na["whirl"] != nb["whirl"]]
    if flips:
        reasons.append("the whirl label changes between the last two levels at " + ", ".join(flips))
    if moved or flips:
        halves = b.get("halves")
        if halves is not None:
            within = lateral_changes(*halves)
            worst = max(within, key=within.get)
            if within[worst] >= THRESHOLD:
                reasons.append(
                    f"within the finest level's window the lateral metrics differ between its "
                    f"halves by up to {within[worst] * 100:.3g} % ({worst}): the lateral motion is "
                    "not a steady state over the window (a start-up transient or irregular, "
                    "chaotic impacts), which a finer mesh cannot converge; do not quote these "
                    "lateral numbers")
    return reasons, changes


def level_lateral(model, res, window_s: float) -> dict | None:
    """The lateral part of a level row from simulate()'s result on `model` (None without a
    wall): the lateral summary's string-wide metrics and monitored nodes over the window, and
    (``halves``) the same over the last two stretches of whole stick-slip periods that fit in
    it, half of it each (plain halves without a period)."""
    lat = res.lateral
    if lat is None:
        return None
    out = _lateral_entry(lat)
    resp = res.response
    done = np.isfinite(resp.e[:, 0])
    t, e, ed = resp.t[done], resp.e[done], resp.ed[done]
    span = float(lat["window_s"])
    # halves of whole stick-slip periods where there is one (the imbalance and the torsion load
    # the lateral motion once per period: halves of a fraction of a period differ even in a
    # periodic state), else plain halves
    period = float(res.metrics.get("period_s", float("nan")))
    half = 0.5 * span
    if np.isfinite(period) and 0 < period <= half:
        half = period * np.floor(half / period)
    end = np.searchsorted(t, t[-1] - half + 1e-9)  # the first half ends where the second starts
    if end < 16 or t.size - end < 8 or t[end - 1] - t[0] < half - 1e-9:
        out["halves"] = None
        return out
    hole = Borehole(model)
    forces = wall_forces(hole, e, ed)
    first = lateral_summary(model, hole, t[:end], e[:end], forces[:end], half)
    second = lateral_summary(model, hole, t, e, forces, half)
    out["halves"] = [_lateral_entry(h) for h in (first, second)]
    return out


def _lateral_entry(lat: dict) -> dict:
    """The string-wide metrics and monitored nodes of a lateral_summary, as a level keeps them."""
    out = {k: float(lat[k]) for k in LATERAL_METRICS}
    out["window_s"] = float(lat["window_s"])
    out["nodes"] = [{"node": int(e["node"]), "depth_m": float(e["depth_m"]),
                     "orbit_rms_m": e["orbit_rms_m"], "whirl": e["whirl"]}
                    for e in lat["nodes"].values()]
    return out


def _verdict(rows: list[dict]) -> tuple[str, str, dict]:
    failed = [r for r in rows if r["status"] != "ok"]
    if len(rows) < 2:
        return "not converged", "one level cannot show convergence: use --levels 2 or more", {}
    a, b = rows[-2], rows[-1]
    judged = METRICS + tuple(k for k in TORQUE_METRICS if a.get(k) is not None
                             and b.get(k) is not None)
    changes = {k: change(k, a[k], b[k]) for k in judged}
    moved = [k for k in judged if changes[k] >= THRESHOLD]
    reasons = []
    if failed:
        reasons.append("the integration stopped at level " + ", ".join(
            f"{r['level']} ({r['status']})" for r in failed))
    # two views of the frequency: the largest spectral peak (the limit cycle, even when a
    # high-frequency mode rides on it) and 1/period of the time-domain period detector (which
    # follows the oscillation that sets the bit speed's crossings)
    for label, freq in (("dominant frequency of the bit speed",
                         [r["dominant_frequency_hz"] for r in rows]),
                        ("oscillation frequency of the bit speed (1/period)",
                         [1.0 / r["period_s"] if r["period_s"] > 0 else float("nan")
                          for r in rows])):
        if all(np.isfinite(freq[-2:])) and freq[-1] > freq[-2] * (1 + THRESHOLD):
            reasons.append(f"the {label} rises with refinement ("
                           + " -> ".join(f"{f:.3g}" for f in freq)
                           + " Hz): an unresolved high-frequency mode that the model leaves "
                             "undamped")
    if moved:
        reasons.append("moved by 1 % or more between the last two levels: " + ", ".join(moved))
    lateral, lat_changes = _lateral_reasons(rows)
    reasons += lateral
    changes.update(lat_changes)
    if not reasons:
        return "converged", "", changes
    return "not converged", "; ".join(reasons), changes


def predicted_wall_time(walls: list[float]) -> float | None:
    """Predicted wall time (s) of the next level from those of the levels run: the last one
    times the growth between the last two (FIRST_GROWTH after one level); None before any."""
    if not walls:
        return None
    growth = FIRST_GROWTH if len(walls) < 2 or walls[-2] <= 0 else max(walls[-1] / walls[-2], 1.0)
    return walls[-1] * growth


def _far_moved(rows: list[dict]) -> list[str]:
    """The metrics (METRICS) that moved by STOP_FACTOR x THRESHOLD or more between the last two
    levels, with the change, e.g. ["peak_ratio 12.9 %"]."""
    if len(rows) < 2:
        return []
    out = []
    for k in METRICS:
        c = change(k, rows[-2][k], rows[-1][k])
        limit = STOP_FACTOR * THRESHOLD
        if c >= limit:
            out.append(f"{k} (n/a at one of them)" if not np.isfinite(c) else
                       f"{k} {c:.3g}" if k == "stick_fraction" else f"{k} {100 * c:.3g} %")
    return out


def check_levels(config, levels: int, duration: float, dt_out: float, lateral: bool = True) -> None:
    """Refuse (one line) a level count above MAX_LEVELS, or whose finest level's stored time
    history (outputs x states) would not fit in the available memory."""
    if not 1 <= levels <= MAX_LEVELS:
        raise InputError(f"levels = {levels}: must be between 1 and {MAX_LEVELS} "
                         f"({2 ** (MAX_LEVELS - 1)}x the elements at the finest)")
    base = Model(config, lateral=lateral)
    finest_dof = base.n_dof * 2 ** (levels - 1)  # DOF grow with the nodes: about twice a level
    check_history_memory(int(round(duration / dt_out)) + 1, 2 * finest_dof,
                         f"level {levels} ({2 ** (levels - 1)}x the elements, about "
                         f"{finest_dof} DOF)", "ask for fewer levels or a shorter duration")


def converge(config, levels: int = 4, duration: float = 60.0, window: float = 20.0,
             method: str = "implicit", rtol: float | None = None, atol: float | None = None,
             tighten: float = 10.0, lateral: bool = True, progress=None,
             before_level=None, level_progress=None, stop_early: bool = True,
             on_interrupt: str = "raise", start: str = "rest") -> ConvergenceResult:
    """Run the stick-slip case at 2**i times the elements, i = 0 .. levels-1, the tolerance
    divided by tighten**i (from rtol, atol, default the method's), and judge convergence.

    progress(row): called with each finished level's row. before_level(info): called before
    each level with {"level", "levels", "factor", "elements", "dof", "rtol", "predicted_s"}
    (predicted_wall_time of the levels run so far; None for the first). level_progress(level):
    returns the simulate progress callable(t_reached, t_end) of that level, or None.
    stop_early: stop after a level at which a metric moved by STOP_FACTOR x THRESHOLD or more
    (verdict "not converged", the reason names the metrics and the levels left out).
    on_interrupt: Ctrl-C raises KeyboardInterrupt ("raise"), or ("stop") returns the finished
    levels with status "interrupted". start: simulate's start ("rest", "steady", "standstill").
    With a top drive each row also has the surface torque's TORQUE_METRICS, which the verdict
    judges as METRICS; a config with [dynamics] lateral = "held" runs the held-lateral model at
    every level."""
    if not isinstance(levels, (int, np.integer)) or isinstance(levels, bool):
        raise InputError(f"levels = {levels!r}: must be an integer between 1 and {MAX_LEVELS}")
    if on_interrupt not in ("raise", "stop"):
        raise InputError(f"on_interrupt = {on_interrupt!r}: must be 'raise' or 'stop'")
    check_times(duration, window, names=("duration", "window", "dt_out"))
    if not tighten >= 1.0:
        raise InputError(f"tighten = {tighten}: must be >= 1")
    scheme = resolve(method, reduced=False, exponential=False)  # the full model's scheme
    check_levels(config, int(levels), duration, DT_OUT, lateral)
    r0 = DEFAULT_TOLERANCES[scheme][0] if rtol is None else rtol
    a0 = DEFAULT_TOLERANCES[scheme][1] if atol is None else atol
    rows, walls, status, stop_reason = [], [], "ok", ""
    for i in range(levels):
        factor = 2 ** i
        cfg = refined(config, factor)
        model = Model(cfg, lateral=lateral)
        rt, at = r0 / tighten ** i, a0 / tighten ** i
        elements = sum(x.elements for x in cfg.sections)
        if before_level is not None:
            before_level({"level": i + 1, "levels": levels, "factor": factor,
                          "elements": elements, "dof": model.n_dof, "rtol": rt,
                          "predicted_s": predicted_wall_time(walls)})
        began = time.perf_counter()
        try:
            res = simulate(model, duration=duration, window_s=window, method=method, rtol=rt,
                           atol=at, on_interrupt="stop", start=start,
                           progress=None if level_progress is None else level_progress(i + 1))
        except KeyboardInterrupt:  # before anything worth keeping of this level
            res = None
        if res is None or res.response.status == STATUS_INTERRUPTED:
            if on_interrupt == "raise":
                raise KeyboardInterrupt
            status = "interrupted"
            break
        wall = time.perf_counter() - began
        walls.append(wall)
        m = res.metrics
        s = res.series
        keep = last_window(s["t_s"], m["window_s"]) & np.isfinite(s["bit_speed_rad_s"])
        row = {"level": i + 1, "factor": factor, "elements": elements,
               "dof": model.n_dof, "rtol": rt, "atol": at,
               "peak_ratio": float(m["peak_ratio"]), "ssi": float(m["ssi"]),
               "stick_fraction": float(m["stick_fraction"]), "period_s": float(m["period_s"]),
               "tob_mean_nm": float(m["tob_mean_nm"]),
               "dominant_frequency_hz": dominant_frequency(s["t_s"][keep],
                                                           s["bit_speed_rad_s"][keep]),
               "wall_time_s": wall, "steps": res.response.stats.get("steps"),
               "status": "ok" if res.response.ok else res.response.message}
        if model.has_top_drive:
            summary = res.summary()
            row.update({k: summary.get(k) for k in TORQUE_METRICS})
        lateral_row = level_lateral(model, res, window)
        if lateral_row is not None:  # a wall-less config's rows stay as they were
            row["lateral"] = lateral_row
        rows.append(row)
        if progress is not None:
            progress(row)
        far = _far_moved(rows)
        if stop_early and far and i + 1 < levels:
            status = "stopped early"
            left = levels - (i + 1)
            cost = predicted_wall_time(walls)
            stop_reason = (f"stopped after level {i + 1} of {levels}: between levels {i} and "
                           f"{i + 1} {', '.join(far)} moved, more than {STOP_FACTOR:g}x the "
                           f"{100 * THRESHOLD:g} % tolerance, so the answer is far from "
                           f"converged; the {left} finer level{'s' if left > 1 else ''} left out "
                           f"would have cost about {cost:.3g} s for the next alone")
            break
    if not rows:
        verdict, reason, changes = "not converged", "interrupted before the first level finished", {}
    else:
        verdict, reason, changes = _verdict(rows)
    if status == "stopped early":
        reason = stop_reason + ("; " + reason if reason else "")
        verdict = "not converged"
    elif status == "interrupted" and rows:
        reason = (f"interrupted during level {len(rows) + 1} of {levels}"
                  + ("; " + reason if reason else ""))
    return ConvergenceResult(levels=rows, verdict=verdict, reason=reason, changes=changes,
                             levels_requested=int(levels), status=status)
