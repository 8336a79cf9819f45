"""Dormand-Prince 5(4) (DOPRI5, Hairer, Nørsett & Wanner) in numba: its tables and step.

    Y, stats, status = dopri5(sys, y0, t_out, rtol, atol, h0, max_step, max_steps, ws)

Explicit, embedded error estimate, first-same-as-last (6 right-hand sides per step), the
4th-order dense output of Hairer's dopri5.f at the requested times, and the PI step-size
controller of dsfem.dynamics.stepping with the exponents for order 5 (α = 0.7/5, β = 0.4/5, the
factor within [0.2, 10]). The standard non-stiff method: the undamped model's highest
frequencies (~540 rad/s for the paper mesh) and the friction slope at stick bound the step
through stability in stick-slip runs (docs/theory/integrators.md).

Note on the numba cache: this module calls dsfem.dynamics.rhs.rhs and the stepping helpers;
after changing rhs.py, stepping.py or system.py run `make clean-cache`.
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

ORDER = 5
# Dormand & Prince (1980) coefficients; dense output from Hairer's DOPRI5 (order 4).
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = np.zeros((7, 7))
_A[1, 0] = 1 / 5
_A[2, :2] = [3 / 40, 9 / 40]
_A[3, :3] = [44 / 45, -56 / 15, 32 / 9]
_A[4, :4] = [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]
_A[5, :5] = [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
_A[6, :6] = [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]
_E = np.array([71 / 57600, 0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
_D = np.array([-12715105075 / 11282082432, 0, 87487479700 / 32700410799, -10690763975 / 1880347072,
               701980252875 / 199316789632, -1453857185 / 822651844, 69997945 / 29380423])

#: the PI controller (dsfem.dynamics.stepping.accepted_factor): exponents and factor bounds
ALPHA, BETA = 0.7 / ORDER, 0.4 / ORDER
FAC_MIN, FAC_MAX = 0.2, 10.0
#: after a rejected step: err^(−1/ORDER)
REJECT_EXPONENT = 1.0 / ORDER
#: a step cut at a chunk's end leaves the next chunk the cut step's successor, not the step
#: wanted before the cut (dsfem.dynamics.stepping.next_step); True changes every chunked run's
#: steps after its first chunk (docs/theory/integrators.md, "Chunks")
KEEP_STEP_BEFORE_CUT = False


@njit(cache=True)
def dopri5(sys, y0, t_out, rtol, atol, h0, max_step, max_steps, ws):
    """Integrate from t_out[0] and write y at every t_out into the returned array.

    Returns (Y, stats, status): stats in the layout dsfem.dynamics.system.STATS (steps,
    rejected, rhs evaluations, last t reached, the step size to continue with, then the state
    at the last t reached from STATS_STATE), so that a run stopped by max_steps continues from
    that t and state with that step as h0. On failure the rows computed so far are kept; the
    rest are NaN.
    """
    m = y0.shape[0]
    n_out = t_out.shape[0]
    law_state = sys.iflags[F_LAW_STATE]
    Y = np.full((n_out, m), np.nan)
    K = np.zeros((7, m))
    ytmp = np.empty(m)
    ynew = np.empty(m)
    diag = np.zeros(N_DIAG)
    y = y0.copy()
    t = t_out[0]
    t_end = t_out[-1]
    Y[0] = y
    rhs(t, y, sys, K[0], ws, diag)
    nfev = 1
    # initial step (Hairer's heuristic) unless given
    h = h0 if h0 > 0.0 else initial_step(y, K[0], rtol, atol, max_step, t_end - t)
    steps = 0
    rejected = 0
    err_old = ERR_OLD_FLOOR
    k_out = 1
    status = STATUS_OK
    while k_out < n_out:
        status = step_limit(steps, max_steps, h, t)
        if status != STATUS_OK:
            break
        h, h_wanted = cut_at_end(t, h, t_end)
        for s in range(1, 7):
            for i in range(m):
                acc = y[i]
                for r in range(s):
                    acc += h * _A[s, r] * K[r, i]
                ytmp[i] = acc
            rhs(t + _C[s] * h, ytmp, sys, K[s], ws, diag)
        nfev += 6
        for i in range(m):
            ynew[i] = ytmp[i]  # stage 7 is evaluated at y_{n+1} (FSAL)
        err = 0.0
        finite = True
        for i in range(m):
            ei = 0.0
            for s in range(7):
                ei += _E[s] * K[s, i]
            sc = error_scale(atol, rtol, y[i], ynew[i])
            err += (h * ei / sc) ** 2
            if not np.isfinite(ynew[i]):
                finite = False
        err = np.sqrt(err / m)
        if not finite or not np.isfinite(err):
            if nonfinite_stop(h):
                status = STATUS_NONFINITE
                break
            h *= NONFINITE_SHRINK
            rejected += 1
            continue
        if err <= 1.0:
            commit_step(ws, law_state)  # the last stage was evaluated at the accepted state
            # accepted: dense output on (t, t+h]
            t_new = t + h
            while k_out < n_out and reaches(t_out[k_out], t_new):
                th = (t_out[k_out] - t) / h
                th1 = 1.0 - th
                for i in range(m):
                    dy = ynew[i] - y[i]
                    bspl = h * K[0, i] - dy
                    r4 = 0.0
                    for s in range(7):
                        r4 += _D[s] * K[s, i]
                    r4 *= h
                    Y[k_out, i] = y[i] + th * (dy + th1 * (bspl + th * (dy - h * K[6, i] - bspl
                                                                         + th1 * r4)))
                k_out += 1
            for i in range(m):
                y[i] = ynew[i]
                K[0, i] = K[6, i]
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
