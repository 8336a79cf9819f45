"""Implicit integrator of the full second-order equations: generalized-α with banded Newton.

Scheme: generalized-α of Chung & Hulbert (1993) in the form of Arnold & Brüls (2007), which
enforces the equations of motion at t_{n+1} (so the nonlinear forces need no α-shifted
evaluation) and carries a pseudo-acceleration a:

    (1 − αm) a_{n+1} + αm a_n = (1 − αf) ë_{n+1} + αf ë_n
    e_{n+1} = e_n + h ė_n + h² (½ − β) a_n + h² β a_{n+1}
    ė_{n+1} = ė_n + h (1 − γ) a_n + h γ a_{n+1}
    αm = (2ρ∞ − 1)/(ρ∞ + 1), αf = ρ∞/(ρ∞ + 1), γ = ½ − αm + αf, β = ¼ (γ + ½)²

Second-order accurate, unconditionally stable for linear problems, with spectral radius ρ∞ as
ωh → ∞ (ρ∞ = 1: no numerical dissipation, the trapezoidal rule; ρ∞ = 0: asymptotic
annihilation). Modes the step resolves (ωh ≪ 1) keep their energy to O((ωh)²) per period.

Unknown per step: ë_{n+1}. Residual r = (M0 + Mc(e)) ë − f(t, e, ė) with f from
dynamics.physical_forces (the same forces as DOPRI5). Newton matrix (band, not symmetric):

    S = M0 + Mc(e) + hγc·C_t + h²βc·K_t,   c = (1 − αf)/(1 − αm)
    C_t = ΩG + C + dTOB/dω at the bit + kp at the top drive
    K_t = K + ∂²U_nl/∂e² (generated axial-bending tangent) + ∂WOB/∂φ_b, ∂TOB/∂φ_b at the bit
          + the torque-feedback term of the top drive

The inertia-coupling terms enter exactly: the generated tangent −∂f_c/∂ė (derive/ →
coupling_force_tangent_rate; ∂f_c/∂e ≡ 0, checked in the derivation) and ∂(Mc(e) ë)/∂e as the
columns Mc(unit θy) ë (Mc is linear in θy). Modified Newton, stated: S omits the dense modal damping part (C_dense), the
controller states' dependence (they follow the trapezoidal rule inside the iteration), and the
speed-dependence of the Karnopp hold torque outside the held branch. The
iteration is checked: it must contract to the Newton tolerance within MAX_NEWTON iterations or
the step is rejected and halved. A run that starts on the axis with nothing lateral acting (a
vertical string in stick-slip) never leaves it: its lateral residual rows, updates and states are
exact zeros, and the driver integrates the axial-torsional restriction alone
(system.axial_torsional_restriction: n/3 DOFs, the Newton matrix a band of half-width 4 instead
of 11), whose norms count the whole model's DOFs (iflags[F_NORM_N]), so its steps and states
are the whole model's to the bit (tested). The
factorisation is a band LU without pivoting (S is M0 plus
positive semidefinite symmetric terms plus a skew gyroscopic part and the small bit terms, so its
pivots stay positive; a non-positive or non-finite pivot rejects the step).

Newton while the string bends (smooth forces: no Karnopp law or regenerative bit; no top-drive
controller, whose states take the rates of the last iterate evaluated): the predictor
extrapolates ë linearly from the last two steps, ë_{n+1} ≈ ë_n + (h/h_old)(ë_n − ë_{n−1}), and
the iteration may stop after one update d when the contraction θ of the last iteration measured
(carried from step to step and grown each step, CONTRACTION_GROWTH) says the next update would
already be below the tolerance: θ/(1 − θ)·|d| ≤ NEWTON_TOL (Hairer & Wanner, RADAU5's rule). On
the lateral transient θ ≈ 5e-7 and the first update ≈ 4 (in units of the error tolerance), so
the iterate stopped at is ~2e-6 of the tolerance from the converged one, where two updates were
made before; force evaluations per step 2.05 -> 1.15, and the run's error against a tight
reference (DOPRI5 at rtol 1e-12) the same to three digits. Otherwise (no bending: the
axial-torsional stick-slip runs; Karnopp, the regenerative bit or a top drive) the predictor is
ë_n and every step iterates to |d| ≤ NEWTON_TOL, as before (results unchanged to the bit).

Newton on the wall: the wall's contact law is C¹ in the penetration (its quadratic onset) and
smooth in the sliding speed (tanh), so a contact run takes the same Newton (contact_newton = 1,
the default), and also stops a later iteration when θ/(1 − θ)·|d| ≤ NEWTON_TOL with θ measured
in that step. On the 8× mesh of examples/bha_whirl.toml over 8 s: Newton iterations per step
2.90 -> 1.64, the same steps, the answer unchanged beyond a tenth of what a tenfold tighter
tolerance moves it (docs/theory/integrators.md, "A string on the wall"). contact_newton = 0
iterates every step of a contact run from ë_n to |d| ≤ NEWTON_TOL (the reference).

Karnopp stick: while the bit is inside the stick band and friction holds it (|hold| ≤ μs WOB),
TOB is the hold torque of physical_forces, which makes the bit's acceleration zero; Newton's
bit row is then replaced by ∂r_b/∂ë_b = 1/z_b (z = M0⁻¹ e_b), which is the exact derivative of
the residual restricted to that branch, so the iteration does not chatter between branches.

Error estimate (per step, weighted RMS with rtol, atol as DOPRI5): displacement
h²|β − 1/6|·|ë_{n+1} − ë_n| (Zienkiewicz & Xie 1991), velocity h³/12·|ë⁗| from the second
difference of ë over the last two steps. The step-size controller is dsfem.dynamics.stepping's,
err^(−1/3) within [0.2, 2], the step kept while the factor is within [1, 1.2].

Chunks: the call takes max_steps and an aux array (AUX: pseudo-acceleration, last ë difference,
last step) that it updates, and returns the last t and step size, so a caller can continue a run
from the last row exactly where it stopped.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dsfem.model.assembly import (
    ELEMENT_DOFS,
    _scatter_matrix,
    any_bending,
    band_matvec2_sub,
    band_matvec_add,
    band_matvec_add_rows,
    gather,
    has_bending,
)
from dsfem.laws.bit import karnopp_holds, torque_on_bit, weight_on_bit
from dsfem.dynamics.contact import add_imbalance_tangent
from dsfem.model.borehole import add_contact_tangent
from dsfem.laws.wall import add_wall_tangent
from dsfem.dynamics.rhs import _mass_solve, physical_forces
from dsfem.dynamics.rock_bit import add_rock_tangent
from dsfem.dynamics.layout import Layout
from dsfem.dynamics.stepping import (
    NONFINITE_SHRINK,
    accepted_factor,
    commit_step,
    cut_at_end,
    initial_step,
    next_step,
    pack_stats,
    reaches,
    rejected_factor,
    step_limit,
)
from dsfem.dynamics.system import (
    D_HOLD,
    D_MOTOR,
    D_RATES,
    F_AT_ROWS,
    F_AXIAL_BENDING,
    F_BIT,
    F_BIT_PHI,
    F_BIT_U,
    F_CONTACT,
    F_IMBALANCE,
    F_INERTIA,
    F_KARNOPP,
    F_LAW,
    F_NORM_N,
    F_ROCK,
    F_TOP,
    F_TOP2,
    F_WALL,
    M_MASS,
    M_RATE,
    M_STIFF,
    N_CONTROL,
    N_DIAG,
    N_IFLAGS,
    P_FB,
    P_GJL,
    P_KF,
    P_KP,
    P_OMEGA,
    P_TLIM,
    P_W0,
    P_X0,
    F_LAW_STATE,
    STATS_STATE,
    STATUS_NEWTON,
    STATUS_OK,
    V_BENDING,
    V_ZBIT,
    W_SCALARS,
    WS_MC_ACTIVE,
    workspace_mc,
)
from dsfem.generated import (
    DOF_NAMES,
    axial_bending_tangent,
    coupling_force_tangent_rate,
    mass_coupling,
)

#: default spectral radius at ωh → ∞
RHO_INF = 0.8
MAX_NEWTON = 8
#: iterations allowed with a Newton matrix kept from an earlier step before it is refreshed
MAX_NEWTON_REUSED = 4
#: Newton stops when the update of (e, ė) is below this fraction of the error tolerance
NEWTON_TOL = 1e-3
#: while the string bends (and the forces are smooth): the contraction estimate θ carried from
#: step to step grows as θ ← θ^CONTRACTION_GROWTH at each step (RADAU5's rule, which uses 0.8),
#: so that steps that stop after one iteration on a stale θ soon measure it again (module
#: docstring; on the lateral transient 0.8 / 0.9 / 0.95 gave 1.30 / 1.15 / 1.08 force
#: evaluations per step, with the same error against a tight reference)
CONTRACTION_GROWTH = 0.9
#: floor of the carried θ (a second update of exactly zero)
CONTRACTION_FLOOR = 1e-16
#: local indices of θy at both nodes: the only coordinates the coupling mass Mc(e) depends on
#: (linearly), so ∂(Mc(e) ë)/∂e has these two columns only (derive/symbolic.py)
_THETA_Y_LOCAL = (DOF_NAMES.index("theta_y1"), DOF_NAMES.index("theta_y2"))
ORDER = 2
#: the step-size controller (dsfem.dynamics.stepping): err^(−1/3) within [0.2, 2] (β = 0: the
#: previous error is not used)
ALPHA, BETA = 1.0 / 3.0, 0.0
FAC_MIN, FAC_MAX = 0.2, 2.0
REJECT_EXPONENT = 1.0 / 3.0
#: the step is kept (and with it the factorised Newton matrix) while the controller's factor is
#: within [1, KEEP_FACTOR_BELOW]
KEEP_FACTOR_BELOW = 1.2
#: a step cut at a chunk's end leaves the next chunk the cut step's successor, not the step
#: wanted before the cut (dsfem.dynamics.stepping.next_step; docs/theory/integrators.md)
KEEP_STEP_BEFORE_CUT = False

#: the history that generalized_alpha carries between chunks (its aux array): these scalars,
#: then the AUX_VECTORS, n values each (aux_vector)
AUX = Layout("aux (generalized-α)", "GA_", [
    ("GA_VALID", "1 when aux holds a valid history (0: start from a = ë0)"),
    ("GA_H_OLD", "the last accepted step (s)"),
    ("GA_RATE_DIFF", "the controller states' last rate difference", N_CONTROL),
])
(GA_VALID, GA_H_OLD, GA_RATE_DIFF) = AUX
AUX.check(globals())
#: the per-DOF blocks after AUX: the pseudo-acceleration a, the last difference of ë
AUX_VECTORS = ("pseudo_acceleration", "acceleration_difference")
GA_PSEUDO_ACC, GA_ACC_DIFF = range(len(AUX_VECTORS))
#: where the per-DOF blocks begin
GA_VECTORS = AUX.size


def aux_size(n: int) -> int:
    """Size of generalized_alpha's aux for n DOF: AUX, then AUX_VECTORS of n values each."""
    return AUX.size + len(AUX_VECTORS) * n


