"""Time integration of the full and reduced models: set-up, the integrators by name, chunks.

    sim = Dynamics(model, DynamicsOptions(...), modes=None)   # full order
    sim = Dynamics(model, opts, modes=8)                        # 8 complex modes retained
    resp = sim.run(t=np.linspace(0, 20, 2001), method="generalized_alpha")

Set-up, one call per stage: the reduced basis (dsfem.reduction, reduced models only) → the
compiled system (system.build_system: read-only constants) → the axial-torsional restriction
(system.axial_torsional_restriction) → the workspace (system.workspace: all scratch).

The integrators are those of dsfem.dynamics.registry, called by name: "dopri5", "dop853",
"generalized_alpha" (generalized-α with Newton on the banded effective matrix: its step is set
by accuracy, not by the highest element mode), "exponential" (the reduced stick-slip model) and
"scipy" (the reference: scipy.integrate.solve_ivp, DOP853 by default, on the same compiled
right-hand side). Two aliases say what they run: "fast" is DOPRI5; "implicit" (the default) is
generalized-α on a full model and, on a reduced one, the exponential integrator where it
applies, else DOP853 (Dynamics.scheme). docs/theory/integrators.md describes them.
"""

from __future__ import annotations

import signal
import threading
import time
import dataclasses
from dataclasses import dataclass, field

import numpy as np

from dsfem.errors import InputError
from dsfem.dynamics import registry
from dsfem.dynamics.rhs import diagnostics as compiled_diagnostics
from dsfem.dynamics.rhs import rhs as compiled_rhs
from dsfem.dynamics.schemes import exponential as exponential_scheme
from dsfem.dynamics import rock_bit
from dsfem.dynamics.rock_pack import RT_OUT, rock_workspace_width
from dsfem.laws.rock import O_DEPTH
from dsfem.laws.wall import held_wall
from dsfem.dynamics.system import (
    needs_borehole,
    D_MOTOR,
    F_LAW,
    F_STATE_KERNELS,
    F_TOP,
    N_DIAGNOSTICS,
    N_CONTROL,
    N_DIAG,
    P_W0,
    REDUCED_RHS,
    S_H,
    S_STEPS,
    S_SUMMED,
    S_T,
    STATS_STATE,
    STATUS_INTERRUPTED,
    STATUS_MAX_STEPS,
    STATUS_OK,
    STATUS_STEP_FAILED,
    STATUS_TEXT,
    V_BENDING,
    W_SCALARS,
    WS_ROCK,
    axial_torsional_restriction,
    borehole,
    build_system,
    external_force,
    workspace,
)
from dsfem.model.assembly import axial_bending_energy_total, band_to_dense, mass_coupling_band
from dsfem.laws.control import tune
from dsfem.laws.bit import torque_on_bit
# the reduced bases live in dsfem.reduction; importable from here as before
from dsfem.reduction import ReducedBasis, reduced_basis  # noqa: F401


def _compiled(fn, *args):
    """Call a long-running compiled function with Ctrl-C deferred to its return.

    Numba code calls back into the interpreter (e.g. to load its constant arrays); a SIGINT that
    the default handler turns into KeyboardInterrupt inside such a callback surfaces as a
    SystemError ("returned a result with an exception set") and has been seen to crash the
    process. So, on the main thread, SIGINT only sets a flag while the compiled call runs, and
    the previous handler is invoked once it has returned (KeyboardInterrupt by default).
    """
    if threading.current_thread() is not threading.main_thread():
        return fn(*args)
    hits: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: hits.append(signum))
    try:
        out = fn(*args)
    finally:
        signal.signal(signal.SIGINT, previous)
    if hits:
        if callable(previous):
            previous(signal.SIGINT, None)
        elif previous != signal.SIG_IGN:
            raise KeyboardInterrupt
    return out


#: work of one compiled chunk of the integration, in steps × state size: the step budget of a
#: chunk is CHUNK_WORK // (state size), which returns to Python every ~0.1-0.4 s on the
#: project's machine (140 DOF: ~2 000 steps, 1148 DOF: ~260). It depends on the problem only,
#: never on the wall clock, so where the chunks end, and so every result, is reproducible
#: whatever the load of the machine.
CHUNK_WORK = 600_000
MIN_CHUNK_STEPS, MAX_CHUNK_STEPS = 1, 10_000_000
CHUNK_BYTES = 16 * 2**20
#: a chunk that reached its last output with less work than this (steps × state size) gives the
#: next one the outputs that would bring its work to this, 4 to 64 times its own: each chunk's
#: call and its cut last step cost about a step's work or more, which pays only when a chunk
#: holds many steps (the step budget, CHUNK_WORK, still bounds every chunk's time)
GROW_BELOW_WORK = CHUNK_WORK // 32
# Response.status: the codes of dsfem.dynamics.system (STATUS_TEXT), STATUS_INTERRUPTED for a
# run stopped by Ctrl-C (importable from here)


