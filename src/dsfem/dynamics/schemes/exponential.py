"""Exponential integrator of the reduced stick-slip model (docs/theory/integrators.md).

When the reduced basis has no bending rows (or no lateral coupling is on), the model of
_reduced_local (dsfem.dynamics.rhs) is linear and diagonal plus a nonlinearity that reads two
scalars and acts through two fixed vectors:

    q̇ = Λ q + c + u·WOB + v·TOB,    u = −L1[bu], v = −L1[bphi], c = L1[n]
    WOB = W0 + kf x0 sin(Ω t + φ_b),  TOB = law(WOB, Ω + φ̇_b),  φ_b = 2 Re(r_d q), φ̇_b = 2 Re(r_v q)

The linear part is integrated exactly, mode by mode (e^{λh} and the φ-functions
φ_p(z) = Σ_j z^j/(j+p)!), with g(t) = u·WOB(t) + v·TOB(t) replaced by a polynomial in time, so
the step follows the smoothness of the two bit forces, not the modal frequencies.

Scheme (an exponential Adams-Moulton method of order 3, implicit in the bit forces): on
[t_n, t_n + h], g is the quadratic through g_{n−1}, g_n and the unknown g_{n+1}:
g(σ) = g_n + (σ/h)(g_{n+1} − g_n) + ½ g''·σ(σ − h), g'' the second divided difference. Exactly
integrated:

    q_{n+1} = e^{λh} q_n + hφ1 (c + g_n) + hφ2 (g_{n+1} − g_n) + ψ g'',   ψ = −½h³(φ2 − 2φ3)

(φ_p at λh, per mode). Without the ψ term it is the exponential trapezoid (first-order hold,
order 2; order=2 selects it, and the first step of a run always is). φ_b and φ̇_b at t_{n+1} are
affine in the two unknowns (WOB_{n+1}, TOB_{n+1}) with coefficients fixed by the step size, so each
step solves a 2 × 2 nonlinear system by Newton (bit law slopes of dsfem.laws.bit); the stiff
friction feedback (dTOB/dω of ~10⁴ N m s/rad through the bit's modal compliance) is then implicit.

Error estimate: ψ g'' (the quadratic term itself, i.e. the local error of the order-2 scheme,
a conservative estimate for the order-3 one that advances), in the weighted RMS norm of DOPRI5 on
y = [Re q; Im q]; the controller of dsfem.dynamics.stepping, err^(−1/3) within [0.2, 2].

Step sizes are quantised so that the e^{λh}, φ-coefficients are computed once per size, not per
step (the cost of a step is then O(k) complex multiply-adds and the scalar Newton): with Δ the
current output interval, a step is Δ/2^j (j ≤ JMIN, aligned so that it lands on the output) or,
on uniformly spaced outputs, m·Δ (m ≤ MMAX), with the outputs it passes computed exactly from
the same polynomial g (the dense output is exact for the interpolated forces; its coefficients are
those of the steps m = 1, 2, ...).

Karnopp law (stick band ±b, static μs): stick is decided in the discrete equation. A bit that is
in the band at t_n (|ω_n| ≤ b) takes the TOB that keeps ω_{n+1} = ω_n (the discrete hold torque,
solved with WOB_{n+1}); if |hold| > μs·WOB it gets ±μs·WOB (breakaway, the clamp of the
continuous law). A sliding bit takes the Stribeck torque of its direction; if the solution would
end inside the band or reverse, the bit sticks: TOB makes ω_{n+1} = 0 (clamped the same way).
The continuous model (DOPRI5) holds the bit where it enters the band instead of at zero: a
difference below the band (1e-3 rad/s by default).

Chunks: the call takes max_steps and an aux array (AUX, aux_size) that carries the history (the
last two bit forces, the last step, the stick state) between calls. Its steps land on the
output times by construction, so a chunk's end cuts no step.
"""

from __future__ import annotations

import cmath
import math

import numpy as np
from numba import njit