@njit(cache=True)
def aux_vector(aux, n, block):
    """The n values of the aux block (GA_PSEUDO_ACC or GA_ACC_DIFF) after the AUX scalars."""
    start = GA_VECTORS + block * n
    return aux[start:start + n]


@njit(cache=True)
def parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """(αm, αf, γ, β) of generalized-α for spectral radius ρ∞ at infinity."""
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (gamma + 0.5) ** 2
    return am, af, gamma, beta


@njit(cache=True)
def band_lu(ab, p, lu):
    """LU (Doolittle, no pivoting) of a general band matrix given as ab[p + i − j, j] = A[i, j],
    written column-wise into lu[j, p + i − j] (the band storage transposed: column j of L is
    lu[j, p + 1:], of U lu[j, :p + 1], each contiguous). The elimination runs column by column
    (for each pivot k: scale column k of L, then update each column j of the band right of it
    with one contiguous axpy), which performs the row-wise Doolittle's operations exactly, in
    another order: the same factor, bit for bit. Returns False on a non-positive or non-finite
    pivot."""
    n = ab.shape[1]
    w = 2 * p + 1
    for j in range(n):
        for c in range(w):  # lu[j, c] = A[j + c − p, j] = ab[c, j]
            i = j + c - p
            lu[j, c] = ab[c, j] if 0 <= i < n else 0.0
    for k in range(n):
        piv = lu[k, p]
        if not (piv > 0.0) or not np.isfinite(piv):
            return False
        m = min(p, n - 1 - k)
        col = lu[k, p + 1:p + 1 + m]  # A[k + 1 .. k + m, k] -> the multipliers l
        for c in range(m):
            col[c] = col[c] / piv
        for j in range(k + 1, k + 1 + m):
            ukj = lu[j, p + k - j]  # A[k, j]
            if ukj == 0.0:
                continue
            dst = lu[j, p + k + 1 - j:p + k + 1 - j + m]  # A[k + 1 .. k + m, j]
            for c in range(m):
                dst[c] -= col[c] * ukj
    return True


