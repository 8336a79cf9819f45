import math

import numpy as np
import pytest

from dsfem.analysis.metrics import stick_slip_metrics

TABLE = 110.0 * 2.0 * math.pi / 60.0  # 11.52 rad/s

KEYS = {
    "table_speed_rad_s", "bit_speed_min_rad_s", "bit_speed_max_rad_s", "bit_speed_mean_rad_s",
    "peak_ratio", "ssi", "ssi_peak_to_peak", "stick_fraction", "stick_threshold_rad_s", "period_s",
    "tob_mean_nm", "tob_min_nm", "tob_max_nm", "window_s", "stick_slip", "regime",
}


def stick_slip_signal(t, period, stuck_share, peak):
    """Bit at rest for stuck_share of each period, then a half-sine slip pulse of height peak."""
    phase = np.mod(t, period) / period
    slip = (phase - stuck_share) / (1.0 - stuck_share)
    return np.where(phase < stuck_share, 0.0, peak * np.sin(np.pi * np.clip(slip, 0.0, 1.0)))


def test_synthetic_stick_slip_cycle():
    period, stuck, peak, dt = 2.0, 0.3, 3.0 * TABLE, 1e-3
    t = np.linspace(0.0, 30.0, 30001)
    w = stick_slip_signal(t, period, stuck, peak)
    tob = 5000.0 + 1000.0 * np.cos(2.0 * np.pi * t / period)
    m = stick_slip_metrics(t, w, TABLE, tob, window_s=20.0)
    assert set(m) == KEYS
    assert m["window_s"] == pytest.approx(20.0, rel=1e-12)
    # stuck time per period: the rest phase plus the pulse edges where peak*sin < 0.1
    slip_time = (1.0 - stuck) * period
    edges = 2.0 * slip_time / math.pi * math.asin(0.1 / peak)
    expected_fraction = stuck + edges / period
    assert m["stick_threshold_rad_s"] == 0.1
    assert m["stick_fraction"] == pytest.approx(expected_fraction, abs=dt / period)
    assert m["period_s"] == pytest.approx(period, rel=1e-3)
    mean = peak * (1.0 - stuck) * 2.0 / math.pi  # average of a half sine is 2/pi of its peak
    assert m["bit_speed_min_rad_s"] == 0.0
    assert m["bit_speed_max_rad_s"] == pytest.approx(peak, rel=1e-6)
    assert m["bit_speed_mean_rad_s"] == pytest.approx(mean, rel=1e-5)
    assert m["table_speed_rad_s"] == pytest.approx(TABLE, rel=1e-14)
    assert m["peak_ratio"] == pytest.approx(3.0, rel=1e-6)
    assert m["ssi"] == pytest.approx(peak / (2.0 * mean), rel=1e-5)  # = pi/2.8
    assert m["ssi_peak_to_peak"] == pytest.approx(2.0 * m["ssi"], rel=1e-14)
    assert m["tob_mean_nm"] == pytest.approx(5000.0, rel=1e-9)  # whole periods of the cosine
    assert m["tob_min_nm"] == pytest.approx(4000.0) and m["tob_max_nm"] == pytest.approx(6000.0)
    assert m["stick_slip"] is True and m["regime"] == "stick-slip"


def test_constant_signal_is_steady():
    t = np.linspace(0.0, 30.0, 601)
    m = stick_slip_metrics(t, np.full(t.size, TABLE), np.full(t.size, TABLE), np.full(t.size, 4700.0))
    assert m["ssi"] == 0.0 and m["ssi_peak_to_peak"] == 0.0
    assert m["stick_fraction"] == 0.0 and m["stick_slip"] is False
    assert math.isnan(m["period_s"])
    assert m["regime"] == "steady"
    assert m["peak_ratio"] == pytest.approx(1.0, rel=1e-14)
    assert m["tob_mean_nm"] == pytest.approx(4700.0, rel=1e-14)


def test_sine_oscillation_is_torsional_oscillation():
    period = 2.5  # 8 whole periods in the 20 s window
    t = np.linspace(0.0, 40.0, 16001)
    w = 11.5 + 3.0 * np.sin(2.0 * np.pi * t / period)
    m = stick_slip_metrics(t, w, 11.5, np.zeros_like(t), window_s=20.0)
    assert m["bit_speed_mean_rad_s"] == pytest.approx(11.5, rel=1e-9)
    assert m["ssi"] == pytest.approx(3.0 / 11.5, rel=1e-5)
    assert m["ssi_peak_to_peak"] == pytest.approx(6.0 / 11.5, rel=1e-5)
    assert m["stick_fraction"] == 0.0 and m["stick_slip"] is False
    assert m["regime"] == "torsional oscillation"
    assert m["period_s"] == pytest.approx(period, rel=1e-3)


