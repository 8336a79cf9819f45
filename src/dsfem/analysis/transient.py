"""Transient response to lateral excitation (the paper's §4.1-4.2, Figs 3-11).

Cases, all lateral (v, the Y direction) at paper node 10, the middle of the drill pipe:
  initial-displacement  the static deflection e0 = K⁻¹F under a lateral force F at node 10
  initial-velocity      a lateral velocity V0 at node 10 (an impulse), e = 0
  constant-force        a constant lateral force F at node 10 applied at t = 0 from rest

The full model has every coupling on (inertia, axial-bending, gyroscopic at the table speed);
the bit law is off (constant W0, no torque), so any axial or torsional motion is caused by the
lateral motion alone. Reduced models retain the lowest complex modes of the whole model (the
paper's choice: "the first five modes"), which for this string are all lateral.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dsfem.errors import InputError
from dsfem.laws.rock import check_not_regenerative
from dsfem.dynamics.integrate import STATUS_INTERRUPTED, Dynamics, DynamicsOptions
from dsfem.io.plots import TransientData, plot_transient, transient_panels
from dsfem.io.results import ReportSpec, Result, json_number, json_ready
from dsfem.model.drillstring import Model, check_history_memory
from dsfem.model.options import TRANSIENT_CASES as CASES, check_times

DEFAULT_FORCE_N = 100.0  # N: about 5 cm static deflection at node 10 of the paper string
DEFAULT_VELOCITY_M_S = 0.1


@dataclass
class TransientResult(Result):
    """The response to one lateral excitation, full order against reduced (run_transient).

    case: one of CASES; series: {column: (nt,) array} with the columns of ``columns`` (the
    lateral displacement v at observe_node, full and per reduced model, the axial and torsional
    response at the bit and v at excite_node); reduced_modes: the mode counts of the reduced
    models run; observe_node, excite_node: paper node numbers; summary_data: what summary()
    returns (summary.json: case, amplitude, solver facts, the RMS error of each reduced model
    against the full one at observe_node, peaks, solver_status).

    write(dir) writes timeseries.csv (with timeseries.columns.txt), summary.json and the figures
    (figures(): lateral_node, the main one, axial_response, torsional_response).
    """

    case: str
    series: dict[str, np.ndarray]
    reduced_modes: tuple[int, ...]
    observe_node: int
    excite_node: int
    summary_data: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """summary.json (see the class docstring)."""
        return self.summary_data

    def _computed(self) -> dict[str, np.ndarray]:
        """The series' computed rows (all of them unless the full run was interrupted)."""
        done = np.isfinite(self.series["lateral_full_m"])
        return {k: v[done] for k, v in self.series.items()}

    def to_dict(self) -> dict:
        """summary() and the computed rows of the series ({column: list})."""
        return {**self.summary(), "series": json_ready(self._computed())}

    def plot(self, ax=None):
        """Lateral response at the observed node, full against each reduced model."""
        return transient_panels(self.figure_data())["lateral_node"](ax)

    def figure_data(self) -> TransientData:
        """What the figures draw (dsfem.io.plots.TransientData)."""
        return TransientData(self.series, self.case, self.observe_node, self.reduced_modes)

    def figures(self) -> dict:
        return plot_transient(self.figure_data())

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of the series (timeseries.csv)."""
        cols = [("t_s", "s", "time"),
                ("lateral_full_m", "m", f"lateral displacement v at node {self.observe_node}, full order")]
        cols += [(f"lateral_reduced{k}_m", "m", f"v at node {self.observe_node}, reduced, {k} modes")
                 for k in self.reduced_modes]
        cols += [("axial_full_m", "m", "axial bit displacement u, full order"),
                 ("torsion_full_rad", "rad", "bit twist φ relative to the table, full order"),
                 ("lateral_excited_node_m", "m", f"v at node {self.excite_node}, full order")]
        return {n: (u, m) for n, u, m in cols}

    kind = "transient"

    def report_spec(self) -> ReportSpec:
        return ReportSpec("transients", "Transient response to lateral excitation", figures=(
            ("lateral_node.png", f"Lateral response, full against reduced ({self.case})."),),
            details=(("axial_response.png", f"Axial bit motion ({self.case})."),
                     ("torsional_response.png", f"Torsional bit motion ({self.case}).")))

    def write_status(self) -> str:
        return self.summary_data.get("solver_status", "ok")

    def write(self, out_dir, figures: bool = True) -> list[Path]:
        """timeseries.csv (the computed rows only) with timeseries.columns.txt, summary.json and
        (figures=True) the figures as <name>.png."""
        return self._write_time_series(out_dir, self._computed(), figures)


def excitation(model, case: str, amplitude: float | None = None, node: int = 10):
    """(e0, ė0, constant force) on the free DOFs for one of CASES."""
    if case not in CASES:
        raise InputError(f"case = {case!r}: must be one of {', '.join(CASES)}")
    k = model.dof(node, "v")
    if k < 0:
        raise InputError(f"node {node}: its lateral DOF v is fixed by the boundary conditions")
    n = model.n_dof
    e0, ed0, force = np.zeros(n), np.zeros(n), np.zeros(n)
    if case == "initial-velocity":
        ed0[k] = DEFAULT_VELOCITY_M_S if amplitude is None else amplitude
    else:
        f = np.zeros(n)
        f[k] = DEFAULT_FORCE_N if amplitude is None else amplitude
        if case == "initial-displacement":
            e0 = np.linalg.solve(model.stiffness, f)
        else:
            force = f
    return e0, ed0, force


#: default output step of the transient time series, s
DT_OUT = 0.005
#: (rtol, atol) per integrator (Dynamics.scheme) when run_transient is not given them. The
#: explicit schemes (the reduced models', and DOPRI5 on request) are cheap at tight tolerance;
#: the 2nd-order generalized-α of the full model pays ~(1e-8/1e-6)^(1/3) ≈ 4.6x the steps for
#: the same two decades, and at 1e-6 / 1e-9 the transients' reported numbers (the node-3 RMS
#: errors of the 5- and 8-mode models against the full run, three decimals) are those of 1e-8 /
#: 1e-11 in all three cases at 10 s and 20 s; the full run's own RMS deviation from DOPRI5 at
#: 1e-11 is 5e-4 there against 2e-5 (docs/theory/damping.md)
TRANSIENT_TOLERANCES = {"generalized_alpha": (1e-6, 1e-9), "dopri5": (1e-8, 1e-11),
                        "dop853": (1e-8, 1e-11),
                        "scipy": (1e-8, 1e-11), "exponential": (1e-8, 1e-11)}


def static_modes_at_rest(dyn, e0, ed0):
    """The initial state (e0, ė0) of a reduced run with its residual static modes at rest: the
    part of the state the retained modes carry (2 Re(R q) with the static modes' q set to 0),
    unchanged without a static correction.

    Why: a static mode carries the static response of its load pattern (the constant force's
    mean deflection is then exact), but the part of an initial state outside the retained modes
    is dynamic: in the full model it rings at the cut modes' frequencies. Put into the static
    mode it rings at that mode's one frequency instead, uncorrelated with the cut modes' motion,
    so it adds to the RMS error rather than removing any: measured at node 3 of the paper case
    (10 s), initial velocity 0.713 / 0.830 at 5 / 8 modes against the plain truncation's 0.776 /
    0.755, initial displacement 0.260 / 0.298 against 0.304 / 0.269, the same with the
    nonlinear couplings off (a linear effect). With the static modes at rest those runs are the
    plain truncation's, and the constant force keeps the correction's gain (0.160 / 0.184
    against 0.208 / 0.272)."""
    basis = getattr(dyn, "basis", None)
    if basis is None or basis.static_vectors == 0 or not (np.any(e0) or np.any(ed0)):
        return e0, ed0
    n = e0.size
    q = basis.project(np.concatenate([ed0, e0]))
    q[basis.retained:] = 0.0
    y = basis.to_physical(q)
    return y[n:], y[:n]


def _rms_error(v, ref) -> float:
    rms_ref = float(np.sqrt(np.mean(ref**2)))
    return float(np.sqrt(np.mean((v - ref) ** 2)) / rms_ref) if rms_ref > 0 else float("nan")


def run_transient(model, case: str, modes=(5, 8), duration: float = 10.0, dt_out: float = DT_OUT,
                  amplitude: float | None = None, excite_node: int = 10, observe_node: int = 3,
                  rtol: float | None = None, atol: float | None = None,
                  method: str = "implicit",
                  options: DynamicsOptions | None = None, static_correction: bool = True,
                  tolerance: float = 0.02, max_modes: int = 80,
                  on_interrupt: str = "raise", progress=None) -> TransientResult:
    """Full model against reduced ones with each count of `modes`, or modes="auto": the fewest
    modes whose RMS error at the observed node (against the full run, which is computed anyway)
    is within `tolerance`, tried upwards from 1 (so one fewer is not), up to max_modes.

    static_correction: the reduced models carry the residual static mode of the excitation's
    load pattern (a unit lateral force at excite_node: the shape of the constant force's static
    deflection), see dsfem.reduction.ReducedBasis; it starts at rest
    (static_modes_at_rest), so it acts on the constant force's response only and the
    initial-displacement and initial-velocity runs are the plain truncation's.

    on_interrupt (Ctrl-C): "raise" KeyboardInterrupt, or "stop": the result holds what was
    computed (the full run's rows so far; reduced runs only if the full one finished, up to the
    one interrupted) and summary()["solver_status"] is "interrupted".

    progress: None, or a callable(t_reached, t_end) (s) called as the full model's run goes on
    (dsfem.io.results.run_progress); the reduced runs take a fraction of its time.

    rtol, atol: None takes, for each run, the default of the integrator that runs it
    (TRANSIENT_TOLERANCES; summary()["full"] and ["reduced"] say which and at what tolerance).
    """
    if options is not None and options.bit:  # the bit is off by default: its law does not act
        check_not_regenerative(getattr(model, "config", None), "transient with the bit law on")
    if on_interrupt not in ("raise", "stop"):
        raise InputError(f"on_interrupt = {on_interrupt!r}: must be 'raise' or 'stop'")
    if not isinstance(model, Model):
        raise TypeError(f"model: expected a dsfem Model (dsfem.load), got {type(model).__name__}")
    duration, _, dt_out = check_times(duration, dt_out=dt_out)
    model.check_buckling()  # past buckling the model has no valid state (docs/theory/borehole.md)
    auto = isinstance(modes, str)
    if auto and modes != "auto":
        raise InputError(f"modes = {modes!r}: must be counts or 'auto'")
    if auto and not (np.isfinite(tolerance) and tolerance > 0):
        raise InputError(f"tolerance = {tolerance}: must be a finite number > 0")
    modes = () if auto else tuple(int(k) for k in modes)
    check_history_memory(int(round(duration / dt_out)) + 1, 2 * model.n_dof,
                         f"transient of {duration:g} s every {dt_out:g} s",
                         "ask for a shorter duration, or fewer elements")
    e0, ed0, force = excitation(model, case, amplitude, excite_node)
    pattern = np.zeros(model.n_dof)
    pattern[model.dof(excite_node, "v")] = 1.0
    patterns = [pattern] if static_correction else None
    base = options or DynamicsOptions(bit=False)
    opts = DynamicsOptions(inertia_coupling=base.inertia_coupling, axial_bending=base.axial_bending,
                           bit=base.bit, rpm=base.rpm, external_force=force)
    t = np.linspace(0.0, duration, int(round(duration / dt_out)) + 1)

    def tolerances(dyn):
        if dyn.scheme(method) not in TRANSIENT_TOLERANCES:
            raise InputError(f"method = {method!r}: must be one of "
                             f"{', '.join(sorted(TRANSIENT_TOLERANCES))}")
        r0, a0 = TRANSIENT_TOLERANCES[dyn.scheme(method)]
        return {"rtol": r0 if rtol is None else rtol, "atol": a0 if atol is None else atol}

    def run(dyn, progress=None):
        a, b = static_modes_at_rest(dyn, e0, ed0)
        return dyn.run(t, a, b, method=method, on_interrupt=on_interrupt, progress=progress,
                       **tolerances(dyn))

    full_dyn = Dynamics(model, opts)
    full = run(full_dyn, progress)
    interrupted = full.status == STATUS_INTERRUPTED
    if interrupted:
        modes, auto = (), False  # what follows needs the whole full run
    obs = model.dof(observe_node, "v")
    bit_u, bit_phi = model.bit_axial_dof, model.bit_torsion_dof
    series = {"t_s": t, "lateral_full_m": full.e[:, obs]}
    ref = full.e[:, obs]
    selection = None
    runs = {}  # reduced runs already made (the one --modes auto accepts is not run again)
    if auto:
        tried = []
        for k in range(1, max_modes + 1):
            try:
                red = Dynamics(model, opts, modes=k, static_correction=static_correction,
                               load_patterns=patterns)
            except ValueError:  # more modes than the model has
                break
            run_k = run(red)
            if run_k.status == STATUS_INTERRUPTED:
                interrupted = True
                break
            v = run_k.e[:, obs]
            err = _rms_error(v, ref)
            tried.append({"modes": k, "error": err})
            if err <= tolerance:
                runs[k] = (red, run_k)
                selection = {"modes": k, "error": err, "tolerance": float(tolerance),
                             "error_one_fewer": tried[-2]["error"] if k > 1 else None,
                             "criterion": f"RMS error of v at node {observe_node} against the "
                                          "full model, this run", "tried": tried}
                break
        if selection is None and interrupted:
            modes = ()
        elif selection is None:
            best = min(tried, key=lambda x: x["error"])
            raise InputError(f"--modes auto: no count up to {len(tried)} modes is within tolerance "
                             f"{tolerance:g} (best {best['error']:.3g} at {best['modes']} modes)")
        else:
            modes = (selection["modes"],)
    summary = {"case": case, "modes": list(modes), "duration_s": duration,
               "excite_node": excite_node, "observe_node": observe_node,
               "amplitude": float(np.abs(e0).max() if case == "initial-displacement" else
                                  (ed0.max() if case == "initial-velocity" else force.max())),
               "amplitude_unit": {"initial-displacement": "m (peak static deflection)",
                                  "initial-velocity": "m/s", "constant-force": "N"}[case],
               "full": {"dof": model.n_dof, "status": full.message, "wall_time_s": full.wall_time_s,
                        "steps": full.stats.get("steps"),
                        "integrator": full.stats.get("integrator", full_dyn.scheme(method)),
                        **tolerances(full_dyn)},
               "rms_error_reduced_vs_full": {}, "reduced": {},
               "static_correction": bool(static_correction),
               "static_modes_start": "at rest"}
    done_modes = []
    for k in modes:
        if interrupted:
            break
        if k in runs:
            red_dyn, red = runs[k]
        else:
            red_dyn = Dynamics(model, opts, modes=k, static_correction=static_correction,
                               load_patterns=patterns)
            red = run(red_dyn)
        if red.status == STATUS_INTERRUPTED:
            interrupted = True
            break
        done_modes.append(k)
        v = red.e[:, obs]
        series[f"lateral_reduced{k}_m"] = v
        err = _rms_error(v, ref)
        summary["rms_error_reduced_vs_full"][str(k)] = json_number(err)
        summary["reduced"][str(k)] = {"status": red.message, "wall_time_s": red.wall_time_s,
                                      "static_modes": red.static_modes,
                                      "steps": red.stats.get("steps"),
                                      "integrator": red.stats.get("integrator",
                                                                  red_dyn.scheme(method)),
                                      **tolerances(red_dyn)}
    if selection is not None:
        summary["reduction_error"] = json_number(selection["error"])
        summary["mode_selection"] = selection
    series["axial_full_m"] = full.e[:, bit_u] if bit_u >= 0 else np.zeros_like(t)
    series["torsion_full_rad"] = full.e[:, bit_phi] if bit_phi >= 0 else np.zeros_like(t)
    series["lateral_excited_node_m"] = full.e[:, model.dof(excite_node, "v")]
    summary["peak_lateral_m"] = float(np.nanmax(np.abs(ref)))
    summary["peak_axial_m"] = float(np.nanmax(np.abs(series["axial_full_m"])))
    summary["peak_torsion_rad"] = float(np.nanmax(np.abs(series["torsion_full_rad"])))
    summary["modes"] = list(done_modes)
    summary["solver_status"] = "interrupted" if interrupted else "ok"
    if interrupted:
        summary["t_reached_s"] = float(full.stats["t_reached"])
        summary["duration_requested_s"] = duration
    return TransientResult(case=case, series=series, reduced_modes=tuple(done_modes),
                           observe_node=observe_node,
                           excite_node=excite_node, summary_data=summary)
