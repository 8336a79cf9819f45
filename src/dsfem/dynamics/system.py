"""The compiled system (read-only) and its workspace (all scratch), addressed by name.

    sys = build_system(model, options, omega, gains, basis)   # what the compiled code reads
    ws = workspace(n, p, k)                                    # what it writes

System is a NamedTuple of arrays, which numba compiles (and caches) like a plain tuple; every
compiled function reads its fields by name (``sys.iflags[F_TOP]``) and none writes it, so one
System can be shared by runs, tests and threads that each hold their own workspace. The layouts
of the small arrays inside it (IFLAGS, FPAR, MATS, VECS), of the workspace's rows (WORKSPACE,
SCALARS, workspace_mc, workspace_bands), of the diagnostics the right-hand side reports (DIAG),
of the stats every integrator returns (STATS) and the status codes (STATUS) are declared here,
once each, by name (dsfem.dynamics.layout.Layout: the lengths follow), for the right-hand side
(dsfem.dynamics.rhs), the schemes (dsfem.dynamics.schemes), their shared stepping code
(dsfem.dynamics.stepping) and the driver (dsfem.dynamics.integrate); docs/theory/integrators.md
lists them.

Note on the numba cache: the constants below are frozen into the compiled functions that read
them, and numba's cache only watches the file of each function: after changing this file run
`make clean-cache`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from dsfem.errors import InputError
from dsfem.generated import DOF_NAMES, PROP_NAMES as ELEMENT_PROP_NAMES
from dsfem.model.assembly import (
    AB_GAUSS_POINTS,
    ELEMENT_DOFS,
    ab_gauss_table,
    band_cholesky,
    band_cholesky_solve,
    band_to_dense,
    band_rows_reaching,
    bending_mask,
)
from dsfem.model.subsystems import string_torque_coefficient
from dsfem.laws.bit import LAW_KARNOPP, pack_law
from dsfem.model.borehole import Borehole, nodal_imbalance
from dsfem.generated.contact_kernels import PROP_NAMES as CONTACT_PROP_NAMES
from dsfem.generated.wall_kernels import PROP_NAMES as WALL_PROP_NAMES
from dsfem.dynamics.layout import Layout
from dsfem.dynamics.rock_pack import RB_Z_AXIAL, pack_rock_system, rock_workspace_width

# ------------------------------------------------------------------------------ iflags layout
IFLAGS = Layout("iflags", "F_", [
    ("F_INERTIA", "1: the torsional-transverse inertia coupling (Mc(e) and its forces) is on"),
    ("F_AXIAL_BENDING", "1: the nonlinear axial-bending coupling is on"),
    ("F_BIT", "1: the bit law acts (WOB ripple and TOB); 0: constant W0, no torque"),
    ("F_LAW", "the bit law's id (dsfem.laws.bit.pack_law)"),
    ("F_BIT_U", "the bit's axial DOF (−1: held)"),
    ("F_BIT_PHI", "the bit's torsional DOF (−1: held)"),
    ("F_REDUCED", "0: full model; REDUCED_LOCAL: the reduced model whose right-hand side visits "
                  "only the DOFs where forces act; REDUCED_FULL_PROJECTION: the reference that "
                  "rebuilds every DOF and projects the whole force vector"),
    ("F_DENSE_C", "1: a dense (modal) damping part c_dense is added"),
    ("F_KARNOPP", "1: the bit law is Karnopp's (stick band, hold torque)"),
    ("F_DAMPED", "1: the band damping C is not zero"),
    ("F_TOP", "the top's torsional DOF when a top drive turns the string (−1: constant-speed "
              "table)"),
    ("F_TOP2", "the torsional DOF of the node below the top (the top element's torque is the "
               "string torque)"),
    ("F_RED_LATERAL", "1: the reduced basis has bending rows (not all zero)"),
    ("F_RED_TORSION", "1: the reduced basis has torsional rows"),
    ("F_CONTACT", "1: some node has a borehole wall (dsfem.model.borehole)"),
    ("F_IMBALANCE", "1: some node carries a mass imbalance"),
    ("F_AT_ROWS", "how many band rows (diagonals) follow the flags, iflags[N_IFLAGS:]: those on "
                  "which M0, K or ΩG + C reach a non-bending column (the only ones their products "
                  "need while the lateral state is exactly zero)"),
    ("F_NORM_N", "the DOFs the implicit integrator's error and Newton norms count (RMS over "
                 "2·F_NORM_N values): the model's own n, also in its axial-torsional restriction"),
    ("F_LAW_STATE", "how many values of committed law state the laws keep in the workspace row "
                    "W_LAW_COMMITTED (0: no law carries a history)"),
    ("F_ROCK", "1: the bit law is the regenerative one (dsfem.dynamics.rock_bit: law_params is "
               "its packed array, the rock profile is in the workspace block at WS_ROCK)"),
    ("F_WALL", "1: the held-lateral model's wall friction acts on the axial and torsional DOFs "
               "of the contact nodes (dsfem.laws.wall: sys.wall_props, sys.wall_dofs)"),
    ("F_STATE_KERNELS", "1: the full model's element state terms through the generated "
                        "closed-form axial-bending kernel and a scatter per term "
                        "(assembly.add_state_terms, the reference); 0: one fused loop with the "
                        "axial-bending force by quadrature (assembly.add_state_terms_fused)"),
])
(F_INERTIA, F_AXIAL_BENDING, F_BIT, F_LAW, F_BIT_U, F_BIT_PHI, F_REDUCED, F_DENSE_C, F_KARNOPP,
 F_DAMPED, F_TOP, F_TOP2, F_RED_LATERAL, F_RED_TORSION, F_CONTACT, F_IMBALANCE, F_AT_ROWS,
 F_NORM_N, F_LAW_STATE, F_ROCK, F_WALL, F_STATE_KERNELS) = IFLAGS
IFLAGS.check(globals())
N_IFLAGS = IFLAGS.size
REDUCED_LOCAL, REDUCED_FULL_PROJECTION = 1, 2
#: Dynamics(reduced_rhs=...) -> iflags[F_REDUCED]
REDUCED_RHS = {"local": REDUCED_LOCAL, "full_projection": REDUCED_FULL_PROJECTION}

# -------------------------------------------------------------------------------- fpar layout
FPAR = Layout("fpar", "P_", [
    ("P_OMEGA", "table speed Ω (rad/s), the top drive's set point"),
    ("P_W0", "static weight on bit W0 (N)"),
    ("P_KF", "formation stiffness kf (N/m)"),
    ("P_X0", "depth-of-cut amplitude x0 (m): WOB = W0 + kf x0 sin φ_b"),
    ("P_KP", "top-drive controller's proportional gain (N m s/rad)"),
    ("P_KI", "its integral gain (N m/rad)"),
    ("P_FB", "its torque-feedback gain (rad/(N m s))"),
    ("P_TLIM", "its motor torque limit (N m)"),
    ("P_TAUF", "the time constant of its string-torque low-pass (s)"),
    ("P_GJL", "GJ/l of the top element (N m/rad): the string torque at the top"),
    ("P_RAMP", "the time over which the top drive's set speed ramps from 0 to Ω from t = 0 (s; "
               "0: no ramp, the set speed is Ω throughout)"),
])
(P_OMEGA, P_W0, P_KF, P_X0, P_KP, P_KI, P_FB, P_TLIM, P_TAUF, P_GJL, P_RAMP) = FPAR
FPAR.check(globals())
N_FPAR = FPAR.size

# ------------------------------------------------------------------ mats (band) and vecs layout
MATS = Layout("mats", "M_", [
    ("M_MASS", "the constant mass band M0"),
    ("M_STIFF", "the stiffness band K"),
    ("M_GYRO", "the gyroscopic band G (per unit Ω)"),
    ("M_DAMP", "the damping band C"),
    ("M_RATE", "ΩG + C, the full model's velocity band, summed once (one pass per force)"),
])
(M_MASS, M_STIFF, M_GYRO, M_DAMP, M_RATE) = MATS
MATS.check(globals())
N_MATS = MATS.size
VECS = Layout("vecs", "V_", [
    ("V_STATIC", "gravity − prestress (+ the inclined hole's lateral load), N"),
    ("V_EXT", "the constant external force, N"),
    ("V_ZBIT", "M0⁻¹ e_b, the bit's column of the inverse mass"),
    ("V_BENDING", "1 on the bending DOFs (dsfem.model.assembly.bending_mask)"),
])
(V_STATIC, V_EXT, V_ZBIT, V_BENDING) = VECS
VECS.check(globals())
N_VECS = VECS.size

#: controller states appended to the integrator state with a top drive: ∫ speed error dt (rad)
#: and the low-passed string torque (N m) whose difference from the string torque is fed back
N_CONTROL = 2

# -------------------------------------------------------------------------------- diag layout
DIAG = Layout("diag", "D_", [
    ("D_WOB", "weight on bit (N)"),
    ("D_TOB", "torque on bit (N m)"),
    ("D_BIT_SPEED", "absolute bit speed Ω + φ̇_b (rad/s)"),
    ("D_HOLD", "the Karnopp hold torque (N m)"),
    ("D_MOTOR", "the top drive's motor torque (N m)"),
    ("D_STRING", "the string torque at the top (N m)"),
    ("D_RATES", "the controller states' rates", N_CONTROL),
])
(D_WOB, D_TOB, D_BIT_SPEED, D_HOLD, D_MOTOR, D_STRING, D_RATES) = DIAG
DIAG.check(globals())
#: what the right-hand side reports beside ẏ
N_DIAG = DIAG.size
#: diagnostics() columns: the diag entries before the controller rates
N_DIAGNOSTICS = D_RATES

# ----------------------------------------------------------------------------- stats layout
STATS = Layout("stats", "S_", [
    ("S_STEPS", "accepted steps"),
    ("S_REJECTED", "rejected steps"),
    ("S_NFEV", "right-hand side (force) evaluations; the exponential integrator's bit-law "
               "evaluations"),
    ("S_T", "the t reached (s)"),
    ("S_H", "the step size to continue with (s)"),
    ("S_NEWTON", "Newton iterations (0 for the explicit schemes)"),
    ("S_JACOBIANS", "Newton matrices factorised; the exponential integrator's coefficient sets "
                    "(0 for the explicit schemes)"),
])
(S_STEPS, S_REJECTED, S_NFEV, S_T, S_H, S_NEWTON, S_JACOBIANS) = STATS
STATS.check(globals())
#: where the state reached begins in every integrator's returned stats
STATS_STATE = STATS.size
#: the counters summed over chunks (S_T and S_H are the last chunk's)
S_SUMMED = (S_STEPS, S_REJECTED, S_NFEV, S_NEWTON, S_JACOBIANS)

# ------------------------------------------------------------------------------- status codes
#: Response.status and the integrators' returned status
STATUS_TEXT = {
    "STATUS_OK": "ok",
    "STATUS_MAX_STEPS": "stopped: the maximum number of steps was reached",
    "STATUS_STEP_UNDERFLOW": "stopped: the step size fell below round-off (the problem is too "
                             "stiff for the explicit integrator at this tolerance)",
    "STATUS_NONFINITE": "stopped: the state became non-finite (unstable or diverging response)",
    "STATUS_NEWTON": "stopped: Newton's iteration did not converge at the smallest step",
    "STATUS_INTERRUPTED": "interrupted",
    "STATUS_STEP_FAILED": "stopped: the integration step failed",  # scipy's solve_ivp (−1)
}
STATUS = Layout("status", "STATUS_", list(STATUS_TEXT.items()))
(STATUS_OK, STATUS_MAX_STEPS, STATUS_STEP_UNDERFLOW, STATUS_NONFINITE, STATUS_NEWTON,
 STATUS_INTERRUPTED, STATUS_STEP_FAILED) = STATUS
STATUS.check(globals())
STATUS_TEXT = {code: text for code, text in zip(STATUS, STATUS_TEXT.values())}


class System(NamedTuple):
    """Everything the compiled right-hand side and integrators read (built by build_system)."""

    props: np.ndarray  # (elements, PROP_NAMES) kernel props of each element
    dofmap: np.ndarray  # (elements, DOF_NAMES) free DOF of each element coordinate, −1 if held
    mats: np.ndarray  # (N_MATS, 2p + 1, n) band matrices, rows M_*
    chol: np.ndarray  # (p + 1, n) band Cholesky factor of M0
    vecs: np.ndarray  # (N_VECS, n) vectors, rows V_*
    iflags: np.ndarray  # (N_IFLAGS + iflags[F_AT_ROWS],) int64 switches, DOF indices, F_*
    fpar: np.ndarray  # (N_FPAR,) float parameters, P_*
    law_params: np.ndarray  # the bit law's packed parameters (dsfem.laws.bit.pack_law)
    lam: np.ndarray  # (k,) complex eigenvalues of the reduced basis (empty: full model)
    R: np.ndarray  # (2n, k) its right vectors, rows [velocities; displacements]
    L1: np.ndarray  # (n + 1, k) velocity rows of its left vectors; row n: L1ᵀ(f_static + f_ext)
    c_dense: np.ndarray  # (n, n) the dense (modal) part of the damping, (0, 0) without
    # the borehole (dsfem.model.borehole.Borehole), per node; (0, ...) without a wall
    contact_props: np.ndarray  # (nodes, contact PROP_NAMES) wall geometry and contact law
    contact_dofs: np.ndarray  # (nodes, 3) free DOF of each node's v, w, φ (−1 if held)
    contact_active: np.ndarray  # (nodes,) bool: the node has a wall
    imbalance: np.ndarray  # (nodes,) mε, kg m (dsfem.dynamics.contact.nodal_imbalance)
    # the reduced model's axial-bending force in modal form (axial_bending_quadrature); empty
    # for the full model and a basis without bending rows
    ab_fields: np.ndarray  # (2k, nf): y -> e on the field DOFs (transposed)
    ab_proj: np.ndarray  # (nf, 2k): L1ᵀ on them, [Re; Im]
    ab_local: np.ndarray  # (elements, 12) int64: each coordinate's field index, nf if none
    ab_gauss: np.ndarray  # (5, AB_POINTS): Gauss points on [0, 1], weights, shape factors
    # the held-lateral model's wall (dsfem.laws.wall.HeldWall); (0, ...) without
    wall_props: np.ndarray  # (contact nodes, wall PROP_NAMES) normal force, μs, μk, r, ...
    wall_dofs: np.ndarray  # (contact nodes, 2) free DOF of each node's u, φ (−1 if held)


# ------------------------------------------------------------------------- workspace rows
# ws = workspace(n, p, k): one 2-D array whose rows are ALL the scratch that the right-hand side
# and the integrators' shared stepping code write (System stays read-only). One array, not a
# tuple of them: every compiled function that receives a tuple of arrays pays a reference count
# per member on each call, which costs the reduced right-hand side ~50 %.
WORKSPACE = Layout("ws", "W_", [
    ("W_SCALARS", "single values, one per column: WS_* below"),
    ("W_LAW_TRIAL", "law state written by the right-hand side at trial states (iflags[F_LAW_STATE] "
                    "values)"),
    ("W_LAW_COMMITTED", "law state as of the last accepted step, copied from W_LAW_TRIAL by "
                        "dsfem.dynamics.stepping.commit_step (the laws read it)"),
    ("W_MASS_TMP", "fixed-point iterate of the mass solve"),
    ("W_LOC_E", "one element's e (its first ELEMENT_DOFS entries)"),
    ("W_LOC_ED", "one element's ė"),
    ("W_LOC_MAT", "one element's matrix", ELEMENT_DOFS),
    ("W_LOC_VEC", "one element's force"),
    ("W_HOLD", "M0⁻¹ f of the Karnopp hold torque"),
    ("W_E", "e of the right-hand side (the reduced axial-bending force: its field DOFs)"),
    ("W_ED", "ė of the right-hand side"),
    ("W_F", "the force f (the reduced axial-bending force: on its field DOFs)"),
    ("W_ACC", "the acceleration ë"),
])
(W_SCALARS, W_LAW_TRIAL, W_LAW_COMMITTED, W_MASS_TMP, W_LOC_E, W_LOC_ED, W_LOC_MAT, W_LOC_VEC,
 W_HOLD, W_E, W_ED, W_F, W_ACC) = WORKSPACE
WORKSPACE.check(globals())
#: then, sized by the model: the band of Mc(e) (2p + 1 rows, workspace_mc), the band of
#: M0 + Mc (2p + 1 rows), its Cholesky factor (p + 1 rows) and the reduced model's fixed point
#: (N_MODAL_ROWS rows): see workspace_bands
W_BANDS = WORKSPACE.size
N_MODAL_ROWS = 3
#: the columns of the row W_SCALARS
SCALARS = Layout("ws[W_SCALARS]", "WS_", [
    ("WS_MC_ACTIVE", "1 when the Mc(e) band (workspace_mc) holds non-zero entries: set by the "
                     "right-hand side, so that the next call clears it and the mass solve "
                     "iterates"),
    ("WS_COMMITS", "accepted steps committed since the workspace was made (commit_step)"),
    ("WS_ROCK", "where the regenerative bit's block starts in the flattened workspace (rows "
                "after the model's, dsfem.dynamics.rock_bit: its trial values, then the rock "
                "profile as of the last accepted step); 0: no such block"),
])
(WS_MC_ACTIVE, WS_COMMITS, WS_ROCK) = SCALARS
SCALARS.check(globals())


def workspace(n: int, p: int, k: int = 0, fields: int = 0, law_width: int = 0) -> np.ndarray:
    """Scratch rows (W_* above) for n DOF, half-bandwidth p, k retained modes and a reduced
    axial-bending force on `fields` field DOFs (sys.ab_proj's rows; rows W_E, W_F hold
    fields + 1 values, see axial_bending_quadrature); law_width: the values the regenerative bit's
    block needs (dsfem.dynamics.rock_pack.rock_workspace_width), whole rows after the model's. The Mc(e) band
    starts marked active, so that the first right-hand side clears it."""
    rows = W_BANDS + 2 * (2 * p + 1) + (p + 1) + N_MODAL_ROWS
    width = max(n, ELEMENT_DOFS, k, fields + 1 if fields else 0)
    law_rows = -(-law_width // width)  # whole rows after the model's, read flattened
    ws = np.zeros((rows + law_rows, width))
    ws[W_SCALARS, WS_MC_ACTIVE] = 1.0
    if law_rows:
        ws[W_SCALARS, WS_ROCK] = float(rows * width)
    return ws


@njit(cache=True, inline="always")
def workspace_mc(sys, ws):
    """The band of the inertia-coupling mass Mc(e) in ws (2p + 1 rows, the shape of sys.mats'
    bands), filled by the right-hand side. Inlined: a call that passes the System tuple pays a
    reference count per member."""
    return ws[W_BANDS:W_BANDS + sys.mats.shape[1]]


@njit(cache=True)
def workspace_bands(sys, ws):
    """Views of the rows of ws after the Mc band: (band of M0 + Mc, its Cholesky factor, the
    reduced model's fixed-point rows: f − Mc ë, and the previous ë or the real and imaginary
    parts of q̇ without Mc ë)."""
    mass = W_BANDS + 2 * sys.mats.shape[1]
    modal = mass + sys.chol.shape[0]
    return (ws[W_BANDS + sys.mats.shape[1]:mass], ws[mass:modal], ws[modal], ws[modal + 1],
            ws[modal + 2])


#: Gauss-Legendre points per element of the reduced axial-bending quadrature, the full model's
#: (assembly.AB_GAUSS_POINTS): U_nl's integrand ½EA ũ′s + ⅛EA s², s = v′² + w′², is of degree 8
#: in x (v′, w′ quadratic, ũ′ constant on an element), which 5 points integrate exactly
AB_POINTS = AB_GAUSS_POINTS
#: the element props (PROP_NAMES) and local coordinates (DOF_NAMES) the quadrature reads
AB_L, AB_A, AB_E = (ELEMENT_PROP_NAMES.index(name) for name in ("l", "A", "E"))
(AB_U1, AB_V1, AB_W1, AB_TY1, AB_TZ1, AB_U2, AB_V2, AB_W2, AB_TY2, AB_TZ2) = (
    DOF_NAMES.index(name) for name in ("u1", "v1", "w1", "theta_y1", "theta_z1",
                                       "u2", "v2", "w2", "theta_y2", "theta_z2"))


def axial_bending_quadrature(model, basis):
    """The reduced model's axial-bending coupling on the DOFs it needs (dsfem.dynamics.rhs
    _reduced_axial_bending), exact to round-off against the element kernels.

    U_nl = Σ_el Σ_g c_g [½ ũ′ s_g + ⅛ s_g²] (AB_POINTS Gauss points per element, c_g = l·w_g·EA,
    exact for this polynomial), with v′, w′ from the Hermite shapes of derive/symbolic.py
    (θz = v′, θy = −w′) and ũ′ = (u2 − u1)/l. Only the free u, v, w, θy, θz DOFs on which the
    basis has a displacement row or a left-vector row enter ("field DOFs", 92 of 140 for a
    lateral basis of the paper string: no u, no φ): e there is one product with
    y = [Re q; Im q], the element loop gives ∂U_nl/∂e there, and the projection is one product
    back. Returns (fields (2k, nf): e_field = Σ_j fields[j] y_j; proj (nf, 2k): [Re; Im] of
    L1ᵀ on them; local (elements, 12): each element coordinate's field index, nf if none (a
    slot the kernel holds at zero); gauss (5, AB_POINTS): the points ξ on [0, 1], their
    weights and the shape-derivative factors 6ξ² − 6ξ, 1 − 4ξ + 3ξ², 3ξ² − 2ξ). Empty arrays
    when the basis has no bending rows; the workspace's rows hold nf + 1 (workspace). tests/test_reduction.py checks the result against axial_bending_force."""
    n = model.n_dof
    k = basis.k
    dofmap = model.dofmap
    right_d = basis.right[n:]  # displacement rows: e = 2 (Re R_d Re q − Im R_d Im q)
    to_field = np.hstack([2.0 * right_d.real, -2.0 * right_d.imag])  # n x 2k
    left = basis.left[:n]
    to_modes = np.hstack([left.real, left.imag])  # f -> [Re; Im] of L1ᵀ f
    coords = (AB_U1, AB_V1, AB_W1, AB_TY1, AB_TZ1, AB_U2, AB_V2, AB_W2, AB_TY2, AB_TZ2)
    used = sorted({int(d) for el in dofmap for a, d in enumerate(el) if a in coords and d >= 0})
    keep = [d for d in used if np.any(to_field[d] != 0.0) or np.any(to_modes[d] != 0.0)]
    bending = bending_mask(dofmap, n)
    if not any(bending[d] != 0.0 for d in keep):  # no lateral shape: the force vanishes
        return (np.zeros((2 * k, 0)), np.zeros((0, 2 * k)), np.zeros((0, ELEMENT_DOFS),
                np.int64), np.zeros((5, AB_POINTS)))
    nf = len(keep)
    index = np.full(n, nf, dtype=np.int64)  # slot nf: no field DOF (held at zero)
    index[keep] = np.arange(nf)
    local = np.full(dofmap.shape, nf, dtype=np.int64)
    for el, row in enumerate(dofmap):
        for a in coords:
            if row[a] >= 0:
                local[el, a] = index[row[a]]
    # the full model's table (assembly.axial_bending_force_quadrature): with d/dx of the Hermite
    # shapes, v′ = (6ξ² − 6ξ)/l (v1 − v2) + (1 − 4ξ + 3ξ²) θz1 + (3ξ² − 2ξ) θz2 (w′ with −θy)
    gauss = ab_gauss_table(AB_POINTS)
    return (np.ascontiguousarray(to_field[keep].T), np.ascontiguousarray(to_modes[keep]), local,
            gauss)


