"""Self-excited stick-slip at the bit (the paper's §2.2 and §4.3, Figs 12-16).

    result = dsfem.analysis.stickslip.simulate(model, duration=60.0)           # full order
    result = dsfem.analysis.stickslip.simulate(model, duration=60.0, modes=12)  # reduced
    result.metrics        # SSI, stick fraction, period, TOB statistics (dsfem.analysis.metrics)
    result.write("results/")

Start (the paper: "the initial bit speed is 110 rpm, same as the rotary speed"): the static
equilibrium under gravity and W0 with the whole string turning rigidly at the table speed,
i.e. e = 0, ė = 0 in coordinates relative to Ωt. The bit law then winds the string up.

Reduced models retain the lowest modes of the torsional and axial families: in a vertical
string with the bit held laterally nothing excites lateral motion here, so lateral modes would
carry no energy (they stay exactly zero in the full model too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from dsfem.errors import InputError
from dsfem.generated import PROP_NAMES
from dsfem.model.subsystems import string_torque_coefficient
from dsfem.dynamics.integrate import STATUS_INTERRUPTED, Dynamics, DynamicsOptions, Response
from dsfem.dynamics.registry import METHODS
from dsfem.dynamics.rock_pack import RB_ROP
from dsfem.analysis.metrics import stick_slip_metrics
from dsfem.analysis.torque_drag import breakaway_torque
from dsfem.io.plots import (BoreholeData, StickingData, StickSlipData, plot_borehole,
                            plot_stick_slip, plot_sticking, stick_slip_panels)
from dsfem.io.results import ReportSpec, Result, Row, json_number, json_ready
from dsfem.io.window import last_window
from dsfem.io.results import terminal_progress  # noqa: F401  (was defined here; kept importable)
from dsfem.model.drillstring import Model, check_history_memory
from dsfem.model.statics import static_state
from dsfem.model.curved_statics import rest_state
from dsfem.analysis.whirl import lateral_summary, monitored_nodes, wall_forces
from dsfem.model.options import check_start, check_times

#: time-series columns written to timeseries.csv (name, unit, meaning)
COLUMNS = (
    ("t_s", "s", "time"),
    ("table_speed_rad_s", "rad/s", "rotary table speed"),
    ("speed_200m_above_bit_rad_s", "rad/s", "absolute angular speed at the node nearest 200 m above the bit"),
    ("bit_speed_rad_s", "rad/s", "absolute bit speed Ω + φ̇_bit"),
    ("tob_nm", "N m", "torque on bit"),
    ("wob_n", "N", "weight on bit W0 + kf x0 sin(φ_b)"),
    ("bit_twist_rad", "rad", "bit angle relative to the table (φ_bit − φ_top)"),
    ("bit_axial_m", "m", "axial bit displacement from the static state (positive down)"),
    ("surface_torque_nm", "N m", "string torque at the top, GJ (φ1 − φ2)/l of the top element (positive drilling)"),
    ("hook_load_n", "N", "axial force the top carries: the static tension at the top plus EA (u2 − u1)/l of the top element (constant under top.feed = \"weight\")"),
)
#: extra columns with the regenerative bit ([bit.rock], docs/theory/regenerative_bit.md)
ROCK_COLUMNS = (
    ("depth_of_cut_m", "m", "depth of cut per revolution d of the regenerative bit (0: off the rock, bit bounce)"),
)
#: extra columns with a top drive (top.model = "drive")
DRIVE_COLUMNS = (
    ("motor_torque_nm", "N m", "top-drive motor torque from the controller (after the torque limit)"),
    ("top_drive_speed_rpm", "rev/min", "top-drive speed (rpm)"),
)


@dataclass
class StickSlipResult(Result):
    """One stick-slip simulation (simulate): time series, metrics and how it was computed.

    series: {column: (nt,) array} sampled every dt_out, the columns of ``columns`` (COLUMNS, and
    DRIVE_COLUMNS with a top drive; NaN after the time reached if the run stopped early);
    metrics: the stick-slip metrics over the last window (dsfem.analysis.metrics: SSI, stick
    fraction, period, TOB statistics, regime); response: the integrator's Response; model_kind:
    "full" or "reduced"; gains: the top drive's ControllerGains (None for a rotary table);
    start: "rest" or "steady"; reduction: how --modes auto chose the count (select_modes).

    summary() is summary.json (metrics, model, solver status and time reached, controller);
    to_dict() adds the computed rows of the series; write(dir) writes timeseries.csv (with
    timeseries.columns.txt), summary.json and the figures (figures(): Figs 12-16 analogues,
    the axial bit motion and, with a top drive, its speed and torques).
    """

    series: dict[str, np.ndarray]
    metrics: dict
    response: Response = field(repr=False)
    model_kind: str = "full"
    gains: object = None  # dsfem.laws.control.ControllerGains with a top drive
    start: str = "rest"
    reduction: dict | None = None  # how --modes auto chose the count (select_modes)
    lateral: dict | None = None  # in a borehole: whirl and wall contact (analysis.whirl)
    on_bottom: bool = True  # False: bit.on_bottom = false, the bit law was off
    # off bottom or from standstill: {"md_m": (nodes,), "speed_rad_s": (nt, nodes) absolute
    # angular speed of each node} for the figure of where the string sticks (sticking_map)
    sticking: dict | None = field(default=None, repr=False)
    # the held-lateral model's wall ([dynamics] lateral = "held"): {"contact_nodes",
    # "breakaway_torque_nm" μs Σ N r, "sliding_torque_nm" μk Σ N r of the static state}
    held_wall: dict | None = None

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of the series (timeseries.csv)."""
        cols = COLUMNS + (DRIVE_COLUMNS if self.gains is not None else ()) \
            + (ROCK_COLUMNS if "depth_of_cut_m" in self.series else ())
        out = {n: (u, m) for n, u, m in cols}
        for node in (self.lateral or {}).get("nodes", {}):
            out.update(node_columns(int(node)))
        return out

    def summary(self) -> dict:
        """summary.json: JSON-ready metrics and run facts (NaN and inf as null)."""
        out = {k: json_number(v) for k, v in self.metrics.items()}
        out.update({
            "model": self.model_kind,
            "dof": int(self.response.reduced_modes or self.response.n_dof),
            "wall_time_s": float(self.response.wall_time_s),
            # the computed span: less than asked for when the run stopped early (interrupted)
            "duration_s": float(self.series["t_s"][np.isfinite(self.series["bit_speed_rad_s"])][-1]
                                - self.series["t_s"][0]),
            "solver_status": self.response.message,
            **({} if self.response.status == 0 else
               {"duration_requested_s": float(self.series["t_s"][-1])}),
            "t_reached_s": float(self.response.stats.get("t_reached", self.series["t_s"][-1])),
            "solver_steps": self.response.stats.get("steps"),
            "integrator": self.response.stats.get("integrator"),
            "start": self.start,
            "top": "drive" if self.gains is not None else "constant_speed",
            "bit_law": "on" if self.on_bottom else "off (bit.on_bottom = false: no bit force or torque)",
        })
        out.update(surface_torque_metrics(self.series, self.metrics.get("window_s")))
        if self.response.reduced_modes is not None:
            out["modes"] = int(self.response.reduced_modes)
            out["static_modes"] = int(self.response.static_modes)
            out["reduction_error"] = None
        if self.reduction is not None:
            out["reduction_error"] = json_number(self.reduction["error"])
            out["mode_selection"] = self.reduction
        if self.gains is not None:
            out["controller"] = self.gains.to_dict()
            motor = self.series["motor_torque_nm"]
            done = np.isfinite(motor)
            out["motor_torque_max_nm"] = json_number(np.abs(motor[done]).max()) if done.any() else None
        if self.held_wall is not None:
            out["lateral_model"] = "held"
            out["held_wall"] = json_ready(self.held_wall)
        if self.lateral is not None:
            lat = self.lateral
            out.update({
                "contact_fraction": lat["contact_fraction"],
                "max_contact_force_n": lat["max_contact_force_n"],
                "impacts_per_s": lat["impacts_per_s"],
                "whirl": {k: v["whirl"] for k, v in lat["nodes"].items()},
                "whirl_frequency_hz": {k: v["whirl_frequency_hz"] for k, v in lat["nodes"].items()},
                "lateral": json_ready(lat),
            })
        return out

    def _computed(self) -> dict[str, np.ndarray]:
        done = np.isfinite(self.series["bit_speed_rad_s"])
        return {k: v[done] for k, v in self.series.items()}

    def to_dict(self) -> dict:
        """summary() and the computed rows of the series ({column: list})."""
        return {**self.summary(), "series": json_ready(self._computed())}

    def plot(self, ax=None):
        """The bit speed against the table's over the metrics window (cf. Fig. 14)."""
        return stick_slip_panels(self.figure_data())["fig14_bit_speed"](ax)

    def figure_data(self) -> StickSlipData:
        """What the figures draw (dsfem.io.plots.StickSlipData)."""
        return StickSlipData(self.series, self.metrics.get("window_s", 20.0),
                             None if self.gains is None else self.gains.type)

    def figures(self) -> dict:
        """{name: Figure}: Figs 12-16 analogues, the axial bit motion, the top drive's and, in a
        borehole, the monitored nodes' orbits inside the hole and their contact forces."""
        figs = plot_stick_slip(self.figure_data())
        if self.lateral is not None:
            figs.update(plot_borehole(BoreholeData(self.series, self.lateral)))
        if self.sticking is not None:
            figs["sticking"] = plot_sticking(StickingData(
                self.series, self.sticking, self.metrics.get("stick_threshold_rad_s") or 0.1))
        return figs

    kind = "stickslip"

    def report_spec(self) -> ReportSpec:
        """The stick-slip section (REPORT_ROWS, Figs 12-16), or with a top drive the control
        section (CONTROL_REPORT_ROWS, the top drive's figure); the held-lateral model along a
        real well its own section (WELL_REPORT_ROWS, where it sticks)."""
        if self.held_wall is not None:
            return ReportSpec("well_dynamics", "Along a real well: the held-lateral model",
                              intro="The string's axial and torsional motion along the well, its "
                                    "lateral DOFs held at the static state in the hole; the wall's "
                                    "static and kinetic friction at the nodes that state presses "
                                    "on the wall (docs/theory/well_dynamics.md).",
                              rows=WELL_REPORT_ROWS,
                              figures=(("sticking.png", "Where along the string it sticks (depth "
                                        "against time, dark where stuck), the surface torque and "
                                        "the speeds."),
                                       ("top_drive.png", "Top drive: speeds and torques.")))
        if self.gains is not None:
            return ReportSpec("control", "Top-drive control and stability maps",
                              rows=CONTROL_REPORT_ROWS,
                              figures=(("top_drive.png", "Top drive: speeds and torques."),))
        return ReportSpec("stickslip", "Stick-slip at the bit", rows=REPORT_ROWS, figures=(
            ("fig14_bit_speed.png", "Bit and table speed over the metrics window (rad/s, rpm "
                                    "on the right)."),
            ("fig16_phase_plane.png", "Phase plane of the bit: the limit cycle."),
            ("fig15_torque_on_bit.png", "Torque on bit."),
            ("bit_axial_motion.png", "Axial bit motion about the static state.")), details=(
            ("fig12_table_speed.png", "Speed at the rotary table."),
            ("fig13_speed_200m_above_bit.png", "Speed 200 m above the bit (cf. Fig. 13).")))

    def write_status(self) -> str:
        return "ok" if self.response.status == 0 else self.response.message

    def write(self, out_dir, figures: bool = True) -> list[Path]:
        """timeseries.csv (the computed rows only) with timeseries.columns.txt, summary.json and,
        with `figures`, the figures as <name>.png (an interrupted run skips them to stop at once)."""
        return self._write_time_series(out_dir, self._computed(), figures)