from dsfem.laws.bit import (
    KARNOPP_BAND,
    KARNOPP_MU_S,
    karnopp_sliding,
    torque_on_bit,
    torque_on_bit_wob_slope,
)
from dsfem.dynamics.layout import Layout
from dsfem.dynamics.rhs import rhs
from dsfem.dynamics.stepping import (
    NONFINITE_SHRINK,
    accepted_factor,
    commit_step,
    error_scale,
    initial_step,
    nonfinite_stop,
    pack_stats,
    rejected_factor,
)
from dsfem.dynamics.system import (
    D_TOB,
    D_WOB,
    F_AXIAL_BENDING,
    F_BIT,
    F_BIT_PHI,
    F_BIT_U,
    F_INERTIA,
    F_KARNOPP,
    F_LAW,
    F_LAW_STATE,
    F_RED_LATERAL,
    F_RED_TORSION,
    F_REDUCED,
    F_TOP,
    N_DIAG,
    P_KF,
    P_OMEGA,
    P_W0,
    P_X0,
    REDUCED_LOCAL,
    STATS_STATE,
    STATUS_MAX_STEPS,
    STATUS_NEWTON,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_STEP_UNDERFLOW,
)

#: longest step: MMAX output intervals (uniform outputs only)
MMAX = 32
#: shortest step: the output interval / 2^JMIN
JMIN = 30
N_SLOTS = MMAX + JMIN
MAX_NEWTON = 30
ORDER = 3
#: the step-size controller (dsfem.dynamics.stepping): err^(−1/3) within [0.2, 2]
ALPHA, BETA = 1.0 / 3.0, 0.0
FAC_MIN, FAC_MAX = 0.2, 2.0
REJECT_EXPONENT = 1.0 / 3.0
#: the history that exponential carries between chunks (its aux array)
AUX = Layout("aux (exponential)", "X_", [
    ("X_VALID", "1 when aux holds a run's history (0: a new run)"),
    ("X_WOB", "WOB at the last step, WOB_n (N)"),
    ("X_TOB", "TOB at the last step, TOB_n (N m)"),
    ("X_WOB_PREV", "WOB_{n−1} (N)"),
    ("X_TOB_PREV", "TOB_{n−1} (N m)"),
    ("X_H_PREV", "the last step h_{n−1} (s; 0: no history, the next step is a trapezoid)"),
    ("X_STUCK", "1 while the Karnopp bit is stuck"),
    ("X_DELTA", "the output interval the cached coefficients are for (s; −1: none)"),
])
(X_VALID, X_WOB, X_TOB, X_WOB_PREV, X_TOB_PREV, X_H_PREV, X_STUCK, X_DELTA) = AUX
AUX.check(globals())


def aux_size() -> int:
    """The size of exponential's aux (AUX)."""
    return AUX.size


def coefficient_cache(k: int):
    """(coef, ro, valid): the per-step-size coefficients of k modes (C_* rows, readouts, which
    slots are filled), kept by the caller for a whole run so that a run in chunks computes each
    set once, as a run in one call does."""
    return (np.zeros((N_SLOTS, N_COEF, k), dtype=np.complex128), np.zeros((N_SLOTS, N_READOUTS)),
            np.zeros(N_SLOTS, dtype=np.bool_))


def applies(sys) -> bool:
    """True when the system is a reduced model that the exponential integrator integrates
    exactly as _reduced_local defines it: the local right-hand side, no top drive, and no lateral
    coupling that the basis could feel (no bending rows, or the couplings off)."""
    f = sys.iflags
    if f[F_REDUCED] != REDUCED_LOCAL or f[F_TOP] >= 0:
        return False
    inertia = f[F_INERTIA] != 0 and f[F_RED_TORSION] != 0
    return not (f[F_RED_LATERAL] != 0 and (inertia or f[F_AXIAL_BENDING] != 0))