def test_small_oscillation_is_steady():
    t = np.linspace(0.0, 20.0, 4001)
    w = 11.5 + 0.5 * np.sin(2.0 * np.pi * t)  # ssi = 0.043 < 0.1
    m = stick_slip_metrics(t, w, 11.5, np.zeros_like(t))
    assert m["regime"] == "steady"
    assert m["period_s"] == pytest.approx(1.0, rel=1e-3)


def test_window_uses_only_the_last_seconds():
    t = np.linspace(0.0, 50.0, 5001)
    w = np.where(t < 30.0, stick_slip_signal(t, 2.0, 0.3, 30.0), TABLE)  # stick-slip dies out at 30 s
    m = stick_slip_metrics(t, w, TABLE, np.zeros_like(t), window_s=20.0)
    assert m["window_s"] == pytest.approx(20.0, rel=1e-12)
    assert m["regime"] == "steady" and m["stick_fraction"] == 0.0
    assert m["bit_speed_max_rad_s"] == TABLE
    longer = stick_slip_metrics(t, w, TABLE, np.zeros_like(t), window_s=25.0)
    assert longer["regime"] == "stick-slip"
    whole = stick_slip_metrics(t[:1001], w[:1001], TABLE, np.zeros(1001), window_s=20.0)
    assert whole["window_s"] == pytest.approx(10.0, rel=1e-12)  # series shorter than the window


def test_time_weights_on_non_uniform_sampling():
    # dense while stuck (0..5 s, 501 samples), sparse while slipping (5.1..10 s, 50 samples)
    t = np.concatenate([np.linspace(0.0, 5.0, 501), np.linspace(5.1, 10.0, 50)])
    w = np.where(t <= 5.0, 0.0, 10.0)
    m = stick_slip_metrics(t, w, 10.0, w, window_s=100.0)
    # trapezoid: stuck for 5 s plus half of the 0.1 s step; a sample count would give 501/551
    assert m["stick_fraction"] == pytest.approx(5.05 / 10.0, rel=1e-12)
    # mean speed: 0.1 s ramp averaging 5, then 4.9 s at 10
    assert m["bit_speed_mean_rad_s"] == pytest.approx((0.5 + 49.0) / 10.0, rel=1e-12)
    assert m["tob_mean_nm"] == pytest.approx(4.95, rel=1e-12)


def test_table_speed_array_and_threshold():
    t = np.linspace(0.0, 10.0, 1001)
    table = np.linspace(10.0, 12.0, t.size)
    w = np.full(t.size, 0.5)
    m = stick_slip_metrics(t, w, table, np.zeros_like(t), stick_threshold=1.0)
    assert m["table_speed_rad_s"] == pytest.approx(11.0, rel=1e-12)
    assert m["stick_fraction"] == pytest.approx(1.0) and m["stick_threshold_rad_s"] == 1.0
    assert m["regime"] == "stick-slip"


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"bit_speed": np.array([1.0, np.nan, 1.0, 1.0])}, "bit_speed"),
        ({"tob": np.zeros(3)}, "tob"),
        ({"table_speed": np.ones(5)}, "table_speed"),
        ({"table_speed": np.inf}, "table_speed"),
        ({"t": np.array([0.0, 1.0, 1.0, 2.0])}, "t"),
        ({"t": np.array([0.0, 1.0, np.inf, 3.0])}, "t"),
        ({"window_s": 1.5}, "window_s"),
        ({"window_s": -1.0}, "window_s"),
        ({"stick_threshold": 0.0}, "stick_threshold"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = {"t": np.arange(4.0), "bit_speed": np.ones(4), "table_speed": 1.0, "tob": np.zeros(4)}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        stick_slip_metrics(**args)


def test_too_few_samples_raises():
    with pytest.raises(ValueError, match="t"):
        stick_slip_metrics([0.0, 1.0], [1.0, 1.0], 1.0, [0.0, 0.0])


def test_period_ignores_ripple_riding_on_the_slip_phase():
    # a 4 s stick-slip-like cycle plus a fast ripple that crosses the mean several times per
    # cycle (as the kf·x0 WOB ripple does): the period must stay the slow one
    t = np.linspace(0.0, 40.0, 40001)
    slow = 12.0 + 12.0 * np.sin(2 * np.pi * t / 4.0)
    ripple = 1.5 * np.sin(2 * np.pi * t / 0.3)
    m = stick_slip_metrics(t, slow + ripple, 11.5, np.zeros_like(t), window_s=40.0)
    assert m["period_s"] == pytest.approx(4.0, rel=0.02)