@njit(cache=True)
def band_lu_solve(lu, p, b):
    """Solve A x = b in place with the column-wise factor of band_lu: both substitutions as
    column updates (short contiguous axpys, which vectorise, where the row form is a chain of
    dependent dot products). The forward pass subtracts in the row form's order, the backward
    one in the reverse order (round-off)."""
    n = b.shape[0]
    for k in range(n):
        m = min(p, n - 1 - k)
        bk = b[k]
        if bk == 0.0:
            continue
        col = lu[k, p + 1:p + 1 + m]
        seg = b[k + 1:k + 1 + m]
        for c in range(m):
            seg[c] -= col[c] * bk
    for j in range(n - 1, -1, -1):
        bj = b[j] / lu[j, p]
        b[j] = bj
        if bj == 0.0:  # e.g. the lateral rows of an axial-torsional run
            continue
        m = min(p, j)
        col = lu[j, p - m:p]
        seg = b[j - m:j]
        for c in range(m):
            seg[c] -= col[c] * bj


@njit(cache=True)
def _add_band(dst, src, scale):
    for r in range(dst.shape[0]):
        for j in range(dst.shape[1]):
            dst[r, j] += scale * src[r, j]


@njit(cache=True)
def _linear_band(m, k, c, ck, cg, S):
    """S = M + ck·K + cg·C (bands of one shape), one pass."""
    for r in range(S.shape[0]):
        mr, kr, cr, sr = m[r], k[r], c[r], S[r]
        for j in range(S.shape[1]):
            sr[j] = mr[j] + ck * kr[j] + cg * cr[j]