#: the numbers the report page quotes of a stick-slip run (summary.json keys; rpm from rad/s)
_RPM = 30.0 / np.pi
REPORT_ROWS = (
    Row("regime", "regime", None),
    Row("model DOF (or retained modes)", "dof", "d"),
    Row("SSI = (ω_max − ω_min) / (2 ω_mean)", "ssi", ".2f"),
    Row("SSI, peak to peak", "ssi_peak_to_peak", ".2f"),
    Row("stick fraction", "stick_fraction", ".3f"),
    Row("limit-cycle period", "period_s", ".2f", 1.0, " s"),
    Row("peak bit speed / table speed", "peak_ratio", ".2f"),
    Row("table speed", "table_speed_rad_s", ".2f", 1.0, " rad/s"),
    Row("table speed", "table_speed_rad_s", ".1f", _RPM, " rpm"),
    Row("bit speed, min", "bit_speed_min_rad_s", ".1f", _RPM, " rpm"),
    Row("bit speed, max", "bit_speed_max_rad_s", ".1f", _RPM, " rpm"),
    Row("bit speed, mean", "bit_speed_mean_rad_s", ".1f", _RPM, " rpm"),
    Row("torque on bit, mean", "tob_mean_nm", ".2f", 1e-3, " kN·m"),
    Row("torque on bit, min", "tob_min_nm", ".2f", 1e-3, " kN·m"),
    Row("torque on bit, max", "tob_max_nm", ".2f", 1e-3, " kN·m"),
    Row("metrics window (last)", "window_s", ".3g", 1.0, " s"),
    Row("simulated time", "duration_s", ".3g", 1.0, " s"),
    Row("solver status", "solver_status", None),
    Row("time reached", "t_reached_s", ".4g", 1.0, " s"),
    Row("wall time", "wall_time_s", ".1f", 1.0, " s"),
)
#: the same with a top drive (its controller and motor)
CONTROL_REPORT_ROWS = (
    Row("controller", "controller.type", None),
    Row("kp", "controller.kp", ".4g", 1.0, " N·m·s/rad"),
    Row("ki", "controller.ki", ".4g", 1.0, " N·m/rad"),
    Row("regime", "regime", None),
    Row("SSI", "ssi", ".2f"),
    Row("stick fraction", "stick_fraction", ".3f"),
    Row("peak bit speed / set point", "peak_ratio", ".2f"),
    Row("bit speed, min", "bit_speed_min_rad_s", ".1f", _RPM, " rpm"),
    Row("peak motor torque", "motor_torque_max_nm", ".2f", 1e-3, " kN·m"),
    Row("torque on bit, mean", "tob_mean_nm", ".2f", 1e-3, " kN·m"),
    Row("solver status", "solver_status", None),
)