class _sigint_flag:
    """Context manager: while it is active (main thread only) Ctrl-C only sets a flag, which is
    truthy once SIGINT arrived; the previous handler is restored on exit. Numba code must not
    see a KeyboardInterrupt raised inside its callbacks (see _compiled)."""

    def __enter__(self):
        self.hits = []
        self.previous = None
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, lambda signum, frame: self.hits.append(1))
        return self

    def __bool__(self) -> bool:
        return bool(self.hits)

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False


@dataclass(frozen=True)
class DynamicsOptions:
    """Which physics is on. Defaults: everything the paper has (no damping unless configured)."""

    inertia_coupling: bool = True  # torsional-transverse inertia coupling (−2Me, its forces)
    axial_bending: bool = True  # nonlinear axial-bending coupling
    bit: bool = True  # WOB fluctuation kf x0 sin(φb) and TOB; off: constant W0, no torque
    rpm: float | None = None  # table speed; None = the config's top.rpm
    external_force: np.ndarray | None = field(default=None, compare=False)  # constant, on free DOFs
    ramp_s: float = 0.0  # s: the top drive's set speed ramps from 0 to Ω over it (0: no ramp)


@dataclass
class Response:
    """What Dynamics.run returns: the motion at the output times and how the solver did.

    t (nt,): output times (s); y (nt, 2n): the physical state [e; ė] on the free DOFs at each
    time (m, rad; m/s, rad/s; reconstructed from the modal coordinates q for reduced models;
    NaN after the time reached when the run stopped early); diagnostics (nt, 6): WOB (N), TOB
    (N m), absolute bit speed (rad/s), hold torque (N m), motor torque (N m) and string torque
    at the top (N m), the last two NaN without a top drive; stats: solver counters (steps,
    t_reached, ...); status, message: 0 / "ok" or why it stopped (e.g. "interrupted");
    wall_time_s: of the run; n_dof: free DOFs; reduced_modes, static_modes: retained and
    residual static modes of a reduced model (None, 0 for the full one); q (nt, k): modal
    coordinates of a reduced model; control (nt, 2): the top-drive controller's states ∫ε dt
    and T_lp. A plain container of the dynamics layer, not an analysis result.
    """

    t: np.ndarray
    y: np.ndarray  # physical state [e; ė] per row (reconstructed for reduced models)
    diagnostics: np.ndarray  # (nt, 6): WOB, TOB, bit speed (absolute), hold torque, motor
    #                          torque and string torque at the top (the last two NaN without a top drive)
    stats: dict
    status: int
    message: str
    wall_time_s: float
    n_dof: int
    reduced_modes: int | None = None
    q: np.ndarray | None = None  # modal coordinates for reduced models
    control: np.ndarray | None = None  # (nt, 2) top-drive controller states: ∫ε dt, T_lp
    static_modes: int = 0  # residual static modes added to the reduced_modes retained ones
    #: (nt,) the regenerative bit's depth of cut per revolution d (m) at the output states (zero:
    #: off the rock, bit bounce); None without [bit.rock]
    depth_of_cut: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return self.status == STATUS_OK

    @property
    def e(self) -> np.ndarray:
        return self.y[:, : self.n_dof]

    @property
    def ed(self) -> np.ndarray:
        return self.y[:, self.n_dof:]