@njit(cache=True)
def _add_entry(ab, p, i, j, value):
    if i >= 0 and j >= 0 and abs(i - j) <= p:
        ab[p + i - j, j] += value


@njit(cache=True)
def element_scratch():
    """newton_matrix's per-element scratch: (loc, loc_ed, loc_a, unit, buf, buf2)."""
    d = ELEMENT_DOFS
    return (np.empty(d), np.empty(d), np.empty(d), np.empty(d), np.empty((d, d)),
            np.empty((d, d)))


@njit(cache=True)
def newton_matrix(t, e, ed, acc, sys, cg, ck, S, loc, buf, hold, motor, loc_ed, loc_a, unit,
                  buf2, mc, mc_active):
    """S = M0 + Mc + cg·C_t + ck·K_t (band) at the state (e, ė) and acceleration acc (the
    iterate ë, for ∂(Mc(e) ë)/∂e); Mc must be current in the workspace's Mc band
    (physical_forces fills it; `mc`, its ws flag `mc_active`), hold and motor are the hold and motor torques of
    that call (diag[D_HOLD], diag[D_MOTOR]).
    Returns 1 if the bit is stuck and held by Karnopp friction
    (its row is then replaced, see the module docstring), else 0."""
    props, dofmap, mats, iflags, fpar = sys.props, sys.dofmap, sys.mats, sys.iflags, sys.fpar
    n = e.shape[0]
    p = (mats.shape[1] - 1) // 2
    omega = fpar[P_OMEGA]
    _linear_band(mats[M_MASS], mats[M_STIFF], mats[M_RATE], ck, cg, S)  # M_RATE = ΩG + C
    if mc_active:
        _add_band(S, mc, 1.0)
    # the state-dependent blocks vanish without bending (one scan instead of their loops)
    bending = any_bending(sys.vecs[V_BENDING], e, ed)
    inertia = iflags[F_INERTIA] != 0
    axial = iflags[F_AXIAL_BENDING] != 0
    if (inertia or axial) and bending:
        # one element loop and one scatter for both couplings (a scatter into the band costs
        # about as much as a generated tangent): buf = ck ∂(Mc(e) ë)/∂e − cg ∂f_c/∂ė + ck K_nl
        for el in range(props.shape[0]):
            dofs = dofmap[el]
            gather(e, dofs, loc)
            gather(ed, dofs, loc_ed)
            bends_e = has_bending(loc)
            do_inertia = inertia and (bends_e or has_bending(loc_ed))
            do_axial = axial and bends_e
            if not (do_inertia or do_axial):
                continue
            if do_inertia:
                # inertia coupling: r = (M0 + Mc(e)) ë − f_c(ė) − ...; the generated −∂f_c/∂ė
                # (∂f_c/∂e ≡ 0, derive/symbolic.py) and ∂(Mc(e) ë)/∂e from Mc linear in θy
                # (columns θy1, θy2: Mc(unit) ë)
                coupling_force_tangent_rate(props[el], loc, loc_ed, buf)
                for a in range(ELEMENT_DOFS):
                    for b in range(ELEMENT_DOFS):
                        buf[a, b] *= -cg
                gather(acc, dofs, loc_a)
                for k in _THETA_Y_LOCAL:
                    for a in range(ELEMENT_DOFS):
                        unit[a] = 0.0
                    unit[k] = 1.0
                    mass_coupling(props[el], unit, buf2)
                    for a in range(ELEMENT_DOFS):
                        s = 0.0
                        for b in range(ELEMENT_DOFS):
                            s += buf2[a, b] * loc_a[b]
                        buf[a, k] += ck * s
            else:
                for a in range(ELEMENT_DOFS):
                    for b in range(ELEMENT_DOFS):
                        buf[a, b] = 0.0
            if do_axial:
                axial_bending_tangent(props[el], loc, buf2)
                for a in range(ELEMENT_DOFS):
                    for b in range(ELEMENT_DOFS):
                        buf[a, b] += ck * buf2[a, b]
            _scatter_matrix(buf, dofs, p, S)
    if iflags[F_CONTACT] != 0 and bending:  # off the axis only (as the forces)
        add_contact_tangent(sys.contact_props, sys.contact_dofs, sys.contact_active, e, ed, ck,
                            cg, S, p)
    if iflags[F_IMBALANCE] != 0:
        add_imbalance_tangent(sys.imbalance, sys.contact_dofs, omega, t, e, ed, ck, cg, S, p)
    if iflags[F_WALL] != 0:  # the held model's wall friction: its rate tangent (derive/wall.py)
        add_wall_tangent(sys.wall_props, sys.wall_dofs, ed, cg, S, p)
    top = iflags[F_TOP]
    if top >= 0:
        kp = fpar[P_KP]
        # T_motor = sat(kp ε + ki z), ε = −φ̇_top − g (GJ/l (φ_top − φ_2) − T_lp); a saturated
        # motor torque does not depend on the state
        if abs(motor) < fpar[P_TLIM]:
            _add_entry(S, p, top, top, cg * kp)
            g = fpar[P_FB] * fpar[P_GJL]
            if g != 0.0:
                _add_entry(S, p, top, top, ck * kp * g)
                _add_entry(S, p, top, iflags[F_TOP2], -ck * kp * g)
    held = 0
    bu, bphi = iflags[F_BIT_U], iflags[F_BIT_PHI]
    if iflags[F_BIT] != 0 and bphi >= 0 and iflags[F_ROCK] == 0:  # (rock: add_rock_tangent)
        phi_abs = omega * t + e[bphi]
        wob = weight_on_bit(fpar[P_W0], fpar[P_KF], fpar[P_X0], phi_abs)
        dwob = fpar[P_KF] * fpar[P_X0] * np.cos(phi_abs)
        speed = omega + ed[bphi]
        law = iflags[F_LAW]
        if bu >= 0:
            _add_entry(S, p, bu, bphi, ck * dwob)
        law_params = sys.law_params
        if iflags[F_KARNOPP] != 0 and karnopp_holds(law_params, wob, speed, hold):
            held = 1
        else:
            # slipping, or a stuck Karnopp bit breaking away (TOB = μs WOB sign(hold), slope 0):
            # the law's own speed slope and its WOB derivative (central difference)
            tob, slope = torque_on_bit(law, law_params, wob, speed, hold)
            dw = 1e-6 * max(abs(wob), 1.0)
            tp, _ = torque_on_bit(law, law_params, wob + dw, speed, hold)
            tm, _ = torque_on_bit(law, law_params, wob - dw, speed, hold)
            _add_entry(S, p, bphi, bphi, cg * slope + ck * (tp - tm) / (2.0 * dw) * dwob)
        if held:
            for j in range(max(0, bphi - p), min(n, bphi + p + 1)):
                S[p + bphi - j, j] = 0.0
            S[p, bphi] = 1.0 / sys.vecs[V_ZBIT, bphi]
    return held


