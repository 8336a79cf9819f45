"""Equations of motion: the compiled right-hand side (docs/theory/equations.md).

Full model, measured from the static equilibrium under gravity and W0:

    (M0 + Mc(e)) ë + (ΩG + C) ė + K e = f_static + f_ext + f_c(e, ė) − f_ab(e) + f_bit

with Mc = −2Me the state-dependent inertia-coupling mass, f_c its velocity-dependent force, f_ab
the nonlinear axial-bending internal force, f_static = gravity − prestress (zero to round-off:
the static state is a rest state), f_bit = −WOB on the bit's axial DOF (W0 included, so that
it balances f_static) and −TOB on its torsional DOF.

With a top drive (dsfem.laws.control) the top's torsional DOF is free, J_td is part of M0, the
motor torque of top_drive() acts on that DOF and the controller's N_CONTROL states follow e, ė in
the integrator state (full model only).

Reduced model (docs/theory/equations.md, the reduction): y = [ė; e] ≈ 2 Re(R q) with k retained complex modes (Im λ > 0;
their conjugates are implied), q̇ = Λ q + L1ᵀ (f_nonlinear − Mc(e) ë), L1 the velocity rows of L.

The reduced right-hand side (_reduced_local) costs what the nonlinearity costs: the constant
forces are projected once at set-up (row n of L1 holds L1ᵀ(f_static + f_ext)), the bit law reads
the bit's two modal rows and projects its forces back with two rows of L1 (O(k) for k modes);
only when the basis carries bending is the axial-bending force evaluated, on the field DOFs
only: e there is one product with the modal state, each element integrates its force at 5
Gauss points and the projection is one product back (system.axial_bending_quadrature, exact
to round-off); and
only when it also carries torsion are e and ė rebuilt, the elements with lateral state visited
for the inertia coupling and its forces projected once, with the Mc(e) ë term iterated in modal
space. The Karnopp
hold torque is the one that makes the reduced model's own bit acceleration zero,
2 Re(R1_b q̇) = 0, i.e. TOB = a_b / c_b with a_b the bit acceleration without TOB and
c_b = 2 Re(R1_b · L1_b) the bit's modal compliance (the full model's M0⁻¹ form, applied to the
rebuilt state, holds the full model's bit instead, which the reduced model does not have).

Accelerations: (M0 + Mc) ë = f is solved by a fixed-point iteration on the prefactored band
Cholesky of M0, ë ← M0⁻¹(f − Mc ë). Mc is O(θy) ≪ M0, so this converges in a few sweeps; if it
does not within MAX_FIXED_POINT sweeps, M0 + Mc is factorised directly. Either way the result
is the exact solution to round-off.

The integrators that call it are dsfem.dynamics.schemes (DOPRI5, DOP853, generalized-α, the
exponential integrator), sharing dsfem.dynamics.stepping (docs/theory/integrators.md). Everything
the right-hand side writes is in the workspace (system.workspace: the Mc(e) band and its flag,
the element scratch, e, ė, f, ë); the System it reads is never written.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dsfem.model.assembly import (
    ELEMENT_DOFS,
    add_state_terms,
    add_state_terms_fused,
    any_bending,
    band_cholesky,
    band_cholesky_solve,
    band_matvec2_sub,
    band_matvec2_sub_rows,
    band_matvec_add,
)
from dsfem.laws.bit import torque_on_bit, weight_on_bit
from dsfem.dynamics.contact import add_imbalance_forces
from dsfem.dynamics.rock_bit import rock_bit_forces
from dsfem.model.borehole import add_contact_forces
from dsfem.laws.wall import add_wall_forces
from dsfem.dynamics.system import (
    AB_A,
    AB_E,
    AB_L,
    AB_POINTS,
    AB_TY1,
    AB_TY2,
    AB_TZ1,
    AB_TZ2,
    AB_U1,
    AB_U2,
    AB_V1,
    AB_V2,
    AB_W1,
    AB_W2,
    D_BIT_SPEED,
    D_HOLD,
    D_MOTOR,
    D_RATES,
    D_STRING,
    D_TOB,
    D_WOB,
    F_AT_ROWS,
    F_AXIAL_BENDING,
    F_BIT,
    F_BIT_PHI,
    F_BIT_U,
    F_CONTACT,
    F_DENSE_C,
    F_IMBALANCE,
    F_INERTIA,
    F_KARNOPP,
    F_LAW,
    F_RED_LATERAL,
    F_RED_TORSION,
    F_REDUCED,
    F_ROCK,
    F_STATE_KERNELS,
    F_TOP,
    F_TOP2,
    F_WALL,
    M_MASS,
    M_RATE,
    M_STIFF,
    N_CONTROL,
    N_DIAG,
    N_DIAGNOSTICS,
    N_IFLAGS,
    P_FB,
    P_GJL,
    P_RAMP,
    P_KF,
    P_KI,
    P_KP,
    P_OMEGA,
    P_TAUF,
    P_TLIM,
    P_W0,
    P_X0,
    REDUCED_LOCAL,
    V_BENDING,
    V_EXT,
    V_STATIC,
    V_ZBIT,
    W_ACC,
    W_E,
    W_ED,
    W_F,
    W_HOLD,
    W_LOC_E,
    W_LOC_ED,
    W_LOC_MAT,
    W_LOC_VEC,
    W_MASS_TMP,
    W_SCALARS,
    WS_MC_ACTIVE,
    workspace_bands,
    workspace_mc,
)

MAX_FIXED_POINT = 30


@njit(cache=True)
def _mass_solve(sys, f, acc, ws):
    """Solve (M0 + Mc(e)) acc = f, Mc(e) the current workspace_mc band. Returns the number of
    fixed-point sweeps (−1 = direct)."""
    chol, mats, iflags = sys.chol, sys.mats, sys.iflags
    p = chol.shape[0] - 1
    n = f.shape[0]
    for i in range(n):
        acc[i] = f[i]
    band_cholesky_solve(chol, p, acc)
    if iflags[F_INERTIA] == 0:
        return 0
    if ws[W_SCALARS, WS_MC_ACTIVE] == 0.0:
        return 0
    mc = workspace_mc(sys, ws)
    tmp = ws[W_MASS_TMP]
    for sweep in range(MAX_FIXED_POINT):
        for i in range(n):
            tmp[i] = f[i]
        band_matvec_add(mc, acc, -1.0, tmp)
        band_cholesky_solve(chol, p, tmp)
        diff = 0.0
        scale = 1e-300
        for i in range(n):
            diff = max(diff, abs(tmp[i] - acc[i]))
            scale = max(scale, abs(tmp[i]))
            acc[i] = tmp[i]
        if diff <= 1e-14 * scale:
            return sweep + 1
    # direct: factorise M0 + Mc
    mass_band, mass_chol, _, _, _ = workspace_bands(sys, ws)
    pp = (mats.shape[1] - 1) // 2
    for r in range(mats.shape[1]):
        for j in range(n):
            mass_band[r, j] = mats[M_MASS, r, j] + mc[r, j]
    ok = band_cholesky(mass_band, pp, mass_chol)
    for i in range(n):
        acc[i] = f[i]
    if ok:
        band_cholesky_solve(mass_chol, pp, acc)
    else:
        for i in range(n):
            acc[i] = np.nan
    return -1


@njit(cache=True)
def top_drive(t, e, ed, cs, iflags, fpar, diag):
    """Motor torque of the top drive's controller (docs/theory/control.md), and the controller's rates.

    Speed error ε = ω_cmd − ω_td with ω_td = Ω + φ̇_top and ω_cmd = Ω − g (T_s − T_lp): g = 1/ζ
    for torque feedback (0 otherwise), T_s = GJ/l (φ_top − φ_2) the string torque at the top and
    T_lp its low-pass (time constant τ), so only the dynamic torque moves the set point. With a
    ramp (fpar[P_RAMP] > 0, a start from standstill) Ω in ω_cmd is Ω t / ramp until t = ramp.
    T_motor = sat(kp ε + ki ∫ε dt) at ± the torque limit; the integrator is clamped while the
    motor saturates in the direction of the error (anti-windup). Returns T_motor; diag receives
    T_motor (D_MOTOR), T_s (D_STRING) and the rates d/dt ∫ε, d/dt T_lp (from D_RATES).
    """
    top, top2 = iflags[F_TOP], iflags[F_TOP2]
    ts = fpar[P_GJL] * (e[top] - (e[top2] if top2 >= 0 else 0.0))
    err = -ed[top] - fpar[P_FB] * (ts - cs[1])
    ramp = fpar[P_RAMP]
    if ramp > 0.0 and t < ramp:  # a start from standstill: ω_cmd = Ω t / ramp_time
        err -= fpar[P_OMEGA] * (1.0 - t / ramp)
    raw = fpar[P_KP] * err + fpar[P_KI] * cs[0]
    lim = fpar[P_TLIM]
    tm = min(lim, max(-lim, raw))
    zrate = err
    if raw != tm and raw * err > 0.0:
        zrate = 0.0
    diag[D_MOTOR] = tm
    diag[D_STRING] = ts
    diag[D_RATES] = zrate
    diag[D_RATES + 1] = (ts - cs[1]) / fpar[P_TAUF] if fpar[P_TAUF] > 0.0 else 0.0
    return tm


@njit(cache=True)
def _report_bit(diag, wob, tob, bit_speed, hold):
    diag[D_WOB] = wob
    diag[D_TOB] = tob
    diag[D_BIT_SPEED] = bit_speed
    diag[D_HOLD] = hold


@njit(cache=True)
def physical_forces(t, e, ed, cs, sys, f, ws, diag):
    """Right-hand side force f(e, ė, t) of the full model (everything but the mass terms);
    for the reduced model only the part not already in Λ (no K e, ΩG ė, C ė).

    cs: the controller states (see N_CONTROL; ignored without a top drive).
    Also fills the workspace's Mc band (system.workspace_mc) with Mc(e). diag (N_DIAG) receives WOB, TOB, bit speed, hold
    torque (D_WOB...D_HOLD) and, with a top drive, what top_drive reports.
    """
    mats, vecs, iflags, fpar = sys.mats, sys.vecs, sys.iflags, sys.fpar
    n = e.shape[0]
    p = (mats.shape[1] - 1) // 2
    omega = fpar[P_OMEGA]
    for i in range(n):
        f[i] = vecs[V_STATIC, i] + vecs[V_EXT, i]
    # the reduced model carries K, ΩG and C in its eigenvalues Λ: only the rest is projected
    linear = iflags[F_REDUCED] == 0
    # no bending DOF of e or ė is non-zero (exactly): the state-dependent terms vanish and the
    # band products need only the diagonals that reach the other DOFs (iflags[N_IFLAGS:])
    bending = any_bending(vecs[V_BENDING], e, ed)
    if linear:  # K e + (ΩG + C) ė in one pass (mats[M_RATE] = ΩG + C)
        if bending:
            band_matvec2_sub(mats[M_STIFF], e, mats[M_RATE], ed, f)
        else:
            band_matvec2_sub_rows(mats[M_STIFF], e, mats[M_RATE], ed, f,
                                  iflags[N_IFLAGS:N_IFLAGS + iflags[F_AT_ROWS]])
    if linear and iflags[F_DENSE_C] != 0:
        c_dense = sys.c_dense
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += c_dense[i, j] * ed[j]
            f[i] -= s
    mc = workspace_mc(sys, ws)
    if ws[W_SCALARS, WS_MC_ACTIVE] != 0.0:
        mc[:, :] = 0.0
    ws[W_SCALARS, WS_MC_ACTIVE] = 0.0
    # both vanish without bending: one scan of the bending DOFs instead of the element loop
    if (iflags[F_INERTIA] != 0 or iflags[F_AXIAL_BENDING] != 0) and bending:
        loc_e, loc_ed = ws[W_LOC_E, :ELEMENT_DOFS], ws[W_LOC_ED, :ELEMENT_DOFS]
        buf_m = ws[W_LOC_MAT:W_LOC_MAT + ELEMENT_DOFS, :ELEMENT_DOFS]
        buf_v = ws[W_LOC_VEC, :ELEMENT_DOFS]
        inertia, ab = iflags[F_INERTIA] != 0, iflags[F_AXIAL_BENDING] != 0
        if iflags[F_STATE_KERNELS] != 0:  # the reference: closed-form kernels, two scatters
            added = add_state_terms(sys.props, sys.dofmap, p, e, ed, inertia, ab, mc, f, loc_e,
                                    loc_ed, buf_m, buf_v)
        else:
            added = add_state_terms_fused(sys.props, sys.dofmap, p, e, ed, inertia, ab, mc, f,
                                          loc_e, loc_ed, buf_m, buf_v)
        if added:
            ws[W_SCALARS, WS_MC_ACTIVE] = 1.0
    if iflags[F_TOP] >= 0:
        f[iflags[F_TOP]] += top_drive(t, e, ed, cs, iflags, fpar, diag)
    # the borehole wall and the mass imbalance (before the bit: the hold torque sees them);
    # a node touches only off the axis, so without bending nothing touches
    if iflags[F_CONTACT] != 0 and bending:
        add_contact_forces(sys.contact_props, sys.contact_dofs, sys.contact_active, e, ed, f)
    if iflags[F_IMBALANCE] != 0:
        add_imbalance_forces(sys.imbalance, sys.contact_dofs, omega, t, e, ed, f)
    if iflags[F_WALL] != 0:  # the held model's wall friction (dsfem.laws.wall)
        add_wall_forces(sys.wall_props, sys.wall_dofs, ed, f)
    if iflags[F_ROCK] != 0 and iflags[F_BIT] != 0:  # the regenerative bit (dynamics.rock_bit)
        rock_bit_forces(t, e, ed, sys, f, ws, diag)
        return
    bu, bphi = iflags[F_BIT_U], iflags[F_BIT_PHI]
    wob = fpar[P_W0]
    tob = 0.0
    hold = 0.0
    bit_speed = omega + (ed[bphi] if bphi >= 0 else 0.0)
    if iflags[F_BIT] != 0:
        phi_abs = omega * t + (e[bphi] if bphi >= 0 else 0.0)
        wob = weight_on_bit(fpar[P_W0], fpar[P_KF], fpar[P_X0], phi_abs)
        if bphi >= 0:
            if iflags[F_KARNOPP] != 0:
                # torque that keeps the bit's acceleration zero, with the M0 inverse: a_b/z_b
                tmp = ws[W_HOLD]
                for i in range(n):
                    tmp[i] = f[i]
                if not linear:  # the reduced model's f lacks the linear forces
                    band_matvec2_sub(mats[M_STIFF], e, mats[M_RATE], ed, tmp)
                if bu >= 0:
                    tmp[bu] -= wob
                chol = sys.chol
                band_cholesky_solve(chol, chol.shape[0] - 1, tmp)
                hold = tmp[bphi] / vecs[V_ZBIT, bphi]
            tob, _ = torque_on_bit(iflags[F_LAW], sys.law_params, wob, bit_speed, hold)
            f[bphi] -= tob
    if bu >= 0:
        f[bu] -= wob
    _report_bit(diag, wob, tob, bit_speed, hold)


@njit(cache=True)
def modal_to_physical(R, y, k, n, e, ed):
    """e, ė = 2 Re(R q) from y = [Re q; Im q] (k modes; R rows 0..n-1 velocities, n..2n-1
    displacements)."""
    for i in range(n):
        sv = 0.0
        sd = 0.0
        for j in range(k):
            qr, qi = y[j], y[k + j]
            sv += R[i, j].real * qr - R[i, j].imag * qi
            sd += R[n + i, j].real * qr - R[n + i, j].imag * qi
        ed[i] = 2.0 * sv
        e[i] = 2.0 * sd


@njit(cache=True)
def rhs(t, y, sys, out, ws, diag):
    """ẏ for the full (y = [e; ė]) or reduced (y = [Re q; Im q]) model; with a top drive the
    N_CONTROL controller states follow (full model only)."""
    iflags = sys.iflags
    if iflags[F_REDUCED] == REDUCED_LOCAL:  # before any array view is taken (they cost)
        _reduced_local(t, y, sys, out, ws, diag)
        return
    mats = sys.mats
    n = mats.shape[2]
    e, ed, f, acc = ws[W_E], ws[W_ED], ws[W_F], ws[W_ACC]
    if iflags[F_REDUCED] == 0:
        for i in range(n):
            e[i] = y[i]
            ed[i] = y[n + i]
        physical_forces(t, e, ed, y[2 * n:], sys, f, ws, diag)
        _mass_solve(sys, f, acc, ws)
        for i in range(n):
            out[i] = ed[i]
            out[n + i] = acc[i]
        if iflags[F_TOP] >= 0:
            for i in range(N_CONTROL):
                out[2 * n + i] = diag[D_RATES + i]
        return
    lam, R, L1 = sys.lam, sys.R, sys.L1
    k = lam.shape[0]
    # y_phys = 2 Re(R q):  R rows 0..n-1 are velocities, n..2n-1 displacements
    modal_to_physical(R, y, k, n, e, ed)
    physical_forces(t, e, ed, y[2 * k:], sys, f, ws, diag)
    # q̇ = Λq + L1ᵀ(f − Mc ë), ë = 2 Re(R1 q̇): fixed point (Mc ≪ M0); Mc = 0 without bending
    mc = workspace_mc(sys, ws)
    _, _, g, prev, _ = workspace_bands(sys, ws)
    for i in range(n):
        g[i] = f[i]
    for sweep in range(MAX_FIXED_POINT + 1):
        for j in range(k):
            ar = lam[j].real * y[j] - lam[j].imag * y[k + j]
            ai = lam[j].real * y[k + j] + lam[j].imag * y[j]
            for i in range(n):
                ar += L1[i, j].real * g[i]
                ai += L1[i, j].imag * g[i]
            out[j] = ar
            out[k + j] = ai
        if ws[W_SCALARS, WS_MC_ACTIVE] == 0.0:
            break
        # ë from the current q̇, then g = f − Mc ë
        for i in range(n):
            s = 0.0
            for j in range(k):
                s += R[i, j].real * out[j] - R[i, j].imag * out[k + j]
            acc[i] = 2.0 * s
        diff = 0.0
        scale = 1e-300
        for i in range(n):
            diff = max(diff, abs(prev[i] - acc[i]))
            scale = max(scale, abs(acc[i]))
            prev[i] = acc[i]
        if sweep > 0 and diff <= 1e-14 * scale:
            break
        for i in range(n):
            g[i] = f[i]
        band_matvec_add(mc, acc, -1.0, g)


@njit(cache=True)
def _reduced_axial_bending(y, fields, proj, local, gauss, props, out, ec, fc):
    """out −= L1ᵀ ∂U_nl/∂e, the axial-bending coupling of a basis with bending rows, on the
    field DOFs only (system.axial_bending_quadrature): e there is one product with y, each
    element integrates its force at AB_POINTS Gauss points (exact for U_nl; ~100 operations
    instead of the generated kernel's 1033, which also serves the tangent's form), and the
    projection is one product back. Exact to round-off against rebuilding e on all DOFs, the
    element kernels and the projection (tests/test_reduction.py). The products run along the
    contiguous index, without a reduction chain, so that they vectorise; an element coordinate
    without a field DOF reads and writes slot nf (held at zero, its force discarded), so the
    element loop has no branches. It takes the arrays it reads, not sys: a call that passes the
    System tuple pays a reference count per member. ec, fc: scratch (nf + 1) of the field
    DOFs' displacements and forces."""
    m, nf = fields.shape[0], fields.shape[1]
    for r in range(nf + 1):
        ec[r] = 0.0
        fc[r] = 0.0
    for j in range(m):
        yj = y[j]
        for r in range(nf):
            ec[r] += fields[j, r] * yj
    for el in range(local.shape[0]):
        li = local[el]
        l = props[el, AB_L]
        il = 1.0 / l
        lea = l * props[el, AB_A] * props[el, AB_E]
        i_u1, i_u2, i_v1, i_v2 = li[AB_U1], li[AB_U2], li[AB_V1], li[AB_V2]
        i_w1, i_w2, i_ty1, i_ty2 = li[AB_W1], li[AB_W2], li[AB_TY1], li[AB_TY2]
        i_tz1, i_tz2 = li[AB_TZ1], li[AB_TZ2]
        v1, v2, w1, w2 = ec[i_v1], ec[i_v2], ec[i_w1], ec[i_w2]
        ty1, ty2, tz1, tz2 = ec[i_ty1], ec[i_ty2], ec[i_tz1], ec[i_tz2]
        up = (ec[i_u2] - ec[i_u1]) * il
        gv = gtz1 = gtz2 = gw = gty1 = gty2 = gam = 0.0
        for q in range(AB_POINTS):
            # v′ = d1 (v1 − v2) + d2 θz1 + d4 θz2, w′ = d1 (w1 − w2) − d2 θy1 − d4 θy2
            d1 = gauss[2, q] * il
            d2 = gauss[3, q]
            d4 = gauss[4, q]
            vp = d1 * (v1 - v2) + d2 * tz1 + d4 * tz2
            wp = d1 * (w1 - w2) - d2 * ty1 - d4 * ty2
            s = vp * vp + wp * wp
            c = lea * gauss[1, q]
            a = c * (up + 0.5 * s)
            av = a * vp
            aw = a * wp
            gv += av * d1
            gtz1 += av * d2
            gtz2 += av * d4
            gw += aw * d1
            gty1 -= aw * d2
            gty2 -= aw * d4
            gam += c * s
        gu = 0.5 * gam * il  # ∂/∂u2 = −∂/∂u1 of Σ c ½ ũ′ s
        fc[i_u1] -= gu
        fc[i_u2] += gu
        fc[i_v1] += gv
        fc[i_v2] -= gv
        fc[i_w1] += gw
        fc[i_w2] -= gw
        fc[i_ty1] += gty1
        fc[i_ty2] += gty2
        fc[i_tz1] += gtz1
        fc[i_tz2] += gtz2
    # four rows a pass: a quarter of the dependent updates of out
    r = 0
    while r + 4 <= nf:
        f0, f1, f2, f3 = fc[r], fc[r + 1], fc[r + 2], fc[r + 3]
        for j in range(m):
            out[j] -= (f0 * proj[r, j] + f1 * proj[r + 1, j]) + (f2 * proj[r + 2, j]
                                                                + f3 * proj[r + 3, j])
        r += 4
    while r < nf:
        fr = fc[r]
        for j in range(m):
            out[j] -= fr * proj[r, j]
        r += 1