#: default output step of the time series, s
DT_OUT = 0.01
#: (rtol, atol) per integrator when simulate() is not given them
DEFAULT_TOLERANCES = {"generalized_alpha": (1e-5, 1e-7), "dopri5": (1e-7, 1e-9),
                      "scipy": (1e-7, 1e-9), "exponential": (1e-2, 1e-4), "dop853": (1e-7, 1e-9)}
#: the exponential integrator's tolerances bound the local error of its order-2 companion while
#: it advances with order 3 (dsfem.dynamics.schemes.exponential): at 1e-2 its metrics are within
#: 2e-5 of DOPRI5's at 1e-10 on the damped example (docs/theory/damping.md)


#: the held-lateral model's report rows (StickSlipResult.report_spec)
WELL_REPORT_ROWS = (
    Row("set speed", "table_speed_rad_s", ".1f", 30.0 / math.pi, " rpm"),
    Row("start", "start", None),
    Row("surface torque, mean", "surface_torque_mean_nm", ".2f", 1e-3, " kN·m"),
    Row("surface torque, min", "surface_torque_min_nm", ".2f", 1e-3, " kN·m"),
    Row("surface torque, max", "surface_torque_max_nm", ".2f", 1e-3, " kN·m"),
    Row("surface torque, peak (whole run)", "surface_torque_peak_nm", ".2f", 1e-3, " kN·m"),
    Row("break-away μs Σ N r (static state)", "held_wall.breakaway_torque_nm", ".2f", 1e-3, " kN·m"),
    Row("sliding μk Σ N r (static state)", "held_wall.sliding_torque_nm", ".2f", 1e-3, " kN·m"),
    Row("stick fraction (bit)", "stick_fraction", ".3f"),
    Row("bit speed, min", "bit_speed_min_rad_s", ".2f", 1.0, " rad/s"),
    Row("bit speed, max", "bit_speed_max_rad_s", ".2f", 1.0, " rad/s"),
    Row("hook load, mean", "hook_load_mean_n", ".1f", 1e-3, " kN"),
    Row("regime", "regime", None),
)


