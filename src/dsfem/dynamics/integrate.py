"""Time integration of the full and reduced models: system set-up, fast and reference paths.

    sim = Dynamics(model, DynamicsOptions(...), modes=None)   # full order
    sim = Dynamics(model, opts, modes=8)                        # 8 complex modes retained
    resp = sim.run(y0=None, t=np.linspace(0, 20, 2001))   # method="implicit" | "fast" | "scipy"

`method="implicit"` (the default) is generalized-α with Newton on the banded effective matrix,
all in numba (dsfem.dynamics.implicit): its step is set by accuracy, not by the highest element mode.
`method="fast"` runs the whole DOPRI5 loop in numba (dsfem.dynamics.rhs.dopri5), `method="dop853"`
the 8th-order DOP853 (dsfem.dynamics.dop853); `method="scipy"` is the reference:
scipy.integrate.solve_ivp (DOP853 by default) on the same compiled right-hand side. A reduced
model without lateral couplings in play (the stick-slip basis) runs, under "implicit", the
exponential integrator of dsfem.dynamics.expo (also `method="exponential"`), any other reduced
model (the transients' bases with bending rows) DOP853.
"""

from __future__ import annotations

import signal
import threading
import time
import weakref
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from dsfem.errors import InputError
from dsfem.dynamics import rhs as D
from dsfem.dynamics import implicit as I
from dsfem.dynamics import expo as X
from dsfem.dynamics import dop853 as P8
from dsfem.dynamics.system import (
    needs_borehole,
    F_LAW,
    N_CONTROL,
    N_DIAG,
    P_W0,
    REDUCED_RHS,
    S_H,
    S_JACOBIANS,
    S_NEWTON,
    S_NFEV,
    S_REJECTED,
    S_STEPS,
    S_SUMMED,
    S_T,
    STATUS_INTERRUPTED,
    STATUS_MAX_STEPS,
    STATUS_OK,
    STATUS_STEP_FAILED,
    STATUS_TEXT,
    V_BENDING,
    axial_torsional_restriction,
    borehole,
    build_system,
    external_force,
    workspace,
)
from dsfem.model.assembly import axial_bending_energy_total, band_to_dense, mass_coupling_band
from dsfem.model.eigen import FAMILIES, complex_modes, energy_fractions
from dsfem.laws.control import tune
from dsfem.laws.bit import torque_on_bit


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


@dataclass
class ReducedBasis:
    """k complex modes (Im λ > 0), right/left vectors with LᵀAR = I.

    Without a static correction these are the `retained` lowest modes of the model. With one
    (reduced_basis(..., load_patterns=...), see _static_correction) the retained modes come
    first, unchanged, followed by `static_vectors` residual static modes (one oscillator per
    load pattern, or two real modes if it is overdamped) that carry the truncated modes' static
    flexibility. A real eigenvalue is stored as a mode with a real shape and half its left
    vector, so that 2 Re(R q) still rebuilds it.
    """

    eigenvalues: np.ndarray  # (k,)
    right: np.ndarray  # (2n, k), rows [velocities; displacements]
    left: np.ndarray  # (2n, k)
    families: list[str]
    A: np.ndarray = field(repr=False)  # state-space A of REFERENCE §4
    retained: int = 0  # modes asked for (k without a static correction)
    static_vectors: int = 0  # modes added by the static correction

    @property
    def k(self) -> int:
        return self.eigenvalues.shape[0]

    def project(self, y_phys: np.ndarray) -> np.ndarray:
        """Modal coordinates q of a physical state y = [ė; e]: q = Lᵀ A y (by LᵀAR = I)."""
        return self.left.T @ (self.A @ y_phys)

    def to_physical(self, q: np.ndarray) -> np.ndarray:
        return 2.0 * np.real(self.right @ q)


def _family_blocks_decoupled(model) -> bool:
    """True when M, K, G and C couple no two families (axial, lateral, torsional): then every
    non-degenerate mode lives in one family and its other rows are zero but for round-off."""
    fam = model.dof_family
    off = fam[:, None] != fam[None, :]
    for mat in (model.mass, model.stiffness, model.gyroscopic, model.damping):
        scale = np.abs(mat).max()
        if scale > 0 and np.abs(mat[off]).max() > 1e-12 * scale:
            return False
    return True