@njit(cache=True)
def _reduced_inertia(y, sys, out, ws):
    """out += L1ᵀ (inertia-coupling force) for a basis with bending and torsional rows: rebuild
    e, ė, visit the elements with lateral state (the skip rule of add_state_terms) for the
    coupling force and Mc(e), project once (the Mc(e) ë term follows in _reduced_local). Kept
    apart from _reduced_local so that the bit-only path carries none of its array views."""
    mats, R, L1 = sys.mats, sys.R, sys.L1
    n = mats.shape[2]
    k = sys.lam.shape[0]
    p = (mats.shape[1] - 1) // 2
    e, ed, f = ws[W_E], ws[W_ED], ws[W_F]
    modal_to_physical(R, y, k, n, e, ed)
    for i in range(n):
        f[i] = 0.0
    if add_state_terms(sys.props, sys.dofmap, p, e, ed, True, False,
                       workspace_mc(sys, ws), f, ws[W_LOC_E, :ELEMENT_DOFS],
                       ws[W_LOC_ED, :ELEMENT_DOFS],
                       ws[W_LOC_MAT:W_LOC_MAT + ELEMENT_DOFS, :ELEMENT_DOFS],
                       ws[W_LOC_VEC, :ELEMENT_DOFS]):
        ws[W_SCALARS, WS_MC_ACTIVE] = 1.0
    for i in range(n):
        fi = f[i]
        if fi != 0.0:
            for j in range(k):
                out[j] += L1[i, j].real * fi
                out[k + j] += L1[i, j].imag * fi