def simulate(model, duration: float = 60.0, modes: int | None = None, dt_out: float = DT_OUT,
             window_s: float = 20.0, rtol: float | None = None, atol: float | None = None,
             options: DynamicsOptions | None = None, progress=None, method: str = "implicit",
             stick_threshold: float | None = None, start: str = "rest",
             on_interrupt: str = "raise", static_correction: bool = True) -> StickSlipResult:
    """Run the bit-rock interaction.

    method: an integrator of dsfem.dynamics.registry by name ("generalized_alpha", "dopri5",
    "dop853", "exponential": reduced models only, "scipy") or an alias: "implicit" (the default:
    generalized-α, on a reduced model the exponential integrator or DOP853 where that does not
    apply) and "fast" (DOPRI5). summary()["integrator"] says which one ran.
    rtol, atol: None takes each method's default (DEFAULT_TOLERANCES): the 2nd-order implicit
    scheme at 1e-5 / 1e-7 reproduces DOPRI5's metrics at 1e-7 / 1e-9 to 1e-4 on the damped
    example (docs/theory/damping.md and docs/validation/integrators.md).

    start = "rest": the paper's start, the static state turning rigidly at the table speed,
    untwisted (the bit torque then winds the string up; a top drive's motor starts at zero
    torque). start = "steady": steady drilling at W0 (Dynamics.steady_state), so that what
    follows shows whether steady drilling is stable: the WOB ripple kf x0 sin φ_b perturbs it.

    on_interrupt (Ctrl-C): "raise" KeyboardInterrupt, or "stop": the result holds what was
    computed and summary()["solver_status"] is "interrupted" (dsfem.dynamics.integrate.Dynamics.run).

    static_correction (reduced models): add the residual static modes of the bit's WOB and TOB
    (dsfem.reduction.ReducedBasis), so that the bit's static twist and stretch are exact.
    """
    if not isinstance(model, Model):
        raise TypeError(f"model: expected a dsfem Model (dsfem.load), got {type(model).__name__}")
    check_start(start)
    # the window is checked before the run, not after it
    duration, window_s, dt_out = check_times(duration, window_s, dt_out)
    if modes is not None and (isinstance(modes, bool) or not isinstance(modes, (int, np.integer))):
        raise TypeError(f"modes: expected None or an integer, got {type(modes).__name__}")
    if options is not None and not isinstance(options, DynamicsOptions):
        raise TypeError(f"options: expected DynamicsOptions, got {type(options).__name__}")
    if progress is not None and not callable(progress):
        raise TypeError("progress: expected a callable(t_reached, t_end), got "
                        f"{type(progress).__name__}")
    if model.bit_torsion_dof < 0:
        raise InputError("the bit's torsional DOF is fixed: stick-slip needs it free")
    if method not in METHODS:
        raise InputError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    n_out = int(round(duration / dt_out)) + 1
    # the stored history is physical (outputs x [e, e-dot]) for a reduced model too
    check_history_memory(n_out, 2 * model.n_dof, f"simulate of {duration:g} s every {dt_out:g} s",
                         "simulate a shorter duration, or fewer elements")
    options = options or DynamicsOptions()
    if start == "standstill":
        check_standstill(model, modes)
        options = replace(options, ramp_s=model.config.top.ramp_time)
    dyn = Dynamics(model, options, modes=modes,
                   families=("torsional", "axial") if modes is not None else None,
                   static_correction=static_correction)
    tol = DEFAULT_TOLERANCES[dyn.scheme(method)]  # the tolerances of the integrator that runs
    rtol = tol[0] if rtol is None else rtol
    atol = tol[1] if atol is None else atol
    t = np.linspace(0.0, duration, n_out)
    e0 = ed0 = c0 = None
    if start == "standstill":
        ed0 = np.where(model.dof_family == "torsional", -dyn.omega, 0.0)  # relative to Ω t
    if start == "steady":
        e0, ed0, c0 = dyn.steady_state()
        if dyn.reduced:
            c0 = None
    hole = dyn.hole  # (a reduced model refuses a borehole)
    if hole is not None:
        if model.curve is not None:
            # a curved well: the stiff string at rest, settled in the full model (node frames)
            lying = rest_state(model).x
            e0 = lying if e0 is None else e0 + lying
        elif model.config.wellbore.inclination_deg > 0 and hole.has_wall:
            # start lying on the low side of the hole (the static state at rest), not falling
            lying = static_state(model, buckling=False).x
            e0 = lying if e0 is None else e0 + lying
    resp = dyn.run(t, e0=e0, ed0=ed0, c0=c0, method=method, rtol=rtol, atol=atol,
                   progress=progress, on_interrupt=on_interrupt)
    series = stick_slip_series(model, dyn, resp)
    done = np.isfinite(series["bit_speed_rad_s"])
    if done.sum() < 3:
        if resp.status == STATUS_INTERRUPTED:
            raise KeyboardInterrupt  # nothing worth keeping was computed
        raise RuntimeError(f"the integration failed at the start ({resp.message})")
    metrics = stick_slip_metrics(series["t_s"][done], series["bit_speed_rad_s"][done],
                                 series["table_speed_rad_s"][done], series["tob_nm"][done],
                                 window_s=min(window_s, float(t[done][-1])),
                                 stick_threshold=stick_threshold)
    if "depth_of_cut_m" in series:
        metrics.update(rock_metrics(model, dyn, series, metrics["window_s"]))
    lateral = None
    if hole is not None:
        forces = wall_forces(hole, resp.e, resp.ed)
        lateral = lateral_summary(model, hole, resp.t, resp.e, forces,
                                  window_s=min(window_s, float(t[done][-1])))
        series.update(node_series(hole, resp, forces, monitored_nodes(model, hole)))
    sticking = None
    if start == "standstill" or not model.config.bit.on_bottom:
        sticking = sticking_map(model, dyn, resp)
    held = None
    if dyn.wall is not None:
        held = {"contact_nodes": int(dyn.wall.props.shape[0]),
                "breakaway_torque_nm": dyn.wall.breakaway_torque,
                "sliding_torque_nm": dyn.wall.sliding_torque,
                "stribeck_speed_m_s": model.config.dynamics.wall_stribeck_speed,
                "regularisation_speed_m_s": model.config.dynamics.wall_regularisation_speed,
                "trip_speed_m_s": model.config.dynamics.trip_speed}
    return StickSlipResult(series=series, metrics=metrics, response=resp,
                           model_kind="full" if modes is None else "reduced", gains=dyn.gains,
                           start=start, lateral=lateral, on_bottom=model.config.bit.on_bottom,
                           sticking=sticking, held_wall=held)


