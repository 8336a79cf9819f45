"""The regenerative bit in the time integrators (docs/theory/regenerative_bit.md).

The law (dsfem.laws.rock) is evaluated purely in the right-hand side: at every trial state
(every stage, every Newton iterate, accepted or rejected) :func:`rock_bit_forces` reads the rock
profile as of the last accepted step (the workspace's rock block, rows after the model's read
flattened from ws[W_SCALARS, WS_ROCK]; layout RT_* in dsfem.dynamics.rock_pack), applies −W to
the bit's axial DOF and −T to its torsional DOF, and records the absolute U, Φ it was evaluated
at. Once per accepted step dsfem.dynamics.stepping.commit_step calls :func:`commit_rock`,
which lowers the profile where the blades passed between the committed state and that one; a
rejected step leaves no trace.

Absolute positions: U = V t + u_b (V the prescribed rate, bit.rop_m_per_h; u_b the bit's axial
DOF, zero when bit.axial = "fixed" holds it: the bit then advances at V exactly) and
Φ = Ω t + φ_b. With top.feed = "rate" the hook is lowered at V, so the whole string moves at V
and the DOFs are measured in the frame lowered with it.

Set-valued contact: while the bit is stuck in torsion (|Φ̇| within the law's stick band) the
torque is the hold torque that makes the bit's angular acceleration zero (M0⁻¹, as the Karnopp
law in dsfem.dynamics.rhs), clipped to [−T_f, T_c + T_f]; while the wear flats are set-valued
(|U̇| within the lift band) the axial force is the hold force that makes the bit's axial
acceleration zero, clipped to [W_c, W_c + σ a l]. The generalized-α Newton matrix takes the
law's tangents (:func:`add_rock_tangent`) and, on a held branch, the held row's exact
derivative (as for Karnopp).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dsfem.model.assembly import band_cholesky_solve
from dsfem.laws.rock import (
    N_HEADER,
    N_OUT,
    O_DT_DPHI,
    O_DT_DU,
    O_DW_DPHI,
    O_DW_DU,
    O_TORQUE_BACKWARD,
    O_TORQUE_FORWARD,
    O_STATE,
    O_T,
    O_W,
    O_WEIGHT_MAX,
    O_WEIGHT_MIN,
    P_EPSILON,
    P_GAMMA,
    P_MU,
    P_RADIUS,
    P_SIGMA,
    P_WEAR_FLAT,
    P_ZETA,
    STATE_OFF,
    STATE_STUCK,
    commit,
    rock_forces,
    steady_profile,
    torque_holds,
)
from dsfem.dynamics.rock_pack import (
    N_ROCK_SYSTEM,
    RB_CELLS,
    RB_ROP,
    RB_Z_AXIAL,
    RT_ACTIVE,
    RT_HELD_T,
    RT_HELD_W,
    RT_HOLD_T,
    RT_HOLD_W,
    RT_OUT,
    RT_PARAMS,
    RT_PHI,
    RT_SIZE,
    RT_U,
)
from dsfem.dynamics.system import (
    D_BIT_SPEED,
    D_HOLD,
    D_TOB,
    D_WOB,
    F_BIT_PHI,
    F_BIT_U,
    P_OMEGA,
    V_ZBIT,
    W_HOLD,
    W_SCALARS,
    WS_ROCK,
)


@njit(cache=True, inline="always")
def rock_block(ws, cells):
    """(trial row RT_SIZE, profile) views of the workspace's rock block (cells: the profile's)."""
    start = int(ws[W_SCALARS, WS_ROCK])
    flat = ws.reshape(ws.size)
    return (flat[start:start + RT_SIZE],
            flat[start + RT_SIZE:start + RT_SIZE + N_HEADER + 2 * cells])


@njit(cache=True)
def rock_bit_forces(t, e, ed, sys, f, ws, diag):
    """f[bit u] −= W, f[bit φ] −= T of the regenerative law at (t, e, ė), the profile read from
    ws (never written here); records U, Φ, the holds and the law's output in the rock block and
    reports WOB, TOB, the bit speed and the hold torque in diag. f must hold every other force
    (the hold torque and force are computed from it)."""
    iflags, lp = sys.iflags, sys.law_params
    bu, bphi = iflags[F_BIT_U], iflags[F_BIT_PHI]
    omega = sys.fpar[P_OMEGA]
    rop = lp[RB_ROP]
    cells = int(lp[RB_CELLS])
    row, profile = rock_block(ws, cells)
    U = rop * t + (e[bu] if bu >= 0 else 0.0)
    Udot = rop + (ed[bu] if bu >= 0 else 0.0)
    Phi = omega * t + (e[bphi] if bphi >= 0 else 0.0)
    Phidot = omega + (ed[bphi] if bphi >= 0 else 0.0)
    out = row[RT_OUT:RT_OUT + N_OUT]
    rock_forces(U, Phi, Udot, Phidot, profile, lp, out)
    row[RT_U] = U
    row[RT_PHI] = Phi
    w = out[O_W]
    tq = out[O_T]
    hold_t = 0.0
    hold_w = 0.0
    held_t = 0.0
    held_w = 0.0
    stuck = out[O_STATE] == STATE_STUCK and bphi >= 0
    set_valued = (bu >= 0 and out[O_STATE] != STATE_OFF
                  and out[O_WEIGHT_MIN] < out[O_WEIGHT_MAX])
    if stuck or set_valued:
        # the forces that keep the bit's accelerations zero, from M0⁻¹ of every other force
        # (M0 does not couple the axial and torsional DOFs, so the two holds are independent)
        tmp = ws[W_HOLD]
        n = e.shape[0]
        for i in range(n):
            tmp[i] = f[i]
        chol = sys.chol
        band_cholesky_solve(chol, chol.shape[0] - 1, tmp)
        if set_valued:
            hold_w = tmp[bu] / lp[RB_Z_AXIAL]
            if out[O_WEIGHT_MIN] <= hold_w <= out[O_WEIGHT_MAX]:
                held_w = 1.0
            w = min(max(hold_w, out[O_WEIGHT_MIN]), out[O_WEIGHT_MAX])
        if stuck:
            hold_t = tmp[bphi] / sys.vecs[V_ZBIT, bphi]
            if torque_holds(out, hold_t):
                held_t = 1.0
            tq = min(max(hold_t, out[O_TORQUE_BACKWARD]), out[O_TORQUE_FORWARD])
    row[RT_HOLD_T] = hold_t
    row[RT_HOLD_W] = hold_w
    row[RT_HELD_T] = held_t
    row[RT_HELD_W] = held_w
    if bu >= 0:
        f[bu] -= w
    if bphi >= 0:
        f[bphi] -= tq
    diag[D_WOB] = w
    diag[D_TOB] = tq
    diag[D_BIT_SPEED] = Phidot
    diag[D_HOLD] = hold_t


@njit(cache=True)
def _add(S, p, i, j, value):
    """S[i, j] += value in band storage (S[p + i − j, j] = A[i, j])."""
    S[p + i - j, j] += value


@njit(cache=True)
def add_rock_tangent(S, p, ck, sys, ws):
    """Add the law's ∂W/∂U, ∂W/∂Φ, ∂T/∂U, ∂T/∂Φ (times ck = ∂e/∂ë) to the generalized-α Newton
    matrix S of r = M ë − f, at the state of the last rock_bit_forces call; on a held branch the
    held row becomes its exact derivative there, 1/z (z the bit's entry of M0⁻¹ e_b), as for
    the Karnopp law (dsfem.dynamics.schemes.generalized_alpha)."""
    iflags, lp = sys.iflags, sys.law_params
    bu, bphi = iflags[F_BIT_U], iflags[F_BIT_PHI]
    row, _ = rock_block(ws, int(lp[RB_CELLS]))
    out = row[RT_OUT:RT_OUT + N_OUT]
    n = S.shape[1]
    held_w = row[RT_HELD_W] != 0.0
    held_t = row[RT_HELD_T] != 0.0
    if bu >= 0 and not held_w:
        _add(S, p, bu, bu, ck * out[O_DW_DU])
        if bphi >= 0:
            _add(S, p, bu, bphi, ck * out[O_DW_DPHI])
    # sliding, or a stuck bit breaking away forward (T = T_c + T_f; backward T = −T_f is constant)
    if bphi >= 0 and not held_t and (out[O_STATE] != STATE_STUCK or row[RT_HOLD_T] > 0.0):
        _add(S, p, bphi, bphi, ck * out[O_DT_DPHI])
        if bu >= 0:
            _add(S, p, bphi, bu, ck * out[O_DT_DU])
    if held_w:
        for j in range(max(0, bu - p), min(n, bu + p + 1)):
            S[p + bu - j, j] = 0.0
        S[p, bu] = 1.0 / lp[RB_Z_AXIAL]
    if held_t:
        for j in range(max(0, bphi - p), min(n, bphi + p + 1)):
            S[p + bphi - j, j] = 0.0
        S[p, bphi] = 1.0 / sys.vecs[V_ZBIT, bphi]


@njit(cache=True, inline="always")
def commit_rock(ws):
    """Lower the profile (the workspace's rock block) to the state of the last evaluation (its
    U, Φ): dsfem.laws.rock.commit, once per accepted step (stepping.commit_step; a no-op
    while the block is not in use, RT_ACTIVE = 0)."""
    start = int(ws[W_SCALARS, WS_ROCK])
    flat = ws.reshape(ws.size)
    if start == 0 or flat[start + RT_ACTIVE] == 0.0:
        return
    params = flat[start + RT_PARAMS:start + RT_PARAMS + N_ROCK_SYSTEM]
    cells = int(params[RB_CELLS])
    commit(flat[start + RT_U], flat[start + RT_PHI],
           flat[start + RT_SIZE:start + RT_SIZE + N_HEADER + 2 * cells], params)


def start_rock(sys, ws, t0: float, e0: np.ndarray) -> None:
    """Put the rock profile of steady drilling under the starting state into ws: the bit at
    U = V t0 + u_b, Φ = Ω t0 + φ_b on the surface left by drilling at V and Ω (depth of cut
    2π V/Ω), and the block in use (commit_step lowers the profile from then on)."""
    lp, iflags = sys.law_params, sys.iflags
    bu, bphi = int(iflags[F_BIT_U]), int(iflags[F_BIT_PHI])
    omega = float(sys.fpar[P_OMEGA])
    rop = float(lp[RB_ROP])
    u = rop * t0 + (float(e0[bu]) if bu >= 0 else 0.0)
    phi = omega * t0 + (float(e0[bphi]) if bphi >= 0 else 0.0)
    blades = int(lp[0])
    profile = steady_profile(blades, rop, omega, phi=phi, u=u, cells=int(lp[RB_CELLS]))
    start = int(ws[W_SCALARS, WS_ROCK])
    if start == 0:
        raise RuntimeError("the workspace has no rock block (workspace(..., law_width=...))")
    flat = ws.reshape(-1)  # a view: ws is C-contiguous
    flat[start:start + RT_SIZE] = 0.0
    flat[start + RT_PARAMS:start + RT_PARAMS + N_ROCK_SYSTEM] = lp[:N_ROCK_SYSTEM]
    flat[start + RT_U], flat[start + RT_PHI] = u, phi
    flat[start + RT_ACTIVE] = 1.0
    flat[start + RT_SIZE:start + RT_SIZE + profile.size] = profile


def steady_forces(law_params: np.ndarray, omega: float) -> tuple[float, float]:
    """(WOB, TOB) of steady drilling at the prescribed rate V and speed omega (rad/s): depth of
    cut d0 = 2π V/Ω, W = ζ ε a d0 + σ a l (N), T = ½ ε a² d0 + ½ μ γ a σ a l (N m)."""
    d0 = 2 * np.pi * law_params[RB_ROP] / omega
    a, eps = law_params[P_RADIUS], law_params[P_EPSILON]
    w_flat = law_params[P_SIGMA] * a * law_params[P_WEAR_FLAT]
    return (float(law_params[P_ZETA] * eps * a * d0 + w_flat),
            float(0.5 * eps * a * a * d0 + 0.5 * law_params[P_MU] * law_params[P_GAMMA] * a * w_flat))