def _run_scipy(rhs, y0, t, method, rtol, atol, max_step, progress, on_interrupt):
    """solve_ivp's stepping loop (the same OdeSolver, steps and dense output at the output
    times, so the same rows as solve_ivp(..., t_eval=t)), run here so that Ctrl-C keeps the rows
    computed so far as the compiled integrators do: SIGINT only sets a flag (see _sigint_flag),
    seen after each step. Returns (Y, stats, status, detail); rows not reached are NaN."""
    import scipy.integrate as si  # deferred, see Dynamics.run

    solver_class = getattr(si, method, None)
    if not (isinstance(solver_class, type) and issubclass(solver_class, si.OdeSolver)):
        raise InputError(f"scipy_method = {method!r}: must name a scipy.integrate OdeSolver "
                         "(DOP853, RK45, Radau, BDF, LSODA, ...)")
    Y = np.full((t.size, y0.size), np.nan)
    Y[0] = y0
    k, status, detail = 1, STATUS_OK, ""
    with _sigint_flag() as interrupted:
        solver = solver_class(rhs, float(t[0]), y0, float(t[-1]), rtol=rtol, atol=atol,
                              max_step=max_step)
        steps = 0
        while solver.status == "running" and k < t.size:
            message = solver.step()
            steps += 1
            if solver.status == "failed":
                status, detail = STATUS_STEP_FAILED, message
                break
            j = int(np.searchsorted(t, solver.t, side="right"))
            if j > k:
                Y[k:j] = solver.dense_output()(t[k:j]).T
                k = j
            if progress is not None and steps % 200 == 0:
                progress(float(solver.t), float(t[-1]))
            if interrupted and k < t.size:
                status = STATUS_INTERRUPTED
                break
    if progress is not None:
        progress(float(solver.t), float(t[-1]))
    stats = {"steps": steps, "rejected": None, "rhs_evaluations": int(solver.nfev),
             "t_reached": float(min(solver.t, t[-1]))}
    if status == STATUS_INTERRUPTED and on_interrupt == "raise":
        raise KeyboardInterrupt
    return Y, stats, status, detail