def rock_metrics(model, dyn: Dynamics, series: dict, window_s: float) -> dict:
    """Over the metrics window of a regenerative-bit run: ``bounce_fraction``, the share of the
    output times at which the depth of cut is zero (the bit off the rock: bit bounce);
    ``depth_of_cut_mean_m`` (m); ``rop_mean_m_per_h``, the bit's mean rate of penetration
    (m/h: the steady rate V of the run plus the mean of the bit's axial DOF's rate, which is
    zero when bit.axial = "fixed")."""
    t = series["t_s"]
    done = np.isfinite(series["bit_speed_rad_s"])
    keep = last_window(t[done], window_s)
    depth = series["depth_of_cut_m"][done][keep]
    u = series["bit_axial_m"][done][keep]
    tt = t[done][keep]
    rate = dyn.sys.law_params[RB_ROP] + ((u[-1] - u[0]) / (tt[-1] - tt[0]) if tt.size > 1 else 0.0)
    return {"bounce_fraction": float(np.mean(depth <= 0.0)),
            "depth_of_cut_mean_m": float(np.mean(depth)),
            "rop_mean_m_per_h": float(rate * 3600.0)}


def sticking_map(model, dyn: Dynamics, resp: Response) -> dict:
    """{"md_m": the nodes' depths along the string (m), "speed_rad_s": (nt, nodes) each node's
    absolute angular speed Ω + φ̇ (rad/s; a held torsional DOF turns at Ω)}: where along the
    string it sticks (|speed| below the stick threshold) and when."""
    speed = np.full((resp.t.size, model.n_nodes), dyn.omega)
    for node in range(1, model.n_nodes + 1):
        k = model.dof(node, "phi")
        if k >= 0:
            speed[:, node - 1] += resp.ed[:, k]
    return {"md_m": np.asarray(model.mesh.node_x, float), "speed_rad_s": speed}