@njit(cache=True)
def phi_functions(z):
    """(e^z, φ1(z), φ2(z), φ3(z)) for complex z: series for |z| < 1 (no cancellation),
    else the closed forms φ1 = (e^z − 1)/z, φ2 = (φ1 − 1)/z, φ3 = (φ2 − ½)/z."""
    if abs(z) < 1.0:
        # φ3 = Σ_{j≥0} z^j/(j+3)!, then φ_p = 1/p! + z φ_{p+1}
        p3 = 0.0 + 0.0j
        fact = 2.0
        for j in range(3, 24):
            fact *= j  # j!
        for j in range(23, 2, -1):  # Horner from z^20/23! down to 1/3!
            p3 = p3 * z + 1.0 / fact
            fact /= j
        p2 = 0.5 + z * p3
        p1 = 1.0 + z * p2
        ez = 1.0 + z * p1
        return ez, p1, p2, p3
    ez = cmath.exp(z)
    p1 = (ez - 1.0) / z
    p2 = (p1 - 1.0) / z
    p3 = (p2 - 0.5) / z
    return ez, p1, p2, p3


#: per-slot vectors (coef[slot, C_*, :], per mode)
COEF = Layout("coef (exponential)", "C_", [
    ("C_E", "e^{λh}"),
    ("C_B", "hφ1·c"),
    ("C_CU", "(hφ1 − hφ2)·u, the weight of WOB_n"),
    ("C_CV", "(hφ1 − hφ2)·v, the weight of TOB_n"),
    ("C_DU", "ψ·u, of WOB''"),
    ("C_DV", "ψ·v, of TOB''"),
    ("C_FU", "hφ2·u, of WOB_{n+1}"),
    ("C_FV", "hφ2·v, of TOB_{n+1}"),
    ("C_P1U", "hφ1·u (the dense output inside a longer step)"),
    ("C_P1V", "hφ1·v"),
    ("C_P3U", "hφ3·u"),
    ("C_P3V", "hφ3·v"),
])
(C_E, C_B, C_CU, C_CV, C_DU, C_DV, C_FU, C_FV, C_P1U, C_P1V, C_P3U, C_P3V) = COEF
COEF.check(globals())
N_COEF = COEF.size
#: per-slot readouts (ro[slot, R_*]): 2 Re of r·(coefficient) for the bit's angle r_d and speed
#: r_v, which make φ_b and φ̇_b at the step's end affine in (WOB_{n+1}, TOB_{n+1})
READOUTS = Layout("ro (exponential)", "R_", [
    ("R_DU", "2 Re r_d·(hφ2 u)"),
    ("R_DV", "2 Re r_d·(hφ2 v)"),
    ("R_VU", "2 Re r_v·(hφ2 u)"),
    ("R_VV", "2 Re r_v·(hφ2 v)"),
    ("R_PSI_DU", "2 Re r_d·(ψ u)"),
    ("R_PSI_DV", "2 Re r_d·(ψ v)"),
    ("R_PSI_VU", "2 Re r_v·(ψ u)"),
    ("R_PSI_VV", "2 Re r_v·(ψ v)"),
])
(R_DU, R_DV, R_VU, R_VV, R_PSI_DU, R_PSI_DV, R_PSI_VU, R_PSI_VV) = READOUTS
READOUTS.check(globals())
N_READOUTS = READOUTS.size