def external_force(options, n: int) -> np.ndarray:
    """The options' constant external force on the free DOFs (zeros if none), checked."""
    if options.external_force is None:
        return np.zeros(n)
    fe = np.asarray(options.external_force, dtype=float)
    if fe.shape != (n,) or not np.all(np.isfinite(fe)):
        raise InputError(f"external_force: must be {n} finite values (one per free DOF)")
    return fe


def borehole(model, omega: float) -> Borehole | None:
    """The Borehole a run at table speed omega (rad/s) sees: None for a string without lateral
    DOFs or with no wall, inclination or imbalance (needs_borehole)."""
    return Borehole(model, omega=omega) if model.lateral and needs_borehole(model.config) else None


def build_system(model, options, omega: float, gains=None, basis=None,
                 reduced_rhs: str = "local", hole: Borehole | None = None,
                 wall=None) -> System:
    """The compiled system of `model` with the physics of `options` (a DynamicsOptions) at table
    speed omega (rad/s); gains: the top drive's ControllerGains (dsfem.laws.control.tune) when
    the model has one; basis: the ReducedBasis of a reduced model (None: full model), whose
    right-hand side is reduced_rhs ("local" or "full_projection", see REDUCED_RHS); hole: the
    run's borehole(model, omega) (None: none); wall: the held model's HeldWall
    (dsfem.laws.wall.held_wall; None: none)."""
    cfg = model.config
    n, p = model.n_dof, model.half_bandwidth
    mats = np.zeros((N_MATS, 2 * p + 1, n))
    mats[M_MASS] = model.mass_band
    mats[M_STIFF] = model.stiffness_band
    mats[M_GYRO] = model.band("gyroscopic")
    mats[M_DAMP] = model.damping_band
    mats[M_RATE] = omega * mats[M_GYRO] + mats[M_DAMP]
    chol = np.zeros((p + 1, n))
    if not band_cholesky(model.mass_band, p, chol):
        raise RuntimeError("the mass matrix is not positive definite")
    vecs = np.zeros((N_VECS, n))
    grav, pre = model.static_loads
    vecs[V_STATIC] = grav - pre + model.hook_force  # the hook load: top.feed = "weight" only
    vecs[V_EXT] = external_force(options, n)
    vecs[V_BENDING] = bending_mask(model.dofmap, n)
    bphi, bu = model.bit_torsion_dof, model.bit_axial_dof
    if bphi >= 0:
        z = np.zeros(n)
        z[bphi] = 1.0
        band_cholesky_solve(chol, p, z)
        vecs[V_ZBIT] = z
    law_id, law_params = pack_law(cfg.bit.friction.law, cfg.bit.friction.as_dict())
    rock = getattr(cfg.bit, "rock", None)
    if rock is not None:  # the regenerative bit (dsfem.dynamics.rock_bit) replaces the friction law
        law_params = pack_rock_system(model, rock, omega)
        if bu >= 0:  # the axial hold force's compliance: the bit's entry of M0⁻¹ e_u
            z = np.zeros(n)
            z[bu] = 1.0
            band_cholesky_solve(chol, p, z)
            law_params[RB_Z_AXIAL] = z[bu]
    at_rows = band_rows_reaching((mats[M_MASS], mats[M_STIFF], mats[M_RATE]),
                                 vecs[V_BENDING] == 0.0)
    iflags = np.zeros(N_IFLAGS + at_rows.size, dtype=np.int64)
    iflags[F_AT_ROWS] = at_rows.size
    iflags[N_IFLAGS:] = at_rows
    iflags[F_NORM_N] = n
    iflags[F_INERTIA] = int(options.inertia_coupling)
    iflags[F_AXIAL_BENDING] = int(options.axial_bending)
    iflags[F_BIT] = int(options.bit)
    iflags[F_LAW] = law_id
    iflags[F_KARNOPP] = int(law_id == LAW_KARNOPP and rock is None)
    iflags[F_ROCK] = int(rock is not None)
    iflags[F_BIT_U] = bu
    iflags[F_BIT_PHI] = bphi
    iflags[F_DAMPED] = int(np.any(model.damping_band != 0.0))
    c_dense = np.zeros((0, 0))
    if cfg.damping.modal_ratio > 0:
        iflags[F_DENSE_C] = 1
        c_dense = model.damping - band_to_dense(model.damping_band)  # modal part only
    fpar = np.zeros(N_FPAR)
    fpar[P_OMEGA] = omega
    fpar[P_W0] = cfg.bit.applied_wob
    fpar[P_KF] = cfg.bit.formation_stiffness
    fpar[P_X0] = cfg.bit.depth_of_cut
    iflags[F_TOP] = model.top_torsion_dof
    iflags[F_TOP2] = model.dof(2, "phi")
    if gains is not None:
        fpar[P_KP], fpar[P_KI], fpar[P_FB] = gains.kp, gains.ki, gains.feedback_gain
        fpar[P_TLIM], fpar[P_TAUF] = min(gains.torque_limit, 1e300), gains.filter_time_s
        fpar[P_GJL] = string_torque_coefficient(model)
        fpar[P_RAMP] = options.ramp_s
    lam = np.zeros(0, dtype=np.complex128)
    ab_fields, ab_proj = np.zeros((0, 0)), np.zeros((0, 0))
    ab_local, ab_gauss = np.zeros((0, ELEMENT_DOFS), np.int64), np.zeros((5, AB_POINTS))
    R = np.zeros((0, 0), dtype=np.complex128)
    L1 = np.zeros((0, 0), dtype=np.complex128)
    if basis is not None:
        iflags[F_REDUCED] = REDUCED_RHS[reduced_rhs]
        lam = basis.eigenvalues.astype(np.complex128)
        R = np.ascontiguousarray(basis.right)
        # Lᵀ[Q; 0] = L1ᵀ Q with L1 the velocity rows of L; row n: the constant forces,
        # projected once (used by the local right-hand side)
        L1 = np.zeros((n + 1, basis.k), dtype=np.complex128)
        L1[:n] = basis.left[:n]
        L1[n] = basis.left[:n].T @ (vecs[V_STATIC] + vecs[V_EXT])
        shapes = np.abs(basis.right).max(axis=1)
        shapes = np.maximum(shapes[:n], shapes[n:])
        iflags[F_RED_LATERAL] = int(np.any(shapes[model.dof_family == "lateral"] != 0.0))
        iflags[F_RED_TORSION] = int(np.any(shapes[model.dof_family == "torsional"] != 0.0))
        if iflags[F_RED_LATERAL] and options.axial_bending:
            ab_fields, ab_proj, ab_local, ab_gauss = axial_bending_quadrature(model, basis)
    contact_props = np.zeros((0, len(CONTACT_PROP_NAMES)))
    contact_dofs = np.zeros((0, 3), dtype=np.int64)
    contact_active = np.zeros(0, dtype=np.bool_)
    imbalance = np.zeros(0)
    if hole is not None:
        contact_props, contact_dofs = hole.node_props, hole.node_dofs
        contact_active = hole.active.astype(np.bool_)
        imbalance = nodal_imbalance(model)
        iflags[F_CONTACT] = int(hole.has_wall)
        iflags[F_IMBALANCE] = int(np.any(imbalance != 0.0))
        if hole.has_lateral_load:  # w sin α towards the low side (+v), or the curved well's
            vecs[V_STATIC] += hole.lateral_load
            if basis is not None:
                L1[n] = basis.left[:n].T @ (vecs[V_STATIC] + vecs[V_EXT])
    wall_props = np.zeros((0, len(WALL_PROP_NAMES)))
    wall_dofs = np.zeros((0, 2), dtype=np.int64)
    if wall is not None:
        # the held model's mud drag acts on the absolute speed Ω + φ̇, not on φ̇ alone: the
        # constant −Ω c_t l/2 on each node of every element (the row sums of the viscous band
        # times the rigid rotation), so that a string at standstill (φ̇ = −Ω) feels none
        vecs[V_EXT] += mud_drag_at_speed(model, omega)
        if basis is not None:
            L1[n] = basis.left[:n].T @ (vecs[V_STATIC] + vecs[V_EXT])
    if wall is not None and wall.props.shape[0] > 0:
        wall_props = np.ascontiguousarray(wall.props)
        wall_dofs = np.ascontiguousarray(wall.dofs, dtype=np.int64)
        iflags[F_WALL] = 1
    return System(props=model.mesh.props, dofmap=model.dofmap, mats=mats, chol=chol, vecs=vecs,
                  iflags=iflags, fpar=fpar, law_params=law_params, lam=lam, R=R, L1=L1,
                  c_dense=c_dense, contact_props=contact_props, contact_dofs=contact_dofs,
                  contact_active=contact_active, imbalance=imbalance,
                  ab_fields=ab_fields, ab_proj=ab_proj, ab_local=ab_local, ab_gauss=ab_gauss,
                  wall_props=wall_props, wall_dofs=wall_dofs)