@njit(cache=True)
def _alpha_state(accn, acc, a, e, ed, h, am, af, gamma, beta, an, en, edn):
    """The scheme's a, e, ė at t_{n+1} from the iterate ë_{n+1} = accn (module docstring)."""
    c1 = 1.0 / (1.0 - am)
    cd = h * h * (0.5 - beta)
    cb = h * h * beta
    cv = h * (1.0 - gamma)
    cw = h * gamma
    for i in range(accn.shape[0]):
        ai = a[i]
        ani = ((1.0 - af) * accn[i] + af * acc[i] - am * ai) * c1
        an[i] = ani
        en[i] = e[i] + h * ed[i] + (cd * ai + cb * ani)
        edn[i] = ed[i] + (cv * ai + cw * ani)


# The two reductions below are compiled with reassociation allowed (fastmath "reassoc" only: no
# assumption about NaN or infinity), so that their weighted sums vectorise: round-off only.
@njit(cache=True, fastmath={"reassoc"})
def _newton_update(d, accn, en, edn, ck, cg, atol, rtol):
    """accn += d; returns (Σ of the squared weighted updates of e and ė, d all finite)."""
    dn = 0.0
    finite = True
    for i in range(d.shape[0]):
        di = d[i]
        finite &= np.isfinite(di)  # no early exit: a non-finite update rejects the iterate
        accn[i] += di
        sq = ck * di / (atol + rtol * abs(en[i]))
        sv = cg * di / (atol + rtol * abs(edn[i]))
        dn += sq * sq + sv * sv
    return dn, finite