def check_standstill(model, modes=None) -> None:
    """Refuse a start from standstill (one line, InputError) that the model cannot make: it
    needs a top drive to start the string (a constant-speed table turns at Ω from t = 0) whose
    torque limit is above the break-away torque μs Σ N r of the string at rest
    (dsfem.analysis.torque_drag.breakaway_torque), a wall to hold the string at rest, and the full
    model (a reduced one holds the top twist)."""
    cfg = model.config
    if not model.has_top_drive:
        raise InputError('start = "standstill": needs a top drive that can start the string '
                         '(top.model = "drive"; a constant-speed table turns at top.rpm from t = 0)')
    if not (cfg.has_wall or cfg.wellbore.intervals or (getattr(model, "held", False) and cfg.has_hole)):
        raise InputError('start = "standstill": needs a wall that holds the string at rest '
                         '(sections[].hole_diameter or [wellbore.intervals])')
    if modes is not None:
        raise InputError('start = "standstill": only with the full model (modes = None)')
    limit = cfg.top.torque_limit
    if math.isfinite(limit):
        needed = breakaway_torque(cfg)
        if limit <= needed:
            raise InputError(f"top.torque_limit = {limit:g} N m: the top drive cannot start the "
                             f"string (break-away torque μs Σ N r = {needed:.4g} N m at rest, "
                             "soft string); must be above it")


def axial_stiffness_top(model) -> float:
    """EA/l of the top element (N/m): the dynamic part of the hook load is EA/l (u2 − u1)."""
    p = model.mesh.props[0]
    names = PROP_NAMES
    return float(p[names.index("E")] * p[names.index("A")] / p[names.index("l")])


def surface_torque_metrics(series: dict, window_s) -> dict:
    """summary.json's surface-torque keys (N m): mean, min and max of the string torque at the
    top over the metrics window (the last window_s seconds of the computed part), the peak
    |torque| over the whole run (from a standstill start: the break-away torque), and the mean
    hook load over the window (N)."""
    keys = ("surface_torque_mean_nm", "surface_torque_min_nm", "surface_torque_max_nm",
            "surface_torque_peak_nm", "hook_load_mean_n")
    torque = series["surface_torque_nm"]
    done = np.isfinite(torque)
    if done.sum() < 1:
        return dict.fromkeys(keys)
    t = series["t_s"][done]
    keep = last_window(t, float(window_s) if window_s is not None else float(t[-1] - t[0]))
    window = torque[done][keep]
    hook = series["hook_load_n"][done][keep]
    return dict(zip(keys, (json_number(window.mean()), json_number(window.min()),
                           json_number(window.max()), json_number(np.abs(torque[done]).max()),
                           json_number(hook.mean()))))


def node_columns(node: int) -> dict[str, tuple[str, str]]:
    """timeseries.csv columns of a monitored node in a borehole."""
    return {f"v_node{node}_m": ("m", f"lateral displacement v of node {node} (towards the low side)"),
            f"w_node{node}_m": ("m", f"lateral displacement w of node {node}"),
            f"contact_force_node{node}_n": ("N", f"normal (side) force of the wall on node {node}")}