def mud_drag_at_speed(model, omega: float) -> np.ndarray:
    """The torsional mud drag of the string turning rigidly at omega (rad/s) on the free DOFs
    (N m): −Ω c_t l/2 on both torsional DOFs of each element (c_t = damping.mud_torsional)."""
    names = ELEMENT_PROP_NAMES
    props = model.mesh.props
    half = 0.5 * props[:, names.index("c_torsional")] * props[:, names.index("l")]
    out = np.zeros(model.n_dof)
    phi1, phi2 = DOF_NAMES.index("phi1"), DOF_NAMES.index("phi2")
    for el in range(props.shape[0]):
        for a in (phi1, phi2):
            d = model.dofmap[el, a]
            if d >= 0:
                out[d] -= omega * half[el]
    return out


def axial_torsional_bandwidth(bands, at: np.ndarray) -> int:
    """Half-bandwidth of the block of the DOFs `at` (bool per DOF) in their own order, or −1 if
    a band couples them to the others. The bound is what the band storage can hold between two
    of them (the DOFs of `at` within p of each other), so it covers the bit's and the top
    drive's entries and the LU's fill-in too."""
    n = at.size
    p = (bands[0].shape[0] - 1) // 2
    cols = np.arange(n)
    for ab in bands:
        for r in range(2 * p + 1):
            rows = cols + r - p  # ab[r, j] = A[j + r − p, j]
            ok = (rows >= 0) & (rows < n)
            mixed = ok & (at[np.clip(rows, 0, n - 1)] != at)
            if np.any(ab[r][mixed] != 0.0):
                return -1
    if not np.any(at):
        return -1
    count = np.cumsum(at)  # count[i]: DOFs of `at` up to and including i
    j = np.flatnonzero(at)
    return int(np.max(count[np.minimum(j + p, n - 1)] - count[j]))


