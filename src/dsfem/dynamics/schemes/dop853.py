"""Dormand-Prince 8(5,3) (DOP853, Hairer, Nørsett & Wanner) in numba, beside dopri5.

    Y, stats, status = dop853(sys, y0, t_out, rtol, atol, h0, max_step, max_steps, ws)

The same contract as dsfem.dynamics.schemes.dopri5 (arguments, returned (Y, stats, status),
the stats layout dsfem.dynamics.system.STATS, the status codes, and a run stopped by max_steps
continues from the state and step it returned), so the chunked driver (Dynamics._run_chunked)
runs either.

The scheme is Hairer's DOP853: 12 stages of order 8 with the first-same-as-last evaluation
(12 right-hand sides per step), the error estimate that combines the embedded 5th- and 3rd-order
differences, err = h·‖e5‖² / sqrt(‖e5‖² + 0.01 ‖e3‖²) (RMS norms with atol + rtol·max|y|), and
the 7th-order continuous extension, which costs 3 more right-hand sides on a step that has an
output inside it (counted in S_NFEV). The coefficients are those of Hairer's dop853.f, copied
from SciPy's table (scipy/integrate/_ivp/dop853_coefficients.py, SciPy 1.17) and checked against
it by tests/test_dop853.py. Step control: the controller of dsfem.dynamics.stepping with the
exponents for order 8 and dop853.f's defaults (β = 0, safety 0.9, the step changed by a factor
within [1/3, 6]); the first step is Hairer's HINIT for order 8.

Why it is here: the reduced transients (bending rows, axial-bending coupling, rtol 1e-8) are
smooth and non-stiff, so at tight tolerance the 8th-order scheme needs about a third of DOPRI5's
evaluations (Dynamics.scheme: a reduced model that the exponential integrator does not carry
runs it under the alias method="implicit"; docs/theory/integrators.md).

A chunk ends on its last output time, which cuts the step there: the step size returned after
such a cut step is the one the controller had chosen before the cut (when larger), so the next
chunk does not restart from the cut's small step.

Note on the numba cache: this module inlines nothing, but it calls rhs.rhs and the stepping
helpers; after changing rhs.py, stepping.py or system.py run `make clean-cache`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dsfem.dynamics.rhs import rhs
from dsfem.dynamics.stepping import (
    ERR_OLD_FLOOR,
    NONFINITE_SHRINK,
    accepted_factor,
    commit_step,
    cut_at_end,
    error_scale,
    initial_step,
    next_step,
    nonfinite_stop,
    pack_stats,
    reaches,
    rejected_factor,
    step_limit,
)
from dsfem.dynamics.system import F_LAW_STATE, N_DIAG, STATS_STATE, STATUS_NONFINITE, STATUS_OK

ORDER = 8

# ------------------------------------------------------------------------ Hairer's DOP853 tables
# (as in SciPy's dop853_coefficients.py, from Hairer's dop853.f)
N_STAGES = 12
N_STAGES_EXTENDED = 16
_C = np.array([0.0,
               0.526001519587677318785587544488e-01,
               0.789002279381515978178381316732e-01,
               0.118350341907227396726757197510,
               0.281649658092772603273242802490,
               0.333333333333333333333333333333,
               0.25,
               0.307692307692307692307692307692,
               0.651282051282051282051282051282,
               0.6,
               0.857142857142857142857142857142,
               1.0,
               1.0,
               0.1,
               0.2,
               0.777777777777777777777777777778])

_A = np.zeros((N_STAGES_EXTENDED, N_STAGES_EXTENDED))
_A[1, 0] = 5.26001519587677318785587544488e-2
_A[2, 0] = 1.97250569845378994544595329183e-2
_A[2, 1] = 5.91751709536136983633785987549e-2
_A[3, 0] = 2.95875854768068491816892993775e-2
_A[3, 2] = 8.87627564304205475450678981324e-2
_A[4, 0] = 2.41365134159266685502369798665e-1
_A[4, 2] = -8.84549479328286085344864962717e-1
_A[4, 3] = 9.24834003261792003115737966543e-1
_A[5, 0] = 3.7037037037037037037037037037e-2
_A[5, 3] = 1.70828608729473871279604482173e-1
_A[5, 4] = 1.25467687566822425016691814123e-1
_A[6, 0] = 3.7109375e-2
_A[6, 3] = 1.70252211019544039314978060272e-1
_A[6, 4] = 6.02165389804559606850219397283e-2
_A[6, 5] = -1.7578125e-2
_A[7, 0] = 3.70920001185047927108779319836e-2
_A[7, 3] = 1.70383925712239993810214054705e-1
_A[7, 4] = 1.07262030446373284651809199168e-1
_A[7, 5] = -1.53194377486244017527936158236e-2
_A[7, 6] = 8.27378916381402288758473766002e-3
_A[8, 0] = 6.24110958716075717114429577812e-1
_A[8, 3] = -3.36089262944694129406857109825
_A[8, 4] = -8.68219346841726006818189891453e-1
_A[8, 5] = 2.75920996994467083049415600797e1
_A[8, 6] = 2.01540675504778934086186788979e1
_A[8, 7] = -4.34898841810699588477366255144e1
_A[9, 0] = 4.77662536438264365890433908527e-1
_A[9, 3] = -2.48811461997166764192642586468
_A[9, 4] = -5.90290826836842996371446475743e-1
_A[9, 5] = 2.12300514481811942347288949897e1
_A[9, 6] = 1.52792336328824235832596922938e1
_A[9, 7] = -3.32882109689848629194453265587e1
_A[9, 8] = -2.03312017085086261358222928593e-2
_A[10, 0] = -9.3714243008598732571704021658e-1
_A[10, 3] = 5.18637242884406370830023853209
_A[10, 4] = 1.09143734899672957818500254654
_A[10, 5] = -8.14978701074692612513997267357
_A[10, 6] = -1.85200656599969598641566180701e1
_A[10, 7] = 2.27394870993505042818970056734e1
_A[10, 8] = 2.49360555267965238987089396762
_A[10, 9] = -3.0467644718982195003823669022
_A[11, 0] = 2.27331014751653820792359768449
_A[11, 3] = -1.05344954667372501984066689879e1
_A[11, 4] = -2.00087205822486249909675718444
_A[11, 5] = -1.79589318631187989172765950534e1
_A[11, 6] = 2.79488845294199600508499808837e1
_A[11, 7] = -2.85899827713502369474065508674
_A[11, 8] = -8.87285693353062954433549289258
_A[11, 9] = 1.23605671757943030647266201528e1
_A[11, 10] = 6.43392746015763530355970484046e-1
_A[12, 0] = 5.42937341165687622380535766363e-2
_A[12, 5] = 4.45031289275240888144113950566
_A[12, 6] = 1.89151789931450038304281599044
_A[12, 7] = -5.8012039600105847814672114227
_A[12, 8] = 3.1116436695781989440891606237e-1
_A[12, 9] = -1.52160949662516078556178806805e-1
_A[12, 10] = 2.01365400804030348374776537501e-1
_A[12, 11] = 4.47106157277725905176885569043e-2
_A[13, 0] = 5.61675022830479523392909219681e-2
_A[13, 6] = 2.53500210216624811088794765333e-1
_A[13, 7] = -2.46239037470802489917441475441e-1
_A[13, 8] = -1.24191423263816360469010140626e-1
_A[13, 9] = 1.5329179827876569731206322685e-1
_A[13, 10] = 8.20105229563468988491666602057e-3
_A[13, 11] = 7.56789766054569976138603589584e-3
_A[13, 12] = -8.298e-3
_A[14, 0] = 3.18346481635021405060768473261e-2
_A[14, 5] = 2.83009096723667755288322961402e-2
_A[14, 6] = 5.35419883074385676223797384372e-2
_A[14, 7] = -5.49237485713909884646569340306e-2
_A[14, 10] = -1.08347328697249322858509316994e-4
_A[14, 11] = 3.82571090835658412954920192323e-4
_A[14, 12] = -3.40465008687404560802977114492e-4
_A[14, 13] = 1.41312443674632500278074618366e-1
_A[15, 0] = -4.28896301583791923408573538692e-1
_A[15, 5] = -4.69762141536116384314449447206
_A[15, 6] = 7.68342119606259904184240953878
_A[15, 7] = 4.06898981839711007970213554331
_A[15, 8] = 3.56727187455281109270669543021e-1
_A[15, 12] = -1.39902416515901462129418009734e-3
_A[15, 13] = 2.9475147891527723389556272149
_A[15, 14] = -9.15095847217987001081870187138

#: the 8th-order weights (row 12 of A: stage 13 is evaluated at the new point, FSAL)
_B = _A[N_STAGES, :N_STAGES].copy()
#: 3rd-order error weights: B − (the bhh of dop853.f on stages 1, 9, 12)
_E3 = np.zeros(N_STAGES + 1)
_E3[:-1] = _B
_E3[0] -= 0.244094488188976377952755905512
_E3[8] -= 0.733846688281611857341361741547
_E3[11] -= 0.220588235294117647058823529412e-1
#: 5th-order error weights
_E5 = np.zeros(N_STAGES + 1)
_E5[0] = 0.1312004499419488073250102996e-1
_E5[5] = -0.1225156446376204440720569753e+1
_E5[6] = -0.4957589496572501915214079952
_E5[7] = 0.1664377182454986536961530415e+1
_E5[8] = -0.3503288487499736816886487290
_E5[9] = 0.3341791187130174790297318841
_E5[10] = 0.8192320648511571246570742613e-1
_E5[11] = -0.2235530786388629525884427845e-1
#: the dense output's coefficients d4..d7 of dop853.f (the first three come from y, ynew, f)
_D = np.zeros((4, N_STAGES_EXTENDED))
_D[0, 0] = -0.84289382761090128651353491142e+1
_D[0, 5] = 0.56671495351937776962531783590
_D[0, 6] = -0.30689499459498916912797304727e+1
_D[0, 7] = 0.23846676565120698287728149680e+1
_D[0, 8] = 0.21170345824450282767155149946e+1
_D[0, 9] = -0.87139158377797299206789907490
_D[0, 10] = 0.22404374302607882758541771650e+1
_D[0, 11] = 0.63157877876946881815570249290
_D[0, 12] = -0.88990336451333310820698117400e-1
_D[0, 13] = 0.18148505520854727256656404962e+2
_D[0, 14] = -0.91946323924783554000451984436e+1
_D[0, 15] = -0.44360363875948939664310572000e+1
_D[1, 0] = 0.10427508642579134603413151009e+2
_D[1, 5] = 0.24228349177525818288430175319e+3
_D[1, 6] = 0.16520045171727028198505394887e+3
_D[1, 7] = -0.37454675472269020279518312152e+3
_D[1, 8] = -0.22113666853125306036270938578e+2
_D[1, 9] = 0.77334326684722638389603898808e+1
_D[1, 10] = -0.30674084731089398182061213626e+2
_D[1, 11] = -0.93321305264302278729567221706e+1
_D[1, 12] = 0.15697238121770843886131091075e+2
_D[1, 13] = -0.31139403219565177677282850411e+2
_D[1, 14] = -0.93529243588444783865713862664e+1
_D[1, 15] = 0.35816841486394083752465898540e+2
_D[2, 0] = 0.19985053242002433820987653617e+2
_D[2, 5] = -0.38703730874935176555105901742e+3
_D[2, 6] = -0.18917813819516756882830838328e+3
_D[2, 7] = 0.52780815920542364900561016686e+3
_D[2, 8] = -0.11573902539959630126141871134e+2
_D[2, 9] = 0.68812326946963000169666922661e+1
_D[2, 10] = -0.10006050966910838403183860980e+1
_D[2, 11] = 0.77771377980534432092869265740
_D[2, 12] = -0.27782057523535084065932004339e+1
_D[2, 13] = -0.60196695231264120758267380846e+2
_D[2, 14] = 0.84320405506677161018159903784e+2
_D[2, 15] = 0.11992291136182789328035130030e+2
_D[3, 0] = -0.25693933462703749003312586129e+2
_D[3, 5] = -0.15418974869023643374053993627e+3
_D[3, 6] = -0.23152937917604549567536039109e+3
_D[3, 7] = 0.35763911791061412378285349910e+3
_D[3, 8] = 0.93405324183624310003907691704e+2
_D[3, 9] = -0.37458323136451633156875139351e+2
_D[3, 10] = 0.10409964950896230045147246184e+3
_D[3, 11] = 0.29840293426660503123344363579e+2
_D[3, 12] = -0.43533456590011143754432175058e+2
_D[3, 13] = 0.96324553959188282948394950600e+2
_D[3, 14] = -0.39177261675615439165231486172e+2
_D[3, 15] = -0.14972683625798562581422125276e+3

#: step control, dop853.f's defaults: the factor within [fac1, fac2] = [0.333, 6],
#: h_new = h · SAFETY · err^(−ALPHA) · err_old^BETA with ALPHA = 1/8 − 0.75 BETA and BETA = 0 (the
#: PI form of dopri5, whose stabilising β dop853.f leaves at 0 by default). Measured on the
#: 8-mode reduced transient at rtol 1e-8: 392 evaluations in one call, as SciPy's DOP853;
#: dopri5's exponents 0.7/8, 0.4/8 aim at err ≈ 0.06 instead of ≈ 0.4 and took 542 (global
#: error 6e-10 against 7e-9 of the peak, both within the tolerance asked)
FAC_MIN, FAC_MAX = 0.333, 6.0
BETA = 0.0
ALPHA = 1.0 / 8.0 - 0.75 * BETA
#: after a rejected step: err^(−1/ORDER)
REJECT_EXPONENT = 1.0 / 8.0
#: a step cut at a chunk's end leaves the next chunk the step wanted before the cut
#: (dsfem.dynamics.stepping.next_step)
KEEP_STEP_BEFORE_CUT = True


@njit(cache=True)
def _stage(y, h, K, s, m, ytmp):
    """ytmp = y + h Σ_{r<s} A[s, r] K[r] (the zero entries of A skipped)."""
    for i in range(m):
        ytmp[i] = y[i]
    for r in range(s):
        a = _A[s, r]
        if a != 0.0:
            ha = h * a
            for i in range(m):
                ytmp[i] += ha * K[r, i]


@njit(cache=True)
def _initial_step(sys, t, y, f0, rtol, atol, max_step, span, ws, diag, ytmp, f1):
    """Hairer's starting step (HINIT of dop853.f, with RMS norms as SciPy's
    select_initial_step): a first guess from ‖y‖/‖f‖, then one explicit Euler step estimates the
    second derivative and the step makes h^8 · max(‖f‖, ‖f′‖) = 0.01. One right-hand side."""
    m = y.shape[0]
    h = initial_step(y, f0, rtol, atol, max_step, span)
    for i in range(m):
        ytmp[i] = y[i] + h * f0[i]
    rhs(t + h, ytmp, sys, f1, ws, diag)
    d1 = 0.0
    d2 = 0.0
    for i in range(m):
        sc = atol + rtol * abs(y[i])
        d1 += (f0[i] / sc) ** 2
        d2 += ((f1[i] - f0[i]) / sc) ** 2
    d1 = np.sqrt(d1 / m)
    d2 = np.sqrt(d2 / m) / h
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h, h1, max_step, span)


@njit(cache=True)
def dop853(sys, y0, t_out, rtol, atol, h0, max_step, max_steps, ws):
    """Integrate from t_out[0] and write y at every t_out into the returned array.

    Returns (Y, stats, status) exactly as dsfem.dynamics.schemes.dopri5 (the STATS layout; the
    rhs evaluations include the dense output's). On failure the rows computed so far are kept;
    the rest are NaN.
    """
    m = y0.shape[0]
    n_out = t_out.shape[0]
    law_state = sys.iflags[F_LAW_STATE]
    Y = np.full((n_out, m), np.nan)
    K = np.zeros((N_STAGES_EXTENDED, m))
    F = np.zeros((7, m))
    ytmp = np.empty(m)
    ynew = np.empty(m)
    diag = np.zeros(N_DIAG)
    y = y0.copy()
    t = t_out[0]
    t_end = t_out[-1]
    Y[0] = y
    rhs(t, y, sys, K[0], ws, diag)
    nfev = 1
    if h0 > 0.0:
        h = h0
    else:
        h = _initial_step(sys, t, y, K[0], rtol, atol, max_step, t_end - t, ws, diag, ytmp, K[1])
        nfev += 1
    steps = 0
    rejected = 0
    err_old = ERR_OLD_FLOOR
    k_out = 1
    status = STATUS_OK
    while k_out < n_out:
        status = step_limit(steps, max_steps, h, t)
        if status != STATUS_OK:
            break
        # h_wanted: the step before a cut at t_end (0: not cut)
        h, h_wanted = cut_at_end(t, h, t_end)
        for s in range(1, N_STAGES):
            _stage(y, h, K, s, m, ytmp)
            rhs(t + _C[s] * h, ytmp, sys, K[s], ws, diag)
        for i in range(m):
            acc = 0.0
            for s in range(N_STAGES):
                acc += _B[s] * K[s, i]
            ynew[i] = y[i] + h * acc
        rhs(t + h, ynew, sys, K[N_STAGES], ws, diag)
        nfev += N_STAGES
        err5 = 0.0
        err3 = 0.0
        finite = True
        for i in range(m):
            e5 = 0.0
            e3 = 0.0
            for s in range(N_STAGES):
                e5 += _E5[s] * K[s, i]
                e3 += _E3[s] * K[s, i]
            sc = error_scale(atol, rtol, y[i], ynew[i])
            err5 += (e5 / sc) ** 2
            err3 += (e3 / sc) ** 2
            if not (np.isfinite(ynew[i]) and np.isfinite(K[N_STAGES, i])):
                finite = False
        if err5 == 0.0 and err3 == 0.0:
            err = 0.0
        else:
            err = abs(h) * err5 / np.sqrt((err5 + 0.01 * err3) * m)
        if not finite or not np.isfinite(err):
            if nonfinite_stop(h):
                status = STATUS_NONFINITE
                break
            h *= NONFINITE_SHRINK
            rejected += 1
            continue
        if err <= 1.0:
            # stage 13 was evaluated at the accepted state; the dense output's stages follow
            commit_step(ws, law_state)
            t_new = t + h
            if k_out < n_out and reaches(t_out[k_out], t_new):
                # continuous extension of order 7: three more stages (dop853.f's contd8)
                for s in range(N_STAGES + 1, N_STAGES_EXTENDED):
                    _stage(y, h, K, s, m, ytmp)
                    rhs(t + _C[s] * h, ytmp, sys, K[s], ws, diag)
                nfev += N_STAGES_EXTENDED - N_STAGES - 1
                for i in range(m):
                    dy = ynew[i] - y[i]
                    F[0, i] = dy
                    F[1, i] = h * K[0, i] - dy
                    F[2, i] = 2.0 * dy - h * (K[N_STAGES, i] + K[0, i])
                    for r in range(4):
                        acc = 0.0
                        for s in range(N_STAGES_EXTENDED):
                            acc += _D[r, s] * K[s, i]
                        F[3 + r, i] = h * acc
                while k_out < n_out and reaches(t_out[k_out], t_new):
                    x = (t_out[k_out] - t) / h
                    x1 = 1.0 - x
                    for i in range(m):
                        Y[k_out, i] = y[i] + x * (F[0, i] + x1 * (F[1, i] + x * (F[2, i] + x1 * (
                            F[3, i] + x * (F[4, i] + x1 * (F[5, i] + x * F[6, i]))))))
                    k_out += 1
            for i in range(m):
                y[i] = ynew[i]
                K[0, i] = K[N_STAGES, i]
            t = t_new
            steps += 1
            fac = accepted_factor(err, err_old, ALPHA, BETA, FAC_MIN, FAC_MAX)
            err_old = max(err, ERR_OLD_FLOOR)
            h = next_step(h, fac, h_wanted, max_step, KEEP_STEP_BEFORE_CUT)
        else:
            rejected += 1
            h *= rejected_factor(err, REJECT_EXPONENT, FAC_MIN)
    stats = pack_stats(m, steps, rejected, nfev, t, h, 0, 0)
    stats[STATS_STATE:] = y
    return Y, stats, status