def node_series(hole, resp: Response, force, nodes) -> dict[str, np.ndarray]:
    """The monitored nodes' orbits and wall forces (wall_forces) at the output times."""
    out = {}
    for node in nodes:
        dv, dw = hole.node_dofs[node - 1, :2]
        out[f"v_node{node}_m"] = resp.e[:, dv] if dv >= 0 else np.zeros(resp.t.size)
        out[f"w_node{node}_m"] = resp.e[:, dw] if dw >= 0 else np.zeros(resp.t.size)
        out[f"contact_force_node{node}_n"] = force[:, node - 1]
    return out


#: metrics compared by select_modes, and the smallest magnitude each is measured against (an
#: SSI near 0, steady drilling, is compared on the scale 0.1 of a torsional oscillation)
SELECTION_METRICS = (("peak_ratio", 0.0), ("ssi", 0.1), ("period_s", 0.0), ("tob_mean_nm", 0.0))


def reduction_error(full: dict, reduced: dict) -> tuple[float, dict]:
    """Largest relative difference of SELECTION_METRICS, reduced against full, and each one.
    A metric that one model has and the other has not (no period found) counts as error 1."""
    each = {}
    for key, floor in SELECTION_METRICS:
        a, b = full.get(key), reduced.get(key)
        a_ok = a is not None and np.isfinite(a)
        b_ok = b is not None and np.isfinite(b)
        if not a_ok and not b_ok:
            continue
        each[key] = (abs(b - a) / max(abs(a), floor) if a_ok and b_ok and max(abs(a), floor) > 0
                     else (0.0 if a_ok and b_ok and a == b else 1.0))
    return (max(each.values()) if each else 0.0), each


def select_modes(model, tolerance: float = 0.02, check_s: float = 40.0, window_s: float = 20.0,
                 max_modes: int = 40, start: str = "rest", options: DynamicsOptions | None = None,
                 static_correction: bool = True, progress=None) -> dict:
    """The fewest torsional + axial modes whose stick-slip metrics stay within `tolerance` of the
    full model's on a check run of `check_s` seconds (metrics over its last `window_s`).

    Criterion: the largest relative difference of peak ratio, SSI, period and mean TOB
    (reduction_error). Counts are tried upwards from 1, so the count returned is within the
    tolerance and the one below it (reported as error_one_fewer) is not, or it is 1. Raises
    ValueError when no count up to max_modes is within the tolerance (use the full model).
    """
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"tolerance = {tolerance}: must be a finite number > 0")
    # the reference runs on the reduced models' integrator (DOPRI5) at their tolerances, so the
    # difference measured is the reduction's, not the integrators'
    full = simulate(model, duration=check_s, window_s=window_s, start=start, options=options,
                    method="dopri5")
    tried = []
    for k in range(1, max_modes + 1):
        try:
            red = simulate(model, duration=check_s, modes=k, window_s=window_s, start=start,
                           options=options, static_correction=static_correction)
        except ValueError:  # more torsional and axial modes than the model has (the basis says)
            if k == 1:
                raise
            break
        err, each = reduction_error(full.metrics, red.metrics) if red.response.ok else (np.inf, {})
        tried.append({"modes": k, "error": float(err), "metrics": each})
        if progress is not None:
            progress(k, err)
        if err <= tolerance:
            return {"modes": k, "error": float(err), "tolerance": float(tolerance),
                    "error_one_fewer": tried[-2]["error"] if k > 1 else None,
                    "check_run_s": float(check_s), "check_window_s": float(window_s),
                    "criterion": "max relative difference of " + ", ".join(
                        m for m, _ in SELECTION_METRICS) + " against the full model",
                    "static_correction": bool(static_correction), "tried": tried}
    best = min(tried, key=lambda x: x["error"]) if tried else None
    raise InputError(f"--modes auto: no count up to {len(tried)} modes is within tolerance "
                     f"{tolerance:g} of the full model on a {check_s:g} s check run (best "
                     f"{best['error']:.3g} at {best['modes']} modes); use the full model")