def _compact(ab: np.ndarray, at: np.ndarray, pc: int) -> np.ndarray:
    """The block of band ab on the DOFs `at` (indices, in order) as a band of half-width pc."""
    nc = at.size
    p = (ab.shape[0] - 1) // 2
    out = np.zeros((2 * pc + 1, nc))
    for r in range(2 * pc + 1):
        jc = np.arange(nc)
        ic = jc + r - pc
        ok = (ic >= 0) & (ic < nc)
        i, j = at[np.clip(ic, 0, nc - 1)], at[jc]
        ok &= np.abs(i - j) <= p
        out[r, ok] = ab[np.clip(p + i - j, 0, 2 * p)[ok], j[ok]]
    return out


class Restriction(NamedTuple):
    """A model's equations on some of its DOFs (axial_torsional_restriction)."""

    system: System  # the equations on those DOFs, renumbered
    dofs: np.ndarray  # the whole model's DOFs it keeps, in order
    ws: np.ndarray  # its workspace


def axial_torsional_restriction(sys: System) -> Restriction | None:
    """The full model's equations on its axial-torsional DOFs alone (those that are no element's
    bending coordinate, in order), or None where they are not exact for a state on the axis.

    A state whose lateral values are zero stays exactly on the axis when nothing lateral acts:
    the linear bands do not couple the two sets (axial_torsional_bandwidth >= 0), no mass
    imbalance (its tangent couples φ to v, w), the constant forces have no lateral entry, no
    dense (modal) damping links them, and the inertia-coupling, axial-bending and wall forces all
    vanish without bending (they are at least linear in the lateral state). The lateral rows of
    every residual the implicit integrator forms are then exact zeros, and so are its lateral
    updates: integrating this restriction gives the same steps (the norms count the whole
    model's F_NORM_N DOFs), at the cost of n/3 DOFs with a band of that half-width (4 for these
    elements) instead of p. Its DOF indices (bit, top drive) are renumbered; it carries no
    elements (nothing bends)."""
    f = sys.iflags
    if f[F_REDUCED] != 0 or f[F_IMBALANCE] != 0:
        return None
    lateral = sys.vecs[V_BENDING] != 0.0
    pc = axial_torsional_bandwidth((sys.mats[M_MASS], sys.mats[M_STIFF], sys.mats[M_RATE]),
                                   ~lateral)
    if pc < 0 or np.any((sys.vecs[V_STATIC] + sys.vecs[V_EXT])[lateral] != 0.0):
        return None
    at = np.flatnonzero(~lateral)
    if f[F_DENSE_C] != 0 and np.any(sys.c_dense[np.ix_(at, np.flatnonzero(lateral))] != 0.0):
        return None
    nc = at.size
    index = np.full(sys.vecs.shape[1], -1, dtype=np.int64)
    index[at] = np.arange(nc)
    mats = np.stack([_compact(ab, at, pc) for ab in sys.mats])
    chol = np.zeros((pc + 1, nc))
    if not band_cholesky(mats[M_MASS], pc, chol):
        raise RuntimeError("the axial-torsional block of the mass matrix is not positive definite")
    rows = band_rows_reaching((mats[M_MASS], mats[M_STIFF], mats[M_RATE]), np.ones(nc, bool))
    iflags = np.zeros(N_IFLAGS + rows.size, dtype=np.int64)
    iflags[:N_IFLAGS] = f[:N_IFLAGS]
    iflags[N_IFLAGS:] = rows
    iflags[F_AT_ROWS] = rows.size
    iflags[F_CONTACT] = 0  # a wall touches off the axis only
    for flag in (F_BIT_U, F_BIT_PHI, F_TOP, F_TOP2):
        if f[flag] >= 0:
            iflags[flag] = index[f[flag]]
    vecs = sys.vecs[:, at].copy()
    c_dense = sys.c_dense[np.ix_(at, at)].copy() if f[F_DENSE_C] != 0 else sys.c_dense
    # the held wall acts on axial and torsional DOFs only: renumbered (held stays −1)
    wall_dofs = np.where(sys.wall_dofs >= 0, index[np.maximum(sys.wall_dofs, 0)], -1)
    restricted = sys._replace(props=sys.props[:0], dofmap=sys.dofmap[:0], mats=mats, chol=chol,
                              vecs=vecs, iflags=iflags, c_dense=c_dense,
                              contact_props=sys.contact_props[:0],
                              contact_dofs=sys.contact_dofs[:0],
                              contact_active=sys.contact_active[:0],
                              imbalance=sys.imbalance[:0],
                              wall_dofs=np.ascontiguousarray(wall_dofs, dtype=np.int64))
    law_width = rock_workspace_width(sys.law_params) if f[F_ROCK] != 0 else 0
    return Restriction(restricted, at, workspace(nc, pc, law_width=law_width))


def needs_borehole(config) -> bool:
    """The config has a wall, an inclined hole (lateral gravity), a curved well (a survey or
    hole intervals) or a mass imbalance."""
    return (config.has_wall or config.wellbore.inclination_deg > 0
            or bool(config.wellbore.stations) or bool(config.wellbore.intervals)
            or any(s.imbalance != 0.0 for s in config.sections))