@njit(cache=True, inline="always")
def _reduced_local(t, y, sys, out, ws, diag):
    """ẏ of the reduced model from the modal rows of the DOFs where forces act (see the module
    docstring); equal to the full projection (REDUCED_FULL_PROJECTION) to round-off. Inlined
    into rhs (numba IR): a call that passes the System tuple costs ~0.3-0.4 µs, half of the
    stick-slip evaluation and a sixth of the transient's (measured 0.89 -> 0.50 µs and 2.05 ->
    1.77 µs for rhs on the 8-mode transient without and with the axial-bending force)."""
    mats, iflags, fpar = sys.mats, sys.iflags, sys.fpar
    lam, R, L1 = sys.lam, sys.R, sys.L1
    n = mats.shape[2]
    k = lam.shape[0]
    omega = fpar[P_OMEGA]
    # linear modal dynamics and the constant forces, projected once (row n of L1)
    for j in range(k):
        qr, qi = y[j], y[k + j]
        out[j] = lam[j].real * qr - lam[j].imag * qi + L1[n, j].real
        out[k + j] = lam[j].real * qi + lam[j].imag * qr + L1[n, j].imag
    inertia = iflags[F_INERTIA] != 0 and iflags[F_RED_TORSION] != 0
    # array views cost reference counting (~0.1 µs each here): taken only where needed
    if ws[W_SCALARS, WS_MC_ACTIVE] != 0.0:
        workspace_mc(sys, ws)[:, :] = 0.0
    ws[W_SCALARS, WS_MC_ACTIVE] = 0.0
    # lateral couplings: they vanish without bending, so only a basis with bending rows needs
    # them (sys.ab_proj is empty otherwise); the inertia coupling (torsion x bending) also needs
    # torsional rows to project on
    if iflags[F_RED_LATERAL] != 0:
        if iflags[F_AXIAL_BENDING] != 0:
            _reduced_axial_bending(y, sys.ab_fields, sys.ab_proj, sys.ab_local, sys.ab_gauss,
                                   sys.props, out, ws[W_E], ws[W_F])
        if inertia:
            _reduced_inertia(y, sys, out, ws)
    # bit law: the bit's modal rows only
    bu, bphi = iflags[F_BIT_U], iflags[F_BIT_PHI]
    phi_b = 0.0
    rate_b = 0.0
    if bphi >= 0:
        for j in range(k):
            qr, qi = y[j], y[k + j]
            rate_b += R[bphi, j].real * qr - R[bphi, j].imag * qi
            phi_b += R[n + bphi, j].real * qr - R[n + bphi, j].imag * qi
        rate_b *= 2.0
        phi_b *= 2.0
    wob = fpar[P_W0]
    tob = 0.0
    hold = 0.0
    bit_speed = omega + rate_b
    if iflags[F_BIT] != 0:
        wob = weight_on_bit(fpar[P_W0], fpar[P_KF], fpar[P_X0], omega * t + phi_b)
    if bu >= 0:
        for j in range(k):
            out[j] -= L1[bu, j].real * wob
            out[k + j] -= L1[bu, j].imag * wob
    if iflags[F_BIT] != 0 and bphi >= 0:
        if iflags[F_KARNOPP] != 0:
            # TOB that makes the reduced bit acceleration 2 Re(R1_b q̇) zero (Mc ë left out, as
            # in the full model's hold torque)
            acc_b = 0.0
            compliance = 0.0
            for j in range(k):
                acc_b += R[bphi, j].real * out[j] - R[bphi, j].imag * out[k + j]
                compliance += (R[bphi, j].real * L1[bphi, j].real
                               - R[bphi, j].imag * L1[bphi, j].imag)
            hold = acc_b / compliance if compliance > 0.0 else 0.0
        tob, _ = torque_on_bit(iflags[F_LAW], sys.law_params, wob, bit_speed, hold)
        for j in range(k):
            out[j] -= L1[bphi, j].real * tob
            out[k + j] -= L1[bphi, j].imag * tob
    _report_bit(diag, wob, tob, bit_speed, hold)
    if ws[W_SCALARS, WS_MC_ACTIVE] == 0.0:
        return
    # q̇ = z0 − L1ᵀ Mc ë, ë = 2 Re(R1 q̇): fixed point in modal space (Mc ≪ M0)
    mc = workspace_mc(sys, ws)
    acc = ws[W_ACC]
    _, _, g, z0r, z0i = workspace_bands(sys, ws)
    for j in range(k):
        z0r[j] = out[j]
        z0i[j] = out[k + j]
    for sweep in range(MAX_FIXED_POINT):
        for i in range(n):
            s = 0.0
            for j in range(k):
                s += R[i, j].real * out[j] - R[i, j].imag * out[k + j]
            acc[i] = 2.0 * s
            g[i] = 0.0
        band_matvec_add(mc, acc, 1.0, g)
        diff = 0.0
        scale = 1e-300
        for j in range(k):
            ar = z0r[j]
            ai = z0i[j]
            for i in range(n):
                gi = g[i]
                if gi != 0.0:
                    ar -= L1[i, j].real * gi
                    ai -= L1[i, j].imag * gi
            diff = max(diff, abs(ar - out[j]), abs(ai - out[k + j]))
            scale = max(scale, abs(ar), abs(ai))
            out[j] = ar
            out[k + j] = ai
        if diff <= 1e-14 * scale:
            break


@njit(cache=True)
def diagnostics(sys, T, Y, ws):
    """[WOB, TOB, bit speed, hold torque, motor torque, string torque] at each stored state
    (full or reduced); the last two are NaN without a top drive."""
    out = np.full((Y.shape[0], N_DIAGNOSTICS), np.nan)
    tmp = np.empty(Y.shape[1])
    diag = np.zeros(N_DIAG)
    drive = sys.iflags[F_TOP] >= 0
    for k in range(Y.shape[0]):
        if not np.isfinite(Y[k, 0]):
            break
        rhs(T[k], Y[k], sys, tmp, ws, diag)
        out[k, :D_MOTOR] = diag[:D_MOTOR]
        if drive:
            out[k, D_MOTOR:N_DIAGNOSTICS] = diag[D_MOTOR:N_DIAGNOSTICS]
    return out