def stick_slip_series(model, dyn: Dynamics, resp: Response) -> dict[str, np.ndarray]:
    omega = dyn.omega
    n_bit = model.n_nodes
    node_200 = model.node_at_depth(model.mesh.node_x[-1] - 200.0)
    e, ed = resp.e, resp.ed

    def coord(node, name, arr):
        k = model.dof(node, name)
        return arr[:, k] if k >= 0 else np.zeros(arr.shape[0])

    gj_over_l = string_torque_coefficient(model)
    series = {
        "t_s": resp.t,
        "table_speed_rad_s": omega + coord(1, "phi", ed),
        "speed_200m_above_bit_rad_s": omega + coord(node_200, "phi", ed),
        "bit_speed_rad_s": omega + coord(n_bit, "phi", ed),
        "tob_nm": resp.diagnostics[:, 1],
        "wob_n": resp.diagnostics[:, 0],
        "bit_twist_rad": coord(n_bit, "phi", e) - coord(1, "phi", e),
        "bit_axial_m": coord(n_bit, "u", e),
        "surface_torque_nm": gj_over_l * (coord(1, "phi", e) - coord(2, "phi", e)),
        "hook_load_n": model.hook_load + axial_stiffness_top(model) * (coord(2, "u", e)
                                                                          - coord(1, "u", e)),
    }
    if model.top_axial_dof >= 0:  # a constant hook load (top.feed = "weight"): the hook carries it
        series["hook_load_n"] = np.full(resp.t.shape, model.hook_load)
    if resp.depth_of_cut is not None:
        series["depth_of_cut_m"] = resp.depth_of_cut
    if model.has_top_drive:
        series["motor_torque_nm"] = resp.diagnostics[:, 4]
        series["top_drive_speed_rpm"] = series["table_speed_rad_s"] * 60 / (2 * np.pi)
    return series


def summary_text(s: dict) -> str:
    """The lines dsfem simulate prints for a summary() (also the paper case's stick-slip part)."""
    def num(key, unit="", fmt=".3f"):
        v = s.get(key)
        return "n/a" if v is None else f"{v:{fmt}}{unit}"

    lines = []
    if s.get("controller"):
        c = s["controller"]
        lines.append(f"top drive, {c['type']} control: kp {c['kp']:.4g} N m s/rad, ki {c['ki']:.4g} N m/rad"
                     f" ({'tuned' if c['kp_tuned'] or c['ki_tuned'] else 'given'}); "
                     f"peak motor torque {num('motor_torque_max_nm', ' N m', '.0f')}")
    if s.get("lateral"):
        lat = s["lateral"]
        lines_wall = [f"wall contact over the last {lat['window_s']:.1f} s: {num('contact_fraction', '', '.3f')} of"
                      f" the node-time in contact, peak side force {num('max_contact_force_n', ' N', '.0f')},"
                      f" {num('impacts_per_s', ' impacts/s', '.2f')}"]
        for k, e in lat["nodes"].items():
            if e["whirl"] is None:
                lines_wall.append(f"node {k}: window too short to classify the whirl")
                continue
            freq = "" if e["whirl"] == "none" else f" {e['whirl_frequency_hz']:+.3f} Hz"
            lines_wall.append(f"node {k} ({e['depth_m']:.0f} m): {e['whirl']} whirl{freq}, orbit RMS "
                              f"{1e3 * e['orbit_rms_m']:.2f} mm, in contact {e['contact_fraction']:.3f}, "
                              f"peak {e['max_contact_force_n']:.0f} N")
    else:
        lines_wall = []
    if s.get("bounce_fraction") is not None:  # the regenerative bit ([bit.rock])
        lines_wall.append(f"regenerative bit: off the rock (bit bounce) {num('bounce_fraction', '', '.3f')}"
                          f" of the window; mean depth of cut {1e3 * s['depth_of_cut_mean_m']:.3f} mm, "
                          f"mean ROP {num('rop_mean_m_per_h', ' m/h', '.2f')}")
    return "\n".join(lines + [
        f"model {s['model']} ({s['dof']} DOF), {s['duration_s']:g} s simulated in {s['wall_time_s']:.2f} s, "
        f"{s.get('start', 'rest')} start",
        f"regime over the last {num('window_s', ' s', '.1f')}: {s['regime']}",
        f"table speed {num('table_speed_rad_s', ' rad/s')}; bit speed {num('bit_speed_min_rad_s')} .. "
        f"{num('bit_speed_max_rad_s')} rad/s, mean {num('bit_speed_mean_rad_s', ' rad/s')}",
        f"peak bit / table speed {num('peak_ratio', '', '.2f')}; SSI {num('ssi', '', '.2f')} "
        f"(peak-to-peak {num('ssi_peak_to_peak', '', '.2f')})",
        f"stick fraction {num('stick_fraction', '', '.3f')} (|ω| < {num('stick_threshold_rad_s', ' rad/s', 'g')});"
        f" period {num('period_s', ' s', '.2f')}",
        f"TOB mean {num('tob_mean_nm', ' N m', '.0f')}, min {num('tob_min_nm', '', '.0f')}, "
        f"max {num('tob_max_nm', ' N m', '.0f')}",
    ] + lines_wall)