class Dynamics:
    """The equations of motion of a model, ready to integrate."""

    #: generalized-α runs a string on the wall with the Newton of the smooth forces (extrapolated
    #: predictor, the stop on the measured contraction); False (on an instance, or here for every
    #: run): each step of a contact run iterates from ë_n to the Newton tolerance, the reference it
    #: is tested and benchmarked against (docs/theory/integrators.md, "A string on the wall")
    contact_newton: bool = True
    #: the full model's element state terms (the inertia coupling and the axial-bending force)
    #: in one fused element loop, the axial-bending force by exact Gauss quadrature; True (on the
    #: class, before building): the generated closed-form kernel and a scatter per term, the
    #: reference it is tested and benchmarked against (docs/theory/integrators.md, "A string on
    #: the wall")
    state_kernels: bool = False

    def __init__(self, model, options: DynamicsOptions | None = None, modes: int | None = None,
                 families=None, static_correction: bool = True, load_patterns=None,
                 reduced_rhs: str = "local"):
        """modes: None for the full model, else the number of retained complex modes.

        Reduced models only: static_correction adds, for each force the model projects that is
        not constant (the external force, the bit's WOB and TOB when the bit law is on) and for
        each extra vector of load_patterns, the residual static mode of ReducedBasis, so that a
        constant or slowly varying force is exact at steady state whatever the mode count.
        reduced_rhs: "local" (the cost follows the nonlinearity) or "full_projection" (rebuild
        every DOF and project the whole force: the reference the first is tested against).
        """
        cfg = model.config
        held = getattr(model, "held", False)
        if not (cfg.has_wall or held):
            # past buckling a string in empty space has no valid state; inside a hole the wall
            # holds it (docs/theory/borehole.md)
            model.check_buckling()
        self.model = model
        options = options or DynamicsOptions()
        if not cfg.bit.on_bottom:  # off bottom: no bit force or torque at all
            options = dataclasses.replace(options, bit=False)
        if not (np.isfinite(options.ramp_s) and options.ramp_s >= 0.0):
            raise InputError(f"ramp_s = {options.ramp_s!r}: must be a finite number >= 0 (s)")
        if options.ramp_s > 0.0 and not model.has_top_drive:
            raise InputError("ramp_s: a ramped set speed needs a top drive (top.model = \"drive\")")
        self.options = options
        if modes is not None and held:
            raise InputError('modes: the reduced models carry no wall; the held-lateral model '
                             '(dynamics.lateral = "held") needs the full model (modes = None)')
        if modes is not None and needs_borehole(cfg):
            raise InputError("modes: the reduced models carry no wall contact, inclined-hole "
                             "gravity or mass imbalance; use the full model (modes = None)")
        self.rock = getattr(cfg.bit, "rock", None) is not None and options.bit
        if modes is not None and self.rock:
            raise InputError("modes: the reduced models do not carry the [bit.rock] regenerative "
                             "bit's rock profile; use the full model (modes = None)")
        if modes is not None and model.has_top_drive:
            raise InputError('modes: a reduced model needs the top twist held (top.model = '
                             '"constant_speed"); with a top drive use the full model (modes = None)')
        rpm = cfg.top.rpm if options.rpm is None else float(options.rpm)
        self.omega = rpm * 2 * np.pi / 60
        n, p = model.n_dof, model.half_bandwidth
        self.gains = tune(model) if model.has_top_drive else None
        self.n_control = N_CONTROL if model.has_top_drive else 0
        self.basis = None
        if modes is not None:
            if reduced_rhs not in REDUCED_RHS:
                raise InputError(f"reduced_rhs = {reduced_rhs!r}: must be 'local' or "
                                 "'full_projection'")
            patterns = []
            if static_correction:
                fe = external_force(options, n)
                if np.any(fe != 0.0):
                    patterns.append(fe)
                for dof in ((model.bit_axial_dof, model.bit_torsion_dof) if options.bit else ()):
                    if dof >= 0:
                        patterns.append(np.eye(n)[dof])
                for b in (load_patterns if load_patterns is not None else ()):
                    b = np.asarray(b, dtype=float)
                    if b.shape != (n,) or not np.all(np.isfinite(b)):
                        raise InputError(f"load_patterns: each must be {n} finite values "
                                         "(one per free DOF)")
                    patterns.append(b)
            self.basis = reduced_basis(model, self.omega, modes, families,
                                       load_patterns=patterns or None)
        #: the borehole the run sees (wall, inclined-hole gravity, imbalance), at its table
        #: speed; None without one
        self.hole = borehole(model, self.omega)
        #: the held-lateral model's wall (dsfem.laws.wall.HeldWall), None otherwise
        self.wall = held_wall(model, self.omega) if held else None
        self.sys = build_system(model, options, self.omega, self.gains, self.basis, reduced_rhs,
                                self.hole, self.wall)
        self.sys.iflags[F_STATE_KERNELS] = int(self.state_kernels)
        self.ws = workspace(n, p, self.basis.k if self.basis is not None else 0,
                            self.sys.ab_proj.shape[0],
                            rock_workspace_width(self.sys.law_params) if self.rock else 0)
        self.n = n
        #: the implicit integrator runs a state on the axis on the axial-torsional DOFs alone
        #: where that is exact (system.axial_torsional_restriction); False: on every DOF (the
        #: reference the restriction is tested against)
        self.axial_torsional_restriction = True
        self._restriction = axial_torsional_restriction(self.sys)
        #: the exponential integrator applies (a reduced model that is linear diagonal plus the
        #: bit's two scalars: dsfem.dynamics.schemes.exponential.applies)
        self.exponential = self.reduced and exponential_scheme.applies(self.sys)

    def scheme(self, method: str) -> str:
        """The scheme (a dsfem.dynamics.registry.SCHEMES name) that run(method=...) uses:
        "dopri5", "dop853", "generalized_alpha", "exponential" or "scipy" as named, and for the
        aliases "fast" DOPRI5 and "implicit" generalized-α on a full model; a reduced model asked
        for "implicit" runs the exponential integrator where it applies (self.exponential) and
        DOP853 otherwise (a basis with bending rows and the lateral couplings on: smooth and
        non-stiff, where the 8th-order scheme needs 2.2-4.2x fewer evaluations than DOPRI5 from
        rtol 1e-5 to 1e-10, measured on the 8-mode transients; docs/theory/integrators.md)."""
        return registry.resolve(method, self.reduced, self.exponential)

    # ------------------------------------------------------------------------------ states
    @property
    def reduced(self) -> bool:
        return self.basis is not None

    @property
    def state_size(self) -> int:
        return (2 * self.basis.k if self.reduced else 2 * self.n) + self.n_control

    def physical_to_state(self, e: np.ndarray, ed: np.ndarray, c=None) -> np.ndarray:
        """Integrator state from e, ė and (with a top drive) the controller states c."""
        c = np.zeros(self.n_control) if c is None else np.asarray(c, dtype=float)
        if c.shape != (self.n_control,) or not np.all(np.isfinite(c)):
            raise InputError(f"c0: must be {self.n_control} finite controller states")
        if not self.reduced:
            return np.concatenate([e, ed, c])
        q = self.basis.project(np.concatenate([ed, e]))
        return np.concatenate([q.real, q.imag])

    def state_to_physical(self, Y: np.ndarray) -> np.ndarray:
        """Rows [e; ė] from integrator states."""
        if not self.reduced:
            return Y[:, :2 * self.n]
        k = self.basis.k
        q = Y[:, :k] + 1j * Y[:, k:]
        yp = 2.0 * np.real(q @ self.basis.right.T)  # rows [ė; e]
        return np.concatenate([yp[:, self.n:], yp[:, :self.n]], axis=1)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        out = np.empty_like(y)
        compiled_rhs(t, y, self.sys, out, self.ws, np.zeros(N_DIAG))
        return out

    # ------------------------------------------------------------------------------ run
    def steady_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(e, ė, c) of steady drilling at W0 and the set-point speed: the string turning rigidly
        at Ω, twisted by the steady TOB0 = TOB(W0, Ω) that the table or motor supplies
        (with a top drive its angle is the reference, φ_top = 0, and the integrator holds
        ki ∫ε = TOB0). Start here to see whether steady drilling is stable (dsfem.analysis.stability)."""
        m = self.model
        sys = self.sys
        e = np.zeros(self.n)
        c = np.zeros(self.n_control)
        bphi = m.bit_torsion_dof
        if bphi < 0 or not self.options.bit:
            return e, np.zeros(self.n), c
        f = np.zeros(self.n)
        if self.rock:
            # the regenerative bit at depth of cut d0 = 2π V/Ω: TOB0 = ½ ε a² d0 + ½ μ γ a σ a l,
            # and the WOB of steady drilling, W_c + σ a l, replaces W0 at the bit
            wob0, tob0 = rock_bit.steady_forces(sys.law_params, self.omega)
            if m.bit_axial_dof >= 0:
                f[m.bit_axial_dof] = sys.fpar[P_W0] - wob0
            family = (m.dof_family == "torsional") | (m.dof_family == "axial")
        else:
            tob0, _ = torque_on_bit(int(sys.iflags[F_LAW]), sys.law_params, sys.fpar[P_W0],
                                    self.omega, 0.0)
            family = m.dof_family == "torsional"
        # a top drive's angle and, under a constant hook load, the axial drift are free: held at
        # zero (the steady WOB is then W0 exactly, f is zero on the axial DOFs)
        idx = np.nonzero(family & (np.arange(self.n) != m.top_torsion_dof)
                         & (np.arange(self.n) != m.top_axial_dof))[0]
        f[bphi] = -tob0
        e[idx] = np.linalg.solve(m.stiffness[np.ix_(idx, idx)], f[idx])
        if m.has_top_drive:
            c[0] = tob0 / self.gains.ki if self.gains.ki > 0 else 0.0
            c[1] = tob0  # the low-passed string torque has settled
        return e, np.zeros(self.n), c

    def run(self, t, e0=None, ed0=None, method: str = "implicit", rtol: float = 1e-8,
            atol: float = 1e-10, max_step: float = np.inf, max_steps: int = 50_000_000,
            scipy_method: str = "DOP853", progress=None, c0=None,
            rho_inf: float = 0.8, first_step: float = 0.0, on_interrupt: str = "raise") -> Response:
        """Integrate over the output times `t` (s) from the static state plus (e0, ė0), and
        with a top drive from the controller states c0 (default zero: motor torque 0).

        method: a scheme of dsfem.dynamics.registry by name, "dopri5", "dop853",
        "generalized_alpha" (full models), "exponential" (reduced models where it applies,
        self.exponential) or "scipy" (solve_ivp), or an alias: "fast" runs DOPRI5, "implicit"
        (the default) generalized-α on a full model and on a reduced one the exponential
        integrator where it applies, else DOP853 (Dynamics.scheme says which).
        Response.stats["integrator"] says which one ran.
        rho_inf: generalized-α's spectral radius at ωh → ∞; first_step: its first step (0: an
        estimate).
        The compiled runs (all but "scipy") return to Python after every chunk of
        CHUNK_WORK // (state size) steps, a fraction of a second. progress: None, or a callable(t_reached, t_end) called after each chunk.
        on_interrupt: what Ctrl-C (SIGINT, main thread) does: "raise" KeyboardInterrupt once the
        current chunk returns, or "stop": return the rows computed so far with
        status = STATUS_INTERRUPTED and message "interrupted".
        """
        if on_interrupt not in ("raise", "stop"):
            raise InputError(f"on_interrupt = {on_interrupt!r}: must be 'raise' or 'stop'")
        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0) or not np.all(np.isfinite(t)):
            raise InputError("t: must be at least two increasing, finite output times (s)")
        for name, val in (("rtol", rtol), ("atol", atol)):
            if not (np.isfinite(val) and val > 0):
                raise InputError(f"{name} = {val}: must be a finite number > 0")
        zero = np.zeros(self.n)
        y0 = self.physical_to_state(zero if e0 is None else np.asarray(e0, float),
                                    zero if ed0 is None else np.asarray(ed0, float), c0)
        scheme = registry.SCHEMES[self.scheme(method)]
        if scheme.name == "exponential" and not self.exponential:
            raise InputError('method = "exponential": only for a reduced model whose basis '
                             "has no bending rows or no lateral coupling on (the stick-slip "
                             "basis); use method='dopri5'")
        if scheme.name == "generalized_alpha" and not (0.0 <= rho_inf <= 1.0):
            raise InputError(f"rho_inf = {rho_inf}: must be in [0, 1]")
        if self.rock:
            if scheme.function is None:
                raise InputError('method = "scipy": solve_ivp cannot commit the [bit.rock] '
                                 "profile on accepted steps only; use 'dopri5', 'dop853' or "
                                 "'generalized_alpha'")
            # a step turns the bit through at most a quarter of a blade sector at 4 Ω
            max_step = min(max_step, self.rock_max_step)
        start = time.perf_counter()
        if scheme.function is None:
            # deferred: scipy.integrate (with scipy.special and .optimize) is ~0.3 s of start-up
            # that every compiled run would pay for this reference path
            Y, stats, status, detail = _run_scipy(self.rhs, y0, t, scipy_method, rtol, atol,
                                                  max_step, progress, on_interrupt)
            message = STATUS_TEXT[status] + (f" ({detail})" if detail else "")
        else:
            Y, stats, status = self._run_scheme(scheme, y0, t, rtol, atol, max_step, max_steps,
                                                progress, on_interrupt, first_step, rho_inf)
            message = STATUS_TEXT[int(status)]
        wall = time.perf_counter() - start
        depth = None
        if self.rock:
            diag, depth = self._rock_diagnostics(t, Y)
        else:
            diag = _compiled(compiled_diagnostics, self.sys, t, Y, self.ws)
        return Response(t=t, y=self.state_to_physical(Y), diagnostics=diag, stats=stats,
                        status=int(status), message=message, wall_time_s=wall, n_dof=self.n,
                        reduced_modes=self.basis.retained if self.reduced else None,
                        static_modes=self.basis.static_vectors if self.reduced else 0,
                        q=Y if self.reduced else None,
                        control=Y[:, 2 * self.n:] if self.n_control else None,
                        depth_of_cut=depth)

    def _run_scheme(self, scheme, y0, t, rtol, atol, max_step, max_steps, progress,
                    on_interrupt, first_step, rho_inf, order: int = 3, level: int = -1):
        """A compiled scheme of the registry, in chunks (see _run_chunked), with the history it
        carries between chunks (scheme.aux_size) and the counters it reports (scheme.stats).
        rho_inf: generalized-α's; order, level: the exponential integrator's (_run_exponential)."""
        max_step = float(min(max_step, 1e300))
        sys, y, ws, cols, h0 = self.sys, y0, self.ws, None, 0.0
        args = ()
        if scheme.name == "generalized_alpha":
            h0 = float(first_step)
            if self.axial_torsional_restriction and self._restriction is not None:
                n = self.n
                lateral = self.sys.vecs[V_BENDING] != 0.0
                if not (np.any(y0[:n][lateral] != 0.0) or np.any(y0[n:2 * n][lateral] != 0.0)):
                    # on the axis and nothing lateral acts: it stays there exactly (see
                    # system.axial_torsional_restriction), so integrate the other DOFs alone
                    sys, at, ws = self._restriction
                    cols = np.concatenate([at, n + at, 2 * n + np.arange(self.n_control)])
                    y = y0[cols]
            args = (float(rho_inf), np.zeros(scheme.aux_size(sys.mats.shape[2])),
                    int(self.contact_newton))
        elif scheme.name == "exponential":
            h0 = float(first_step)
            args = ((np.zeros(scheme.aux_size(self.n)),)
                    + exponential_scheme.coefficient_cache(self.basis.k)
                    + (int(order), int(level)))
        function = scheme.function
        if self.rock:  # the surface of steady drilling under the starting state
            rock_bit.start_rock(sys, ws, float(t[0]), y if cols is not None else y0)

        def chunk(y, t_chunk, h, budget):
            return function(sys, y, t_chunk, rtol, atol, h, max_step, budget, ws, *args)

        Y, total, t_now, status = self._run_chunked(chunk, y0 if cols is None else y, t, h0,
                                                    max_steps, progress, on_interrupt,
                                                    STATS_STATE, work_size=y0.size, columns=cols)
        stats = {key: int(total[slot]) for key, slot in scheme.stats}
        stats["t_reached"] = t_now
        if scheme.name == "generalized_alpha":
            stats["integrator"] = f"generalized-alpha (rho_inf={rho_inf:g})"
            stats["dofs_integrated"] = int(sys.mats.shape[2])
        elif scheme.name == "exponential":
            stats["integrator"] = f"exponential (reduced model, order {order})"
        else:
            stats["integrator"] = scheme.name + (" (reduced model)" if self.reduced else "")
        return Y, stats, int(status)

    @property
    def rock_max_step(self) -> float:
        """The largest step (s) with the regenerative bit: a quarter of the time a blade sector
        takes at 4 Ω (dsfem.laws.rock.commit assumes a step turns the bit through less than one
        sector; a slipping bit turns at up to ~3 Ω)."""
        blades = int(self.sys.law_params[0])
        return 0.25 * (2 * np.pi / blades) / (4.0 * self.omega)

    def _rock_diagnostics(self, t: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """diagnostics() of a regenerative-bit run: the forces at each output state against the
        profile as the blades left it up to there, rebuilt from the steady surface under Y[0] by
        committing the output states in turn (the profile between two outputs is then the
        commit's U linear in Φ over the output interval, not over the run's steps); and the
        depth of cut d (m) there. Returns (diagnostics, depth)."""
        ws = self.ws.copy()
        rock_bit.start_rock(self.sys, ws, float(t[0]), Y[0])
        out = np.full((Y.shape[0], N_DIAGNOSTICS), np.nan)
        depth = np.full(Y.shape[0], np.nan)
        at_depth = int(ws[W_SCALARS, WS_ROCK]) + RT_OUT + O_DEPTH
        flat = ws.reshape(-1)
        tmp = np.empty(Y.shape[1])
        diag = np.zeros(N_DIAG)
        drive = self.sys.iflags[F_TOP] >= 0
        for k in range(Y.shape[0]):
            if not np.isfinite(Y[k, 0]):
                break
            compiled_rhs(t[k], Y[k], self.sys, tmp, ws, diag)
            out[k, :D_MOTOR] = diag[:D_MOTOR]
            if drive:
                out[k, D_MOTOR:N_DIAGNOSTICS] = diag[D_MOTOR:N_DIAGNOSTICS]
            depth[k] = flat[at_depth]
            rock_bit.commit_rock(ws)
        return out, depth

    def _run_exponential(self, y0, t, rtol, atol, max_step, max_steps, progress, on_interrupt,
                         first_step=0.0, order: int = 3, level: int = -1):
        """The exponential integrator with its order (3, or 2: the exponential trapezoid) and,
        for level >= 0, fixed steps Δ/2^level (tests of the order); returns (Y, stats,
        status)."""
        return self._run_scheme(registry.SCHEMES["exponential"], y0, t, rtol, atol, max_step,
                                max_steps, progress, on_interrupt, first_step, 0.8, order, level)

    @staticmethod
    def _run_chunked(chunk, y0, t, h0, max_steps, progress, on_interrupt, state_at,
                     work_size=None, columns=None):
        """Run a compiled integrator `chunk(y, t_chunk, h, budget) -> (Y, stats, status)` in
        chunks that each return to Python after a step budget of CHUNK_WORK // (state size),
        a fraction of a second, so a progress line moves and Ctrl-C is seen within a second.
        The budget depends only on the problem (not on measured wall time), so the chunks, and
        the results, are the same from run to run. A chunk stopped by its budget
        continues from the state (stats[state_at:]) and step size (stats[S_H]) it reached.
        The counters of S_SUMMED (those before state_at but t and h) are summed over chunks.
        The outputs are also split, into about 50 chunks to begin with (so that a progress line
        moves with the outputs). A chunk ends on an output time, which cuts the step there, and
        each call costs a little: when a chunk reached its outputs with less work than
        GROW_BELOW_WORK (a reduced model: ~6 DOPRI5 steps a chunk on the 8-mode transient, a
        third of them cut; the exponential integrator's whole run is milliseconds) the next one
        gets the outputs that would bring its work to GROW_BELOW_WORK, 4 to 64 times its own
        (DOP853 on the 8-mode transient: 2 chunks instead of 4). That depends on the step counts only, so it is as
        reproducible as the budget. work_size: the state size these rules count (default
        y0's; the whole model's for its axial-torsional restriction, whose chunks, and so
        results, are then those of the whole model). columns: where y0's entries go in the
        returned rows of work_size values (the others zero), None: Y's rows are the states."""
        n_out, m = t.size, (y0.size if work_size is None else int(work_size))
        if columns is None:
            Y = np.full((n_out, y0.size), np.nan)
            columns = slice(None)
        else:  # the left-out entries are exact zeros: the rows are written once, in place
            Y = np.zeros((n_out, m))
        Y[0, columns] = y0
        # rows per chunk: at most ~50 chunks' worth (progress is seen), and the chunk's own
        # output array (allocated by the compiled call) stays below CHUNK_BYTES
        rows = max(1, min(-(-(n_out - 1) // 50), CHUNK_BYTES // (8 * m)))
        total = np.zeros(state_at)
        summed = [i for i in S_SUMMED if i < state_at]
        k, t_now, y, h, status = 0, float(t[0]), y0, float(h0), STATUS_OK
        chunk_steps = int(min(MAX_CHUNK_STEPS, max(MIN_CHUNK_STEPS, CHUNK_WORK // m)))
        with _sigint_flag() as interrupted:
            while k < n_out - 1:
                t_chunk = np.concatenate(([t_now], t[k + 1:k + 1 + rows]))
                budget = int(min(chunk_steps, max_steps - total[S_STEPS]))
                Yc, st, status = chunk(y, t_chunk, h, budget)
                filled = np.isfinite(Yc[1:, 0])
                got = int(filled.size if filled.all() else np.argmin(filled))
                if got == t_chunk.size - 1 and st[S_STEPS] * m < GROW_BELOW_WORK:
                    grow = min(64, max(4, GROW_BELOW_WORK // max(1, int(st[S_STEPS]) * m)))
                    rows = min(grow * rows, max(1, CHUNK_BYTES // (8 * m)))
                Y[k + 1:k + 1 + got, columns] = Yc[1:1 + got]
                k += got
                total[summed] += st[summed]
                t_now, h, y = float(st[S_T]), float(st[S_H]), st[state_at:].copy()
                if progress is not None:
                    progress(t_now, float(t[-1]))
                if status == STATUS_MAX_STEPS and total[S_STEPS] < max_steps:
                    status = STATUS_OK  # this chunk's budget, not the run's: go on
                if status != STATUS_OK:
                    break
                if interrupted:
                    status = STATUS_INTERRUPTED
                    break
        Y[k + 1:] = np.nan  # the rows not reached
        if status == STATUS_INTERRUPTED and on_interrupt == "raise":
            raise KeyboardInterrupt
        return Y, total, t_now, status

    # ------------------------------------------------------------------------------ energy
    def energy(self, e: np.ndarray, ed: np.ndarray) -> float:
        """T + U about the static state: ½ėᵀ(M0 + Mc(e))ė + ½eᵀKe + U_nl(e) (docs/theory/energies.md).

        Conserved with Ω = 0, no damping and the bit law off (Jacobi integral; also at constant
        Ω, where the gyroscopic forces do no work)."""
        m = self.model
        kin = 0.5 * ed @ (m.mass @ ed)
        if self.options.inertia_coupling:
            mc = band_to_dense(mass_coupling_band(m.mesh.props, m.dofmap, m.half_bandwidth, e, m.n_dof))
            kin += 0.5 * ed @ (mc @ ed)
        pot = 0.5 * e @ (m.stiffness @ e)
        if self.options.axial_bending:
            pot += axial_bending_energy_total(m.mesh.props, m.dofmap, e)
        return float(kin + pot)