@njit(cache=True)
def _fill_slot(lam, h, coef, slot, rd, rv, u, v, c, ro):
    """Coefficients of a step h in coef[slot] (C_* above; ψ = −½h²(hφ2 − 2hφ3)) and the
    readouts ro[slot] = 2 Re of r_d·(hφ2 u), r_d·(hφ2 v), r_v·(hφ2 u), r_v·(hφ2 v), then the
    same four of ψ."""
    k = lam.shape[0]
    for i in range(N_READOUTS):
        ro[slot, i] = 0.0
    for j in range(k):
        ez, p1, p2, p3 = phi_functions(lam[j] * h)
        p1, p2, p3 = h * p1, h * p2, h * p3
        psi = -0.5 * h * h * (p2 - 2.0 * p3)
        coef[slot, C_E, j] = ez
        coef[slot, C_B, j] = p1 * c[j]
        coef[slot, C_CU, j] = (p1 - p2) * u[j]
        coef[slot, C_CV, j] = (p1 - p2) * v[j]
        coef[slot, C_DU, j] = psi * u[j]
        coef[slot, C_DV, j] = psi * v[j]
        coef[slot, C_FU, j] = p2 * u[j]
        coef[slot, C_FV, j] = p2 * v[j]
        coef[slot, C_P1U, j] = p1 * u[j]
        coef[slot, C_P1V, j] = p1 * v[j]
        coef[slot, C_P3U, j] = p3 * u[j]
        coef[slot, C_P3V, j] = p3 * v[j]
        ro[slot, R_DU] += 2.0 * (rd[j] * p2 * u[j]).real
        ro[slot, R_DV] += 2.0 * (rd[j] * p2 * v[j]).real
        ro[slot, R_VU] += 2.0 * (rv[j] * p2 * u[j]).real
        ro[slot, R_VV] += 2.0 * (rv[j] * p2 * v[j]).real
        ro[slot, R_PSI_DU] += 2.0 * (rd[j] * psi * u[j]).real
        ro[slot, R_PSI_DV] += 2.0 * (rd[j] * psi * v[j]).real
        ro[slot, R_PSI_VU] += 2.0 * (rv[j] * psi * u[j]).real
        ro[slot, R_PSI_VV] += 2.0 * (rv[j] * psi * v[j]).real


@njit(cache=True)
def _readout(r, q):
    """2 Re(r·q)."""
    s = 0.0
    for j in range(q.shape[0]):
        s += (r[j] * q[j]).real
    return 2.0 * s


@njit(cache=True)
def _law_tob(law, params, karnopp, sgn, w, omega):
    """TOB, dTOB/dω, dTOB/dWOB of the sliding law; for Karnopp the Stribeck branch of direction
    sgn (extended past the band, so that Newton sees one smooth branch)."""
    if karnopp:
        return karnopp_sliding(params, w, sgn, omega)
    tob, slope = torque_on_bit(law, params, w, omega, 0.0)
    return tob, slope, torque_on_bit_wob_slope(law, params, w, omega)


@njit(cache=True)
def _solve_bit(mode, target, law, params, karnopp, sgn, w, tau, t1, omega, w0, kx, bd, bv,
               adu, adv, avu, avv, iters):
    """Newton on (WOB, TOB) at the step's end. φ_b = bd + adu·WOB + adv·TOB and
    φ̇_b = bv + avu·WOB + avv·TOB. mode 0: TOB from the sliding law (direction sgn for Karnopp);
    1: TOB such that Ω + φ̇_b = target (the discrete hold); 2: TOB = sgn·μs·max(WOB, 0) (the
    clamp). Returns (WOB, TOB, converged, law evaluations); iters[0] += Newton iterations."""
    mu_s = params[KARNOPP_MU_S] if karnopp else 0.0
    evals = 0
    for it in range(MAX_NEWTON):
        iters[0] += 1
        th = omega * t1 + bd + adu * w + adv * tau
        s, c = math.sin(th), math.cos(th)
        f1 = w - (w0 + kx * s)
        j11 = 1.0 - kx * c * adu
        j12 = -kx * c * adv
        if mode == 0:
            om = omega + bv + avu * w + avv * tau
            tb, t_om, t_w = _law_tob(law, params, karnopp, sgn, w, om)
            evals += 1
            f2 = tau - tb
            j21 = -(t_w + t_om * avu)
            j22 = 1.0 - t_om * avv
        elif mode == 1:
            f2 = omega + bv + avu * w + avv * tau - target
            j21 = avu
            j22 = avv
        else:
            on = 1.0 if w > 0.0 else 0.0
            f2 = tau - sgn * mu_s * max(w, 0.0)
            j21 = -sgn * mu_s * on
            j22 = 1.0
        det = j11 * j22 - j12 * j21
        if det == 0.0 or not np.isfinite(det):
            return w, tau, False, evals
        dw = (f1 * j22 - f2 * j12) / det
        dt = (j11 * f2 - j21 * f1) / det
        w -= dw
        tau -= dt
        if not (np.isfinite(w) and np.isfinite(tau)):
            return w, tau, False, evals
        # quadratic convergence: what is left after an update of 1e-9 relative is ~1e-18
        if (abs(dw) <= 1e-9 * (abs(w) + abs(w0) + 1.0)
                and abs(dt) <= 1e-9 * (abs(tau) + 1e-2 * abs(w) + 1.0)):
            return w, tau, True, evals
    return w, tau, False, evals


