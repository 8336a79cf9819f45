"""Stick-slip measures from a simulated (or measured) bit-speed history (docs/theory/metrics.md).

All averages and the stick fraction are time-weighted with the trapezoid rule, so that they do
not depend on how densely an adaptive integrator happened to sample each part of the cycle.
"""

import numpy as np

from dsfem.errors import InputError
from dsfem.model.options import check_times
from dsfem.io.window import last_window

#: Default stick threshold, rad/s (about 1 rpm): the bit counts as stuck while |omega| is below it.
#: Small against the table speed (11.5 rad/s at 110 rpm) and large against the numerical creep of
#: a regularised (continuous) friction law, which never stops the bit exactly.
DEFAULT_STICK_THRESHOLD = 0.1

#: SSI above which a non-sticking response is called a torsional oscillation rather than steady.
OSCILLATION_SSI = 0.1


def _series(name, x, n):
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 1 or x.size != n:
        raise InputError(f"{name}: expected a 1-D array of length {n} (len(t)), got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError(f"{name}: contains non-finite values")
    return x


def _trapezoid_weights(t):
    """Weights w with sum(w*x) = trapezoid integral of x over t."""
    dt = np.diff(t)
    w = np.zeros_like(t)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    return w


#: hysteresis of the crossing detector, as a share of the window's speed range: a rise through
#: the mean counts only after the speed has been below mean − band since the last one, so the
#: kf·x0 WOB ripple riding on the slip phase does not count as extra cycles
CROSSING_HYSTERESIS = 0.25


def _upward_mean_crossings(t, x, level, band=0.0):
    """Times where x rises through level (linearly interpolated between samples), each counted
    only once x has dropped below level − band since the previous one."""
    out = []
    armed = x[0] < level - band
    for i in range(x.size - 1):
        if x[i] < level - band:
            armed = True
        if armed and x[i] < level <= x[i + 1]:
            frac = (level - x[i]) / (x[i + 1] - x[i])
            out.append(t[i] + frac * (t[i + 1] - t[i]))
            armed = False
    return np.array(out)


def stick_slip_metrics(t, bit_speed, table_speed, tob, window_s=20.0, stick_threshold=None) -> dict:
    """Stick-slip measures over the last ``window_s`` seconds (the whole series if shorter).

    t : strictly increasing times, s. bit_speed : absolute bit speed, rad/s. table_speed : rotary
    table speed, rad/s, scalar or array like t. tob : torque on bit, N m.
    stick_threshold : rad/s, default :data:`DEFAULT_STICK_THRESHOLD` (0.1 rad/s, about 1 rpm).

    Returned keys (floats unless stated): table_speed_rad_s (mean), bit_speed_min_rad_s,
    bit_speed_max_rad_s, bit_speed_mean_rad_s, peak_ratio = w_max/table mean,
    ssi = (w_max - w_min)/(2 w_mean), ssi_peak_to_peak = (w_max - w_min)/w_mean,
    stick_fraction (time share with |w| < threshold), stick_threshold_rad_s, period_s (median
    spacing of upward crossings of the window mean, with CROSSING_HYSTERESIS; NaN with fewer
    than 3 crossings),
    tob_mean_nm, tob_min_nm, tob_max_nm, window_s (span actually used), stick_slip (bool,
    stick_fraction > 0) and regime: "not turning" if neither table nor bit ever reaches the stick
    threshold (stick_slip False: a string at rest is not stick-slip), "stick-slip" if the bit
    sticks, "torsional oscillation" if ssi > 0.1 without sticking, else "steady". Ratios with a zero denominator are NaN/inf.
    """
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1 or t.size < 3:
        raise InputError(f"t: expected a 1-D array with at least 3 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InputError("t: contains non-finite values")
    if np.any(np.diff(t) <= 0.0):
        raise InputError("t: must be strictly increasing")
    n = t.size
    bit_speed = _series("bit_speed", bit_speed, n)
    tob = _series("tob", tob, n)
    table = np.asarray(table_speed, dtype=np.float64)
    table = np.full(n, float(table)) if table.ndim == 0 else _series("table_speed", table, n)
    if not np.all(np.isfinite(table)):
        raise InputError("table_speed: contains non-finite values")
    _, window_s, _ = check_times(window=float(window_s))
    threshold = DEFAULT_STICK_THRESHOLD if stick_threshold is None else float(stick_threshold)
    if not (np.isfinite(threshold) and threshold > 0.0):
        raise InputError(f"stick_threshold: must be finite and > 0, got {threshold!r}")

    keep = last_window(t, window_s)
    if keep.sum() < 3:
        raise InputError(f"window_s: the last {window_s:g} s hold {int(keep.sum())} samples; need at least 3")
    t, w, table, tob = t[keep], bit_speed[keep], table[keep], tob[keep]

    weights = _trapezoid_weights(t)
    span = t[-1] - t[0]

    def mean(x):
        return float(np.dot(weights, x) / span)

    w_min, w_max, w_mean, table_mean = float(w.min()), float(w.max()), mean(w), mean(table)
    with np.errstate(divide="ignore", invalid="ignore"):
        spread = np.float64(w_max - w_min)
        ssi_pp = float(spread / np.float64(w_mean))
        peak_ratio = float(np.float64(w_max) / np.float64(table_mean))
    stick_fraction = float(np.dot(weights, np.abs(w) < threshold) / span)
    crossings = _upward_mean_crossings(t, w, w_mean, CROSSING_HYSTERESIS * (w_max - w_min))
    period = float(np.median(np.diff(crossings))) if crossings.size >= 3 else float("nan")
    ssi = 0.5 * ssi_pp
    if max(abs(w_max), abs(w_min)) < threshold and abs(table_mean) < threshold:
        # neither the table nor the bit turns: a string at rest does not stick-slip
        sticks, regime = False, "not turning"
    else:
        sticks = stick_fraction > 0.0
        regime = "stick-slip" if sticks else ("torsional oscillation" if ssi > OSCILLATION_SSI else "steady")
    return {
        "table_speed_rad_s": table_mean,
        "bit_speed_min_rad_s": w_min,
        "bit_speed_max_rad_s": w_max,
        "bit_speed_mean_rad_s": w_mean,
        "peak_ratio": peak_ratio,
        "ssi": ssi,
        "ssi_peak_to_peak": ssi_pp,
        "stick_fraction": stick_fraction,
        "stick_threshold_rad_s": threshold,
        "period_s": period,
        "tob_mean_nm": mean(tob),
        "tob_min_nm": float(tob.min()),
        "tob_max_nm": float(tob.max()),
        "window_s": float(span),
        "stick_slip": bool(sticks),
        "regime": regime,
    }