@njit(cache=True, fastmath={"reassoc"})
def _error_sum(accn, acc, dacc_old, e, en, ed, edn, h, h_old, c_disp, atol, rtol):
    """Σ of the squared weighted error estimates of e and ė (module docstring)."""
    err = 0.0
    ce = h * h * c_disp
    if h_old > 0.0:
        ih = 1.0 / h
        iho = 1.0 / h_old
        cv = h * h * h / 12.0 * 2.0 / (h + h_old)
        for i in range(accn.shape[0]):
            da = accn[i] - acc[i]
            ee = ce * da / (atol + rtol * max(abs(e[i]), abs(en[i])))
            ev = cv * (da * ih - dacc_old[i] * iho) / (atol + rtol * max(abs(ed[i]), abs(edn[i])))
            err += ee * ee + ev * ev
    else:
        for i in range(accn.shape[0]):
            ee = ce * (accn[i] - acc[i]) / (atol + rtol * max(abs(e[i]), abs(en[i])))
            err += ee * ee
    return err


@njit(cache=True)
def generalized_alpha(sys, y0, t_out, rtol, atol, h0, max_step, max_steps, ws, rho_inf, aux,
                      contact_newton=1):
    """Integrate the full model from t_out[0]; y = [e; ė; controller states].

    contact_newton: 1 (the default) runs a string on the wall with the Newton of the smooth
    forces (extrapolated predictor, the stop on the measured contraction; module docstring,
    "Newton on the wall"); 0: every step of a contact run iterates from ë_n to |d| ≤ NEWTON_TOL
    (the reference it is tested against).

    Returns (Y, stats, status) like dynamics.dopri5: stats = [steps, rejected, force
    evaluations, last t reached, last step size, Newton iterations, Newton matrices, then the
    state reached (from STATS_STATE)]. Status STATUS_NEWTON: Newton failed at the smallest step,
    else as dopri5. Rows computed before a failure are kept, the rest NaN.
    aux (aux_size(n)) carries the scheme's history between chunks and is updated in place.
    """
    mats, iflags = sys.mats, sys.iflags
    n = mats.shape[2]
    nn = iflags[F_NORM_N]  # the DOFs the norms count (system.axial_torsional_restriction)
    p = (mats.shape[1] - 1) // 2
    m = y0.shape[0]
    nc = m - 2 * n
    am, af, gamma, beta = parameters(rho_inf)
    cfac = (1.0 - af) / (1.0 - am)
    c_disp = abs(beta - 1.0 / 6.0)
    n_out = t_out.shape[0]
    Y = np.full((n_out, m), np.nan)
    diag = np.zeros(N_DIAG)
    e = y0[:n].copy()
    ed = y0[n:2 * n].copy()
    cs = y0[2 * n:].copy()
    acc = np.zeros(n)
    a = np.zeros(n)
    dacc_old = np.zeros(n)
    en = np.empty(n)
    edn = np.empty(n)
    csn = np.empty(max(nc, 1))
    accn = np.empty(n)
    an = np.empty(n)
    f = np.empty(n)
    r = np.empty(n)
    crate = np.zeros(max(nc, 1))
    crate_n = np.zeros(max(nc, 1))
    drate_old = np.zeros(max(nc, 1))
    S = np.empty((2 * p + 1, n))
    lu = np.empty((n, 2 * p + 1))
    at_rows = iflags[N_IFLAGS:N_IFLAGS + iflags[F_AT_ROWS]]
    jac_h = 0.0  # step the factor lu was made for (0: none)
    theta = 0.0  # carried contraction estimate of the Newton iteration (0: none yet)
    # the extrapolated predictor and the one-iteration stop need smooth forces (not the
    # Karnopp stick band, whose branches switch within a step; the wall's law is C¹ and takes
    # them unless contact_newton = 0) and no controller states (their trapezoidal rule takes
    # the rates of the last iterate evaluated) (the regenerative bit's stick, lift-off and
    # piecewise-linear profile switch branches too)
    rock = iflags[F_ROCK] != 0 and iflags[F_BIT] != 0
    smooth = iflags[F_KARNOPP] == 0 and nc == 0 and not rock and (
        iflags[F_CONTACT] == 0 or contact_newton != 0)
    # on the wall, also stop a later iteration on its measured contraction (RADAU5's rule)
    wall = smooth and iflags[F_CONTACT] != 0
    mask = sys.vecs[V_BENDING]
    refresh = True
    # a fresh Newton matrix every step: the Karnopp and regenerative bits, and the held wall,
    # whose friction tangent changes by orders of magnitude across its stick
    karnopp = iflags[F_KARNOPP] != 0 or rock or iflags[F_WALL] != 0
    # the held wall: a Newton matrix at every iterate (full Newton). Its friction's slope falls
    # from μs N / v_reg stuck to ~μk N / v sliding within an iteration's change of speed, so the
    # modified iteration (one matrix per step) contracts slowly (4.3 iterations per step on the
    # off-bottom start-up, against FULL-NEWTON below); its band is narrow (no bending DOFs)
    full_newton = iflags[F_WALL] != 0
    loc, loc_ed, loc_a, unit, buf, buf2 = element_scratch()
    t = t_out[0]
    t_end = t_out[-1]
    Y[0] = y0
    # ë0 from the equations of motion
    physical_forces(t, e, ed, cs, sys, f, ws, diag)
    _mass_solve(sys, f, acc, ws)
    for i in range(nc):
        crate[i] = diag[D_RATES + i]
    nfev = 1
    aux_a = aux_vector(aux, n, GA_PSEUDO_ACC)
    aux_dacc = aux_vector(aux, n, GA_ACC_DIFF)
    if aux[GA_VALID] != 0.0:
        for i in range(n):
            a[i] = aux_a[i]
            dacc_old[i] = aux_dacc[i]
        for i in range(nc):
            drate_old[i] = aux[GA_RATE_DIFF + i]
        h_old = aux[GA_H_OLD]
    else:
        for i in range(n):
            a[i] = acc[i]
        h_old = 0.0
    # the explicit heuristic (as dopri5) on (ė, ë), then the error test adapts it
    h = h0 if h0 > 0.0 else initial_step(ed, acc, rtol, atol, max_step, t_end - t, nn)
    steps = 0
    rejected = 0
    n_newton = 0
    n_jac = 0
    law_state = iflags[F_LAW_STATE]
    mc = workspace_mc(sys, ws)
    k_out = 1
    status = STATUS_OK
    while k_out < n_out:
        status = step_limit(steps, max_steps, h, t)
        if status != STATUS_OK:
            break
        h, h_wanted = cut_at_end(t, h, t_end)
        if h != jac_h or karnopp:
            refresh = True
        t_new = t + h
        cg = h * gamma * cfac
        ck = h * h * beta * cfac
        # predictor: ë_{n+1} = ë_n, or while the string bends its linear extrapolation from the
        # last step (module docstring: "Newton while the string bends")
        bends = smooth and any_bending(mask, e, ed)
        if bends and h_old > 0.0:
            ratio = h / h_old
            for i in range(n):
                accn[i] = acc[i] + ratio * dacc_old[i]
        else:
            for i in range(n):
                accn[i] = acc[i]
        if theta > 0.0:
            theta = max(theta, CONTRACTION_FLOOR) ** CONTRACTION_GROWTH
        dn_prev = 0.0
        converged = False
        fresh = refresh
        for it in range(MAX_NEWTON if fresh else MAX_NEWTON_REUSED):
            _alpha_state(accn, acc, a, e, ed, h, am, af, gamma, beta, an, en, edn)
            for i in range(nc):
                # controller states: trapezoidal rule on the rates of the current iterate
                csn[i] = cs[i] + 0.5 * h * (crate[i] + crate_n[i]) if it > 0 else cs[i] + h * crate[i]
            physical_forces(t_new, en, edn, csn[:nc], sys, f, ws, diag)
            nfev += 1
            for i in range(nc):
                crate_n[i] = diag[D_RATES + i]
            for i in range(n):  # −r = f − (M0 + Mc) ë, the right-hand side of the update
                r[i] = f[i]
            mc_on = ws[W_SCALARS, WS_MC_ACTIVE] != 0.0
            if mc_on and wall:  # (M0 + Mc) ë in one pass over the two bands
                band_matvec2_sub(mats[M_MASS], accn, mc, accn, r)
            else:
                if any_bending(sys.vecs[V_BENDING], accn, accn):
                    band_matvec_add(mats[M_MASS], accn, -1.0, r)
                else:  # ë without bending: only the diagonals that reach the other DOFs
                    band_matvec_add_rows(mats[M_MASS], accn, -1.0, r, at_rows)
                if mc_on:
                    band_matvec_add(mc, accn, -1.0, r)
            if (it == 0 and refresh) or full_newton:
                newton_matrix(t_new, en, edn, accn, sys, cg, ck, S, loc, buf, diag[D_HOLD],
                              diag[D_MOTOR],
                              loc_ed, loc_a, unit, buf2, mc, ws[W_SCALARS, WS_MC_ACTIVE] != 0.0)
                if rock:  # the law's tangents at this iterate (dynamics.rock_bit)
                    add_rock_tangent(S, p, ck, sys, ws)
                n_jac += 1
                refresh = False
                jac_h = h
                if not band_lu(S, p, lu):
                    jac_h = 0.0
                    break
            band_lu_solve(lu, p, r)
            n_newton += 1
            dn, finite = _newton_update(r, accn, en, edn, ck, cg, atol, rtol)
            if not finite:
                break
            dn = np.sqrt(dn / (2 * nn))
            if bends and it > 0:
                theta = dn / dn_prev  # the iteration's contraction, measured
            dn_prev = dn
            if dn <= NEWTON_TOL:
                converged = True
                break
            if bends and it == 0 and 0.0 < theta < 1.0 and theta / (1.0 - theta) * dn <= NEWTON_TOL:
                # the next update would be ~θ·dn: below the Newton tolerance already
                converged = True
                break
            if wall and bends and it > 0 and theta < 1.0 and theta / (1.0 - theta) * dn <= NEWTON_TOL:
                converged = True
                break
        if not converged and not fresh:
            refresh = True  # retry the step with a new Newton matrix
            continue
        if not converged:
            rejected += 1
            if h < 1e-10 * max(1.0, abs(t)):
                status = STATUS_NEWTON
                break
            h *= NONFINITE_SHRINK
            continue
        # final state from the converged ë_{n+1}
        _alpha_state(accn, acc, a, e, ed, h, am, af, gamma, beta, an, en, edn)
        for i in range(nc):
            csn[i] = cs[i] + 0.5 * h * (crate[i] + crate_n[i])
        err = _error_sum(accn, acc, dacc_old, e, en, ed, edn, h, h_old, c_disp, atol, rtol)
        for i in range(nc):  # controller states: trapezoidal rule, error h³/12 times rate''
            dr = crate_n[i] - crate[i]
            if h_old > 0.0:
                d2 = (dr / h - drate_old[i] / h_old) * 2.0 / (h + h_old)
                ec = h * h * h / 12.0 * d2 / (atol + rtol * max(abs(cs[i]), abs(csn[i])))
                err += ec * ec
        err = np.sqrt(err / (2 * nn + nc))
        if not np.isfinite(err):
            rejected += 1
            h *= NONFINITE_SHRINK
            continue
        if err > 1.0:
            rejected += 1
            h *= rejected_factor(err, REJECT_EXPONENT, FAC_MIN)
            continue
        # accepted (the step's last force evaluation was at its last Newton iterate)
        commit_step(ws, law_state)
        # cubic Hermite output for e (slopes ė) and for ė (slopes ë); linear for cs
        while k_out < n_out and reaches(t_out[k_out], t_new):
            s = (t_out[k_out] - t) / h
            h00 = (1.0 + 2.0 * s) * (1.0 - s) ** 2
            h10 = s * (1.0 - s) ** 2
            h01 = s * s * (3.0 - 2.0 * s)
            h11 = s * s * (s - 1.0)
            for i in range(n):
                Y[k_out, i] = h00 * e[i] + h10 * h * ed[i] + h01 * en[i] + h11 * h * edn[i]
                Y[k_out, n + i] = h00 * ed[i] + h10 * h * acc[i] + h01 * edn[i] + h11 * h * accn[i]
            for i in range(nc):
                Y[k_out, 2 * n + i] = (1.0 - s) * cs[i] + s * csn[i]
            k_out += 1
        for i in range(n):
            dacc_old[i] = accn[i] - acc[i]
            e[i] = en[i]
            ed[i] = edn[i]
            acc[i] = accn[i]
            a[i] = an[i]
        for i in range(nc):
            drate_old[i] = crate_n[i] - crate[i]
            cs[i] = csn[i]
            crate[i] = crate_n[i]
        h_old = h
        t = t_new
        steps += 1
        fac = accepted_factor(err, 1.0, ALPHA, BETA, FAC_MIN, FAC_MAX)
        if fac < 1.0 or fac > KEEP_FACTOR_BELOW:  # keep the factorised step unless it pays
            h = next_step(h, fac, h_wanted, max_step, KEEP_STEP_BEFORE_CUT)
    for i in range(n):
        aux_a[i] = a[i]
        aux_dacc[i] = dacc_old[i]
    for i in range(nc):
        aux[GA_RATE_DIFF + i] = drate_old[i]
    aux[GA_H_OLD] = h_old
    aux[GA_VALID] = 1.0 if steps > 0 else aux[GA_VALID]
    # the state reached follows the counters, so a chunk stopped by its step budget mid-interval
    # can continue from it (dsfem.dynamics.integrate)
    stats = pack_stats(m, steps, rejected, nfev, t, h, n_newton, n_jac)
    for i in range(n):
        stats[STATS_STATE + i] = e[i]
        stats[STATS_STATE + n + i] = ed[i]
    for i in range(nc):
        stats[STATS_STATE + 2 * n + i] = cs[i]
    return Y, stats, status