@njit(cache=True)
def exponential(sys, y0, t_out, rtol, atol, h0, max_step, max_steps, ws, aux, coef, ro, valid,
                order, level):
    """Integrate the reduced model (applies(sys) must hold) from t_out[0] and write y at every
    t_out into the returned array.

    order: 3 (exponential Adams-Moulton, default) or 2 (exponential trapezoid). level: −1 for
    adaptive steps, else the fixed step Δ/2^level (Δ the output interval; tests of the order).
    Returns (Y, stats, status) as dopri5 (the STATS layout: S_NFEV counts bit-law evaluations,
    S_JACOBIANS coefficient sets); aux (AUX) carries the history between chunks (set
    aux[X_VALID] = 0 for a new run), and (coef, ro, valid) of coefficient_cache the coefficient
    sets computed so far.
    """
    iflags, fpar, lam, R, L1 = sys.iflags, sys.fpar, sys.lam, sys.R, sys.L1
    n = sys.mats.shape[2]
    k = lam.shape[0]
    m2 = 2 * k
    n_out = t_out.shape[0]
    Y = np.full((n_out, m2), np.nan)
    Y[0] = y0
    omega, w_const, kx = fpar[P_OMEGA], fpar[P_W0], fpar[P_KF] * fpar[P_X0]
    bu, bphi = iflags[F_BIT_U], iflags[F_BIT_PHI]
    has_bit = iflags[F_BIT] != 0
    torsion = has_bit and bphi >= 0
    karnopp = iflags[F_KARNOPP] != 0
    law = iflags[F_LAW]
    params = sys.law_params
    band = params[KARNOPP_BAND] if karnopp else 0.0
    # the fixed vectors
    c = np.empty(k, dtype=np.complex128)
    u = np.zeros(k, dtype=np.complex128)
    v = np.zeros(k, dtype=np.complex128)
    rd = np.zeros(k, dtype=np.complex128)
    rv = np.zeros(k, dtype=np.complex128)
    for j in range(k):
        c[j] = L1[n, j]
        if bu >= 0:
            u[j] = -L1[bu, j]
        if bphi >= 0:
            v[j] = -L1[bphi, j]
            rd[j] = R[n + bphi, j]
            rv[j] = R[bphi, j]
    q = np.empty(k, dtype=np.complex128)
    for j in range(k):
        q[j] = y0[j] + 1j * y0[k + j]
    qp = np.empty(k, dtype=np.complex128)
    q1 = np.empty(k, dtype=np.complex128)
    iters = np.zeros(1, dtype=np.int64)
    t = t_out[0]
    nfev = 0
    diag = np.zeros(N_DIAG)
    ydot = np.empty(m2)
    ytmp = np.empty(m2)
    law_state = iflags[F_LAW_STATE]
    if aux[X_VALID] == 0.0:  # a new run: the bit forces of the initial state (the continuous law)
        rhs(t, y0, sys, ydot, ws, diag)
        nfev += 1
        aux[X_WOB], aux[X_TOB] = diag[D_WOB], (diag[D_TOB] if torsion else 0.0)
        aux[X_WOB_PREV], aux[X_TOB_PREV], aux[X_H_PREV] = 0.0, 0.0, 0.0
        sp = omega + _readout(rv, q)
        aux[X_STUCK] = 1.0 if (karnopp and abs(sp) <= band) else 0.0
        aux[X_DELTA] = -1.0  # no coefficients yet
        valid[:] = False
        aux[X_VALID] = 1.0
        if h0 <= 0.0:
            h0 = initial_step(y0, ydot, rtol, atol, max_step, t_out[-1] - t)
    w0, tau0, wm, taum, hp = aux[X_WOB], aux[X_TOB], aux[X_WOB_PREV], aux[X_TOB_PREV], aux[X_H_PREV]
    stuck = aux[X_STUCK] != 0.0
    slot_delta = aux[X_DELTA]
    h_des = h0 if h0 > 0.0 else 1e-6
    steps = 0
    rejected = 0
    jac = 0
    status = STATUS_OK
    kk = 1  # the next output
    pos = np.int64(0)  # position in the current output interval, in units of Δ/2^JMIN
    full = np.int64(1) << JMIN
    while kk < n_out:
        if steps >= max_steps:
            status = STATUS_MAX_STEPS
            break
        t_a = t_out[kk - 1]
        delta = t_out[kk] - t_a
        # outputs from linspace differ in Δ by round-off: the same coefficients (a step set by
        # them differs from the interval by ~1e-12 relative at most, far below any tolerance)
        if abs(delta - slot_delta) > 1e-9 * delta:
            valid[:] = False
            slot_delta = delta
        h_des = min(h_des, max_step)
        # the step: m intervals (m >= 1, from an output) or Δ/2^j (aligned)
        mult = 0
        jl = 0
        if level >= 0:
            if level == 0:
                mult = 1
            else:
                jl = level
        elif pos == 0 and h_des >= delta:
            mult = 1
            while (mult < MMAX and kk - 1 + mult + 1 < n_out and (mult + 1) * delta <= h_des
                   and abs(t_out[kk + mult] - t_out[kk + mult - 1] - delta) <= 1e-9 * delta):
                mult += 1
        else:
            jl = 1
            while jl < JMIN and delta / (np.int64(1) << jl) > h_des:
                jl += 1
            while jl <= JMIN and pos % (np.int64(1) << (JMIN - jl)) != 0:
                jl += 1
        if mult > 0:
            slot = mult - 1
            h = mult * delta
            t1 = t_out[kk - 1 + mult]
        else:
            if jl > JMIN or delta / (np.int64(1) << jl) < 1e-14 * max(1.0, abs(t_a)):
                status = STATUS_STEP_UNDERFLOW
                break
            slot = MMAX + jl - 1
            h = delta / (np.int64(1) << jl)
            t1 = t_a + (pos + (np.int64(1) << (JMIN - jl))) * (delta / full)
        if not valid[slot]:
            _fill_slot(lam, h, coef, slot, rd, rv, u, v, c, ro)
            valid[slot] = True
            jac += 1
        # the quadratic's divided-difference weights: g'' = c1 g1 + c0 g0 + cm gm
        quad = order >= 3 and hp > 0.0
        c1 = 2.0 / (h * (h + hp)) if hp > 0.0 else 0.0
        c0 = -2.0 / (h * hp) if hp > 0.0 else 0.0
        cm = 2.0 / (hp * (h + hp)) if hp > 0.0 else 0.0
        # the known part of q_{n+1}
        wk = c0 * w0 + cm * wm  # g'' without g1
        tk = c0 * tau0 + cm * taum
        qw = wk if quad else 0.0  # the known part of the quadratic term, in the order-3 scheme
        qt = tk if quad else 0.0
        bd = 0.0
        bv = 0.0
        cf = coef[slot]
        for j in range(k):
            x = (cf[C_E, j] * q[j] + cf[C_B, j] + cf[C_CU, j] * w0 + cf[C_CV, j] * tau0
                 + cf[C_DU, j] * qw + cf[C_DV, j] * qt)
            qp[j] = x
            bd += rd[j].real * x.real - rd[j].imag * x.imag
            bv += rv[j].real * x.real - rv[j].imag * x.imag
        bd *= 2.0
        bv *= 2.0
        cq = c1 if quad else 0.0
        adu = ro[slot, R_DU] + cq * ro[slot, R_PSI_DU]
        adv = ro[slot, R_DV] + cq * ro[slot, R_PSI_DV]
        avu = ro[slot, R_VU] + cq * ro[slot, R_PSI_VU]
        avv = ro[slot, R_VV] + cq * ro[slot, R_PSI_VV]
        # the bit forces at t1
        ok = True
        stuck1 = False
        if not has_bit:
            w1, tau1 = w_const, 0.0
        elif not torsion:
            w1 = w_const + kx * math.sin(omega * t1)
            tau1 = 0.0
        else:
            # first guess: the last values, extrapolated
            w1, tau1 = w0, tau0
            if hp > 0.0:
                w1 += (w0 - wm) * h / hp
                tau1 += (tau0 - taum) * h / hp
            if not karnopp:
                w1, tau1, ok, ev = _solve_bit(0, 0.0, law, params, False, 1.0, w1, tau1, t1,
                                              omega, w_const, kx, bd, bv, adu, adv, avu, avv,
                                              iters)
                nfev += ev
            else:
                speed0 = omega + _readout(rv, q)
                done = False
                if not stuck:
                    sgn = 1.0 if speed0 > 0.0 else -1.0
                    w1, tau1, ok, ev = _solve_bit(0, 0.0, law, params, True, sgn, w1, tau1, t1,
                                                  omega, w_const, kx, bd, bv, adu, adv, avu, avv,
                                                  iters)
                    nfev += ev
                    om1 = omega + bv + avu * w1 + avv * tau1
                    if ok and sgn * om1 > band:
                        done = True
                    target = 0.0
                else:
                    target = speed0
                if not done:
                    w1, tau1, ok, ev = _solve_bit(1, target, law, params, True, 1.0, w0, tau0,
                                                  t1, omega, w_const, kx, bd, bv, adu, adv, avu,
                                                  avv, iters)
                    if ok and abs(tau1) <= params[KARNOPP_MU_S] * max(w1, 0.0):
                        stuck1 = True
                    elif ok:
                        sgn = 1.0 if tau1 > 0.0 else -1.0
                        w1, tau1, ok, ev = _solve_bit(2, 0.0, law, params, True, sgn, w1, tau1,
                                                      t1, omega, w_const, kx, bd, bv, adu, adv,
                                                      avu, avv, iters)
                        om1 = omega + bv + avu * w1 + avv * tau1
                        stuck1 = abs(om1) <= band
        if not ok:
            rejected += 1
            h_des = 0.25 * h
            if level >= 0:
                status = STATUS_NEWTON
                break
            continue
        # the state at t1 and the error estimate ψ g''
        w2 = c1 * w1 + wk  # g'' (zero without history)
        t2 = c1 * tau1 + tk
        err = 0.0
        finite = True
        cw, ct = w1 - w0, tau1 - tau0  # the first step's estimate: half the first-order term
        if hp > 0.0:
            cw, ct = w2, t2
        for j in range(k):
            fu, fv = cf[C_FU, j], cf[C_FV, j]
            du, dv = cf[C_DU, j], cf[C_DV, j]
            x = qp[j] + (fu + cq * du) * w1 + (fv + cq * dv) * tau1
            q1[j] = x
            if hp > 0.0:
                ej = du * cw + dv * ct
            else:
                ej = 0.5 * (fu * cw + fv * ct)
            sr = error_scale(atol, rtol, q[j].real, x.real)
            si = error_scale(atol, rtol, q[j].imag, x.imag)
            err += (ej.real / sr) ** 2 + (ej.imag / si) ** 2
            if not (np.isfinite(x.real) and np.isfinite(x.imag)):
                finite = False
        err = math.sqrt(err / m2)
        if not finite or not np.isfinite(err):
            if nonfinite_stop(h) or level >= 0:
                status = STATUS_NONFINITE
                break
            rejected += 1
            h_des = NONFINITE_SHRINK * h
            continue
        if level < 0 and err > 1.0:
            rejected += 1
            h_des = h * rejected_factor(err, REJECT_EXPONENT, FAC_MIN)
            continue
        commit_step(ws, law_state)
        # accepted: outputs passed (dense, from the same polynomial g) and the one reached
        if mult > 1:
            for i in range(1, mult):
                sl = i - 1
                if not valid[sl]:
                    _fill_slot(lam, i * delta, coef, sl, rd, rv, u, v, c, ro)
                    valid[sl] = True
                    jac += 1
                frac = i / mult
                s_ = i * delta
                row = kk - 1 + i
                cs = coef[sl]
                a3 = s_ * s_ if quad else 0.0  # ½ g''·s(2s hφ3(s) − h hφ2(s)), hφ_p at s
                a2 = 0.5 * s_ * h if quad else 0.0
                for j in range(k):
                    x = (cs[C_E, j] * q[j] + cs[C_B, j] + cs[C_P1U, j] * w0 + cs[C_P1V, j] * tau0
                         + cs[C_FU, j] * (frac * (w1 - w0) - a2 * w2)
                         + cs[C_FV, j] * (frac * (tau1 - tau0) - a2 * t2)
                         + a3 * (cs[C_P3U, j] * w2 + cs[C_P3V, j] * t2))
                    Y[row, j] = x.real
                    Y[row, k + j] = x.imag
        for j in range(k):
            q[j] = q1[j]
        wm, taum = w0, tau0
        w0, tau0 = w1, tau1
        hp = h
        if karnopp and (stuck1 or stuck):
            # the torque is not smooth across stick: no history (the next step is a trapezoid)
            hp = 0.0
        if karnopp and stuck1:
            # a stuck bit's next step starts from the continuous hold torque of its state (the
            # discrete hold alone, interpolated linearly from the last torque, zig-zags about
            # it like any trapezoidal rule on an algebraic variable)
            for j in range(k):
                ytmp[j] = q1[j].real
                ytmp[k + j] = q1[j].imag
            rhs(t1, ytmp, sys, ydot, ws, diag)
            nfev += 1
            tau0 = diag[D_TOB]
        stuck = stuck1
        t = t1
        steps += 1
        if mult > 0:
            kk += mult
            pos = np.int64(0)
            landed = True
        else:
            pos += np.int64(1) << (JMIN - jl)
            landed = pos == full
            if landed:
                kk += 1
                pos = np.int64(0)
                t = t_out[kk - 1]
        if landed:
            for j in range(k):
                Y[kk - 1, j] = q[j].real
                Y[kk - 1, k + j] = q[j].imag
        if level < 0:
            h_des = h * accepted_factor(err, 1.0, ALPHA, BETA, FAC_MIN, FAC_MAX)
    # a chunk that stopped inside an output interval continues from t (its t_chunk[0])
    if pos != 0:
        t = t_out[kk - 1] + pos * ((t_out[kk] - t_out[kk - 1]) / full)
    aux[X_WOB], aux[X_TOB], aux[X_WOB_PREV], aux[X_TOB_PREV], aux[X_H_PREV] = w0, tau0, wm, taum, hp
    aux[X_STUCK] = 1.0 if stuck else 0.0
    aux[X_DELTA] = slot_delta
    stats = pack_stats(m2, steps, rejected, nfev, t, h_des, iters[0], jac)
    for j in range(k):
        stats[STATS_STATE + j] = q[j].real
        stats[STATS_STATE + k + j] = q[j].imag
    return Y, stats, status