def _clean_families(model, right, left, A, families):
    """Zero the round-off rows of each mode outside its family (when the families decouple) and
    keep each lᵀAr (1, or ½ for a real mode): the reduced model then sees exactly zero lateral
    state in a torsional-axial basis, so its local right-hand side skips the lateral couplings
    exactly."""
    if not _family_blocks_decoupled(model):
        return right, left
    fam2 = np.tile(model.dof_family, 2)
    right, left = right.copy(), left.copy()
    for j, f in enumerate(families):
        other = fam2 != f
        before = left[:, j] @ (A @ right[:, j])
        for vec in (right[:, j], left[:, j]):
            size = np.abs(vec).max()
            if size > 0 and np.abs(vec[other]).max() <= 1e-8 * size:
                vec[other] = 0.0
        left[:, j] *= before / (left[:, j] @ (A @ right[:, j]))
    return right, left


_COMPLEX_MODES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def reduced_basis(model, omega: float, count: int, families=None,
                  load_patterns=None) -> ReducedBasis:
    """The `count` lowest modes, optionally only of the given families (e.g. torsional, axial).

    load_patterns: force vectors b (n each) whose static response K⁻¹ b must be represented
    exactly (static, residual-flexibility correction): each adds the part of K⁻¹ b outside the
    retained shapes to the basis (REFERENCE §4; see ReducedBasis).
    """
    if count < 1:
        raise InputError(f"modes = {count}: must be an integer >= 1")
    # one eigen-solution per model and speed: --modes auto builds many bases of one model
    per_model = _COMPLEX_MODES.setdefault(model, {})
    if float(omega) not in per_model:
        per_model.clear()
        per_model[float(omega)] = complex_modes(model, omega)
    cm = per_model[float(omega)]
    n = model.n_dof
    frac = energy_fractions(model, cm.right[n:])
    fam = [FAMILIES[int(k)] for k in np.argmax(frac, axis=1)]
    idx = [i for i, f in enumerate(fam) if families is None or f in families]
    if count > len(idx):
        raise InputError(f"modes = {count}: the model has only {len(idx)} modes"
                         + (f" of families {', '.join(families)}" if families else ""))
    idx = np.array(idx[:count])
    fams = [fam[i] for i in idx]
    right, left = _clean_families(model, cm.right[:, idx], cm.left[:, idx], cm.A, fams)
    basis = ReducedBasis(cm.eigenvalues[idx], right, left, fams, cm.A, retained=count)
    if load_patterns is not None and len(load_patterns):
        basis = _static_correction(model, cm, basis,
                                   np.asarray(load_patterns, float).reshape(-1, n))
    return basis


