"""What every time-stepping scheme shares: the step-size controller, the starting step, the
step guard, the non-finite retry, the output-time test, the cut at a chunk's end, the stats
packing and the hook that commits an accepted step.

The schemes (dsfem.dynamics.schemes) keep only what makes them differ: their tables or update
formulas, their error estimate and the order that sets the controller's exponents, as SciPy's
``integrate/_ivp`` keeps one controller in ``rk.py`` / ``common.py`` and lets RK23, RK45 and
DOP853 set their tables. See docs/theory/integrators.md.

The controller (Hairer, Nørsett & Wanner, II.4 and IV.2): after a step with error err (a
weighted RMS norm, accepted when err <= 1) the step changes by

    accepted:  fac = SAFETY · err^(−α) · err_old^β   clipped to [fac_min, fac_max]
    rejected:  fac = max(fac_min, SAFETY · err^(−1/q))

with α, β, q and the factor bounds given by each scheme (its order, and the PI β of DOPRI5).
A state or error that is not finite shrinks the step by NONFINITE_SHRINK and retries; below
NONFINITE_MIN_STEP the explicit schemes stop with STATUS_NONFINITE.

The small helpers are inlined into the schemes (numba's inline="always": a call per component
or per step costs ~20 % of the exponential integrator's and DOP853's loops otherwise).

Note on the numba cache: the constants below are frozen into the compiled schemes that call
these helpers, and numba's cache only watches each function's own file: after changing this
file (constants or an inlined helper) run `make clean-cache`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dsfem.dynamics.system import (
    S_H,
    S_JACOBIANS,
    S_NEWTON,
    S_NFEV,
    S_REJECTED,
    S_STEPS,
    S_T,
    STATS_STATE,
    STATUS_MAX_STEPS,
    STATUS_OK,
    STATUS_STEP_UNDERFLOW,
    W_LAW_COMMITTED,
    W_LAW_TRIAL,
    W_SCALARS,
    WS_COMMITS,
    WS_ROCK,
)
from dsfem.dynamics.rock_bit import commit_rock

#: the controller's safety factor (every scheme)
SAFETY = 0.9
#: a non-finite state or error estimate: the step is multiplied by this and retried ...
NONFINITE_SHRINK = 0.25
#: ... until it is below this (s), when the explicit schemes stop (STATUS_NONFINITE)
NONFINITE_MIN_STEP = 1e-10
#: the error of the previous accepted step that the PI controller starts from, and its floor
ERR_OLD_FLOOR = 1e-4
#: an output time counts as reached by a step ending at t_new when it is within this fraction
#: of |t_new| past it (the round-off of summing steps)
OUTPUT_REACH = 1e-12


@njit(cache=True)
def initial_step(x, xdot, rtol, atol, max_step, span, count=0):
    """Hairer's starting step from a state x and its rate: 0.01 ‖x‖/‖ẋ‖ in the weighted RMS
    norm (1e-6 when either is below 1e-5), at most max_step and span (s); count > 0: the RMS
    norms count that many values (the zeros of DOFs left out of x included)."""
    d0 = 0.0
    d1 = 0.0
    for i in range(x.shape[0]):
        sc = atol + rtol * abs(x[i])
        d0 += (x[i] / sc) ** 2
        d1 += (xdot[i] / sc) ** 2
    m = count if count > 0 else x.shape[0]
    d0 = np.sqrt(d0 / m)
    d1 = np.sqrt(d1 / m)
    h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    return min(h, max_step, span)


@njit(cache=True)
def step_limit(steps, max_steps, h, t):
    """STATUS_MAX_STEPS or STATUS_STEP_UNDERFLOW when a run must stop before its next step,
    else STATUS_OK (every scheme's loop guard)."""
    if steps >= max_steps:
        return STATUS_MAX_STEPS
    if h < 1e-14 * max(1.0, abs(t)):
        return STATUS_STEP_UNDERFLOW
    return STATUS_OK


@njit(cache=True, inline="always")
def error_scale(atol, rtol, before, after):
    """The weight of one component in the error norms: atol + rtol · max(|before|, |after|)."""
    return atol + rtol * max(abs(before), abs(after))


@njit(cache=True, inline="always")
def accepted_factor(err, err_old, alpha, beta, fac_min, fac_max):
    """The step's factor after an accepted step with error err (the previous one err_old):
    SAFETY · err^(−α) · err_old^β within [fac_min, fac_max] (fac_max when err = 0)."""
    fac = SAFETY * err ** (-alpha) * err_old ** beta if err > 0 else fac_max
    return min(fac_max, max(fac_min, fac))


@njit(cache=True, inline="always")
def rejected_factor(err, exponent, fac_min):
    """The step's factor after a step rejected with error err > 1: max(fac_min,
    SAFETY · err^(−exponent))."""
    return max(fac_min, SAFETY * err ** (-exponent))


@njit(cache=True, inline="always")
def nonfinite_stop(h):
    """True when a step h (s) whose state or error is not finite is too small to retry."""
    return h < NONFINITE_MIN_STEP


@njit(cache=True, inline="always")
def reaches(t_output, t_new):
    """True when the output time t_output (s) lies within a step ending at t_new."""
    return t_output <= t_new + OUTPUT_REACH * abs(t_new)


@njit(cache=True, inline="always")
def cut_at_end(t, h, t_end):
    """(the step, the step before the cut): a step h from t that would pass t_end ends there;
    the second value is h when it was cut, else 0."""
    if t + h > t_end:
        return t_end - t, h
    return h, 0.0


@njit(cache=True, inline="always")
def next_step(h, fac, h_wanted, max_step, keep_cut):
    """The step after an accepted step h changed by fac, at most max_step; keep_cut: a step cut
    at a chunk's end (h_wanted > 0, cut_at_end) does not make the next one smaller than the
    step that was wanted before the cut."""
    if keep_cut:
        return min(max(h * fac, h_wanted), max_step)
    return min(h * fac, max_step)


@njit(cache=True)
def pack_stats(m, steps, rejected, nfev, t, h, newton, jacobians):
    """The stats array every scheme returns (system.STATS layout), the STATS_STATE + m entries
    of which the last m, the state reached, the caller fills."""
    stats = np.empty(STATS_STATE + m)
    stats[S_STEPS], stats[S_REJECTED], stats[S_NFEV] = float(steps), float(rejected), float(nfev)
    stats[S_T], stats[S_H] = t, h
    stats[S_NEWTON], stats[S_JACOBIANS] = float(newton), float(jacobians)
    return stats


@njit(cache=True, inline="always")
def commit_step(ws, law_state):
    """Commit an accepted step: the law state that the right-hand side wrote at the accepted
    state (ws row W_LAW_TRIAL, its first law_state = iflags[F_LAW_STATE] values) becomes the
    committed one (row W_LAW_COMMITTED) that the laws read, and the count of committed steps
    (ws[W_SCALARS, WS_COMMITS]) goes up by one. Every scheme calls it once per accepted step,
    after the step's last evaluation, and never for a rejected one: a law with a history (a
    rock profile cut by the bit, a wall contact that sticks) is written once, here and in the
    right-hand side, not in each scheme."""
    ws[W_SCALARS, WS_COMMITS] += 1.0
    for i in range(law_state):
        ws[W_LAW_COMMITTED, i] = ws[W_LAW_TRIAL, i]
    # the regenerative bit's rock profile is lowered where the blades passed (dynamics.rock_bit)
    if ws[W_SCALARS, WS_ROCK] != 0.0:
        commit_rock(ws)
