"""The metrics window: which samples of a time series its last `window_s` seconds hold (one rule
for the metrics, the figures, the lateral summary, severity and the convergence table)."""

from __future__ import annotations

import numpy as np


def last_window(t, window_s: float) -> np.ndarray:
    """Boolean mask of the samples t ≥ t[-1] − window_s, with a round-off allowance relative to
    the times (a sample on the window's start counts whatever the grid's round-off)."""
    t = np.asarray(t, dtype=float)
    start = t[-1] - window_s
    return t >= start - 1e-9 * max(window_s, abs(start))