def _static_correction(model, cm, basis: ReducedBasis, patterns: np.ndarray) -> ReducedBasis:
    """Add residual static modes: state-space Petrov-Galerkin on span{retained modes, P[0; d],
    P[d; 0]} for each static shape d = K⁻¹ b, P the projector that removes the retained modes
    (P y = y − 2 Re(R Lᵀ A y)).

    The static state y* = [0; d] lies in the span, so the reduced statics are exact; the extra
    vectors are A-orthogonal to the retained left vectors and the test vectors to the retained
    right ones, so the retained modes (eigenvalues and shapes) stay exactly as they were and the
    extra block is a small separate pencil (2 states per pattern: an oscillator whose
    frequency is the static shape's, after the retained modes are taken out)."""
    n = model.n_dof
    A, B = cm.A, cm.B
    Rk, Lk = basis.right, basis.left
    static = np.linalg.solve(model.stiffness, patterns.T)  # n x s
    raw = []
    for d in static.T:
        if np.any(d != 0.0):
            z = np.zeros(n)
            raw += [np.concatenate([z, d]), np.concatenate([d, z])]  # [0; d] first: the statics
    if not raw:
        return basis
    raw = np.array(raw).T  # 2n x 2s
    V, W = raw.copy(), raw.copy()
    for _ in range(2):  # twice: one pass leaves cancellation errors of the large K block
        V -= 2.0 * np.real(Rk @ (Lk.T @ (A @ V)))
        W -= 2.0 * np.real(Lk @ (Rk.T @ (A.T @ W)))
    # keep only new directions: not carried by the retained modes (e.g. when every mode is
    # kept) nor by an earlier pattern (e.g. an extra pattern parallel to the external force)
    keep, ortho = [], []
    for j in range(V.shape[1]):
        v = V[:, j] / np.linalg.norm(raw[:, j])
        size = np.linalg.norm(v)
        for _ in range(2):
            for o in ortho:
                v = v - o * (o @ v)
        if np.linalg.norm(v) > 1e-8 * max(size, 1e-300) and size > 1e-8:
            keep.append(j)
            ortho.append(v / np.linalg.norm(v))
    if not keep:
        return basis
    V, W = V[:, keep], W[:, keep]
    A_s, B_s = W.T @ A @ V, W.T @ B @ V
    mu, vl, vr = sla.eig(B_s, A_s, left=True, right=True)
    lam = -mu
    tol = 1e-9 * max(1.0, np.abs(lam).max())
    real = np.abs(lam.imag) <= tol
    idx = np.nonzero((lam.imag > tol) | real)[0]
    lam, vl, vr, real = lam[idx], vl[:, idx], vr[:, idx], real[idx]
    l_s = vl.conj()
    for j in np.nonzero(real)[0]:  # real shapes and left vectors for a real eigenvalue
        lam[j] = lam[j].real
        for vec in (vr[:, j], l_s[:, j]):
            big = vec[np.argmax(np.abs(vec))]
            vec /= big / abs(big)
            vec.imag = 0.0
    l_s = l_s / np.einsum("im,ij,jm->m", l_s, A_s, vr)
    l_s[:, real] *= 0.5  # y = 2 Re(r q) rebuilds a real mode too
    if np.any(lam.real > 1e-9 * np.abs(lam).max()):
        raise RuntimeError("static correction: the residual modes are unstable "
                           f"(eigenvalues {lam}); use static_correction=False")
    right_s, left_s = V @ vr, W @ l_s
    frac = energy_fractions(model, right_s[n:])
    fams_s = [FAMILIES[int(k)] for k in np.argmax(frac, axis=1)]
    right_s, left_s = _clean_families(model, right_s, left_s, A, fams_s)
    return ReducedBasis(np.concatenate([basis.eigenvalues, lam]), np.hstack([Rk, right_s]),
                        np.hstack([Lk, left_s]), basis.families + fams_s, A,
                        retained=basis.retained, static_vectors=int(lam.size))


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
        if not cfg.has_wall:
            # past buckling a string in empty space has no valid state; inside a hole the wall
            # holds it (REFERENCE §12)
            model.check_buckling()
        self.model = model
        self.options = options = options or DynamicsOptions()
        if modes is not None and needs_borehole(cfg):
            raise InputError("modes: the reduced models carry no wall contact, inclined-hole "
                             "gravity or mass imbalance; use the full model (modes = None)")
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
        self.sys = build_system(model, options, self.omega, self.gains, self.basis, reduced_rhs,
                                self.hole)
        self.ws = workspace(n, p, self.basis.k if self.basis is not None else 0,
                            self.sys.ab_proj.shape[0])
        self.n = n
        #: the implicit integrator runs a state on the axis on the axial-torsional DOFs alone
        #: where that is exact (system.axial_torsional_restriction); False: on every DOF (the
        #: reference the restriction is tested against)
        self.axial_torsional_restriction = True
        self._restriction = axial_torsional_restriction(self.sys)
        #: the exponential integrator applies (a reduced model that is linear diagonal plus the
        #: bit's two scalars: dsfem.dynamics.expo.applies)
        self.exponential = self.reduced and X.applies(self.sys)

    def scheme(self, method: str) -> str:
        """The integrator that run(method=...) uses: "implicit" (generalized-α), "exponential",
        "fast" (DOPRI5), "dop853" or "scipy". A reduced model asked for "implicit" runs the
        exponential integrator where it applies (self.exponential) and DOP853 otherwise (a basis
        with bending rows and the lateral couplings on: smooth and non-stiff, where the
        8th-order scheme needs 2.2-4.2x fewer evaluations than DOPRI5 from rtol 1e-5 to 1e-10,
        measured on the 8-mode transients; README, "Reduced models")."""
        if method == "implicit" and self.reduced:
            return "exponential" if self.exponential else "dop853"
        return method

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
        D.rhs(t, y, self.sys, out, self.ws, np.zeros(N_DIAG))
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
        tob0, _ = torque_on_bit(int(sys.iflags[F_LAW]), sys.law_params, sys.fpar[P_W0],
                                self.omega, 0.0)
        idx = np.nonzero((m.dof_family == "torsional") & (np.arange(self.n) != m.top_torsion_dof))[0]
        f = np.zeros(self.n)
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

        method: "implicit" (generalized-α with banded Newton, dsfem.dynamics.implicit; a reduced
        model is integrated by the exponential integrator then when it applies (self.exponential:
        no lateral coupling in play, dsfem.dynamics.expo), else by DOP853), "fast" (DOPRI5 in
        numba), "dop853" (DOP853 in numba, dsfem.dynamics.dop853), "exponential"
        (dsfem.dynamics.expo; reduced models where it applies) or "scipy" (solve_ivp).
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
        start = time.perf_counter()
        scheme = self.scheme(method)
        if scheme in ("fast", "dop853"):
            Y, stats, status = self._run_fast(y0, t, rtol, atol, max_step, max_steps, progress,
                                              on_interrupt, scheme)
            stats["integrator"] = (("dopri5" if scheme == "fast" else "dop853")
                                   + (" (reduced model)" if self.reduced else ""))
            message = STATUS_TEXT[int(status)]
        elif scheme == "exponential":
            if not self.exponential:
                raise InputError('method = "exponential": only for a reduced model whose basis '
                                 "has no bending rows or no lateral coupling on (the stick-slip "
                                 "basis); use method='fast'")
            Y, stats, status = self._run_exponential(y0, t, rtol, atol, max_step, max_steps,
                                                     progress, on_interrupt, first_step)
            message = STATUS_TEXT[int(status)]
        elif scheme == "implicit":
            Y, stats, status = self._run_implicit(y0, t, rtol, atol, max_step, max_steps,
                                                  progress, rho_inf, first_step, on_interrupt)
            message = STATUS_TEXT[int(status)]
        elif scheme == "scipy":
            # deferred: scipy.integrate (with scipy.special and .optimize) is ~0.3 s of start-up
            # that every compiled run would pay for this reference path
            Y, stats, status, detail = _run_scipy(self.rhs, y0, t, scipy_method, rtol, atol,
                                                  max_step, progress, on_interrupt)
            message = STATUS_TEXT[status] + (f" ({detail})" if detail else "")
        else:
            raise InputError(f"method = {method!r}: must be 'implicit', 'fast', 'dop853', "
                             "'exponential' or 'scipy'")
        wall = time.perf_counter() - start
        diag = _compiled(D.diagnostics, self.sys, t, Y, self.ws)
        return Response(t=t, y=self.state_to_physical(Y), diagnostics=diag, stats=stats,
                        status=int(status), message=message, wall_time_s=wall, n_dof=self.n,
                        reduced_modes=self.basis.retained if self.reduced else None,
                        static_modes=self.basis.static_vectors if self.reduced else 0,
                        q=Y if self.reduced else None,
                        control=Y[:, 2 * self.n:] if self.n_control else None)

    def _run_fast(self, y0, t, rtol, atol, max_step, max_steps, progress, on_interrupt,
                  scheme="fast"):
        """The compiled DOPRI5 (scheme "fast") or DOP853 (scheme "dop853", dsfem.dynamics.dop853,
        the same contract), in chunks (see _run_chunked)."""
        max_step = float(min(max_step, 1e300))
        integrator = D.dopri5 if scheme == "fast" else P8.dop853

        def chunk(y, t_chunk, h, budget):
            return integrator(self.sys, y, t_chunk, rtol, atol, h, max_step, budget, self.ws)

        state_at = D.STATS_STATE if scheme == "fast" else P8.STATS_STATE
        Y, total, t_now, status = self._run_chunked(chunk, y0, t, 0.0, max_steps, progress,
                                                    on_interrupt, state_at)
        return Y, {"steps": int(total[S_STEPS]), "rejected": int(total[S_REJECTED]),
                   "rhs_evaluations": int(total[S_NFEV]), "t_reached": t_now}, int(status)

    def _run_exponential(self, y0, t, rtol, atol, max_step, max_steps, progress, on_interrupt,
                         first_step=0.0, order: int = 3, level: int = -1):
        """The compiled exponential integrator of the reduced model (dsfem.dynamics.expo), in
        chunks (see _run_chunked); its history (the last bit forces and step, the stick state)
        carries over between chunks in `aux`. level >= 0: fixed steps Δ/2^level (tests)."""
        max_step = float(min(max_step, 1e300))
        aux = np.zeros(X.aux_size())
        coef, ro, valid = X.coefficient_cache(self.basis.k)

        def chunk(y, t_chunk, h, budget):
            return X.exponential(self.sys, y, t_chunk, rtol, atol, h, max_step, budget, self.ws,
                                 aux, coef, ro, valid, int(order), int(level))

        Y, total, t_now, status = self._run_chunked(chunk, y0, t, float(first_step), max_steps,
                                                    progress, on_interrupt, X.STATS_STATE)
        return Y, {"steps": int(total[S_STEPS]), "rejected": int(total[S_REJECTED]),
                   "rhs_evaluations": int(total[S_NFEV]),
                   "newton_iterations": int(total[S_NEWTON]),
                   "coefficient_sets": int(total[S_JACOBIANS]), "t_reached": t_now,
                   "integrator": f"exponential (reduced model, order {order})"}, int(status)

    def _run_implicit(self, y0, t, rtol, atol, max_step, max_steps, progress, rho_inf,
                      first_step=0.0, on_interrupt="raise"):
        """The compiled generalized-α (dsfem.dynamics.implicit), in chunks (see _run_chunked); its
        history (previous step, the α-acceleration) carries over between chunks in `aux`."""
        if not (0.0 <= rho_inf <= 1.0):
            raise InputError(f"rho_inf = {rho_inf}: must be in [0, 1]")
        max_step = float(min(max_step, 1e300))
        sys, y, ws, cols = self.sys, y0, self.ws, None
        if self.axial_torsional_restriction and self._restriction is not None:
            n = self.n
            lateral = self.sys.vecs[V_BENDING] != 0.0
            if not (np.any(y0[:n][lateral] != 0.0) or np.any(y0[n:2 * n][lateral] != 0.0)):
                # on the axis and nothing lateral acts: it stays there exactly (see
                # system.axial_torsional_restriction), so integrate the other DOFs alone
                sys, at, ws = self._restriction
                cols = np.concatenate([at, n + at, 2 * n + np.arange(self.n_control)])
                y = y0[cols]
        aux = np.zeros(I.aux_size(sys.mats.shape[2]))

        def chunk(y, t_chunk, h, budget):
            return I.generalized_alpha(sys, y, t_chunk, rtol, atol, h, max_step, budget, ws,
                                       float(rho_inf), aux)

        Y, total, t_now, status = self._run_chunked(chunk, y, t, float(first_step), max_steps,
                                                    progress, on_interrupt, I.STATS_STATE,
                                                    work_size=y0.size, columns=cols)
        return Y, {"steps": int(total[S_STEPS]), "rejected": int(total[S_REJECTED]),
                   "rhs_evaluations": int(total[S_NFEV]),
                   "newton_iterations": int(total[S_NEWTON]),
                   "newton_matrices": int(total[S_JACOBIANS]), "t_reached": t_now,
                   "integrator": f"generalized-alpha (rho_inf={rho_inf:g})",
                   "dofs_integrated": int(sys.mats.shape[2])}, int(status)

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
        """T + U about the static state: ½ėᵀ(M0 + Mc(e))ė + ½eᵀKe + U_nl(e) (REFERENCE §3).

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

