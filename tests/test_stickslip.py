"""Self-excited stick-slip on the paper case (docs/theory/bit.md and metrics.md).

The paper case (24 elements, 140 DOF, 110 rpm, W0 = 100 kN, undamped) is simulated once at full
order and once reduced, 60 s each, and the stick-slip measures are taken over the last 20 s
(40-60 s; the start-up transient with its strong high-frequency ringing is over by ~15 s).
Steady drilling is shown with three damped 40 s runs. All runs are module-scoped fixtures.

The continuous friction law never holds the bit exactly still: near ω = 0 the torque follows
f(ω) ≈ (1 + α1)ω, so "stuck" means creeping below the stick threshold (0.1 rad/s by default),
and the bit even swings back slightly (down to −0.7 rad/s here).

Cycle times are taken here with hysteresis (a rising crossing of the middle of the speed range
counts only after the speed has been below the lower band edge), because the undamped string
rings at its higher torsional frequencies and the bit speed carries ripples of 1-2 rad/s.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from dsfem.analysis import stickslip
from dsfem.model.config import load_config
from dsfem.model.drillstring import Model
from conftest import PAPER as PAPER_TOML

DURATION_S, WINDOW_S = 60.0, 20.0
REDUCED_MODES = 16
# paper values (docs/theory/bit.md), restated here
MU_K, ALPHA1, ALPHA2, W0 = 0.04, 2.0, 1.0, 100e3
SUMMARY_KEYS = {
    "table_speed_rad_s", "bit_speed_min_rad_s", "bit_speed_max_rad_s", "bit_speed_mean_rad_s",
    "peak_ratio", "ssi", "ssi_peak_to_peak", "stick_fraction", "stick_threshold_rad_s", "period_s",
    "tob_mean_nm", "tob_min_nm", "tob_max_nm", "window_s", "model", "dof", "wall_time_s",
}


def friction(w):
    """f(ω) = tanh(ω) + α1 ω / (1 + α2 ω²)."""
    return np.tanh(w) + ALPHA1 * w / (1.0 + ALPHA2 * w * w)


def friction_slope(w):
    return 1.0 / np.cosh(w) ** 2 + ALPHA1 * (1.0 - ALPHA2 * w * w) / (1.0 + ALPHA2 * w * w) ** 2


def rpm_to_rad_s(rpm):
    return rpm * 2.0 * math.pi / 60.0


def cycle_starts(t, w, band=0.25):
    """Times of rising crossings of the middle of w's range, with hysteresis ±band·half-range."""
    mid, half = 0.5 * (w.max() + w.min()), 0.5 * (w.max() - w.min())
    lo, hi = mid - band * half, mid + band * half
    armed, times = False, []
    for i in range(1, t.size):
        armed = armed or w[i] < lo
        if armed and w[i - 1] < hi <= w[i]:
            times.append(t[i - 1] + (hi - w[i - 1]) / (w[i] - w[i - 1]) * (t[i] - t[i - 1]))
            armed = False
    return np.array(times)


def window(result, name):
    s = result.series
    keep = s["t_s"] >= s["t_s"][-1] - WINDOW_S
    return s["t_s"][keep], s[name][keep]


def cycles(result):
    t, w = window(result, "bit_speed_rad_s")
    return cycle_starts(t, w)


def whole_cycle_mean(result, name):
    """Time average of a series over the whole cycles inside the window."""
    starts = cycles(result)
    s = result.series
    keep = (s["t_s"] >= starts[0]) & (s["t_s"] <= starts[-1])
    t = s["t_s"][keep]
    return float(np.trapezoid(s[name][keep], t) / (t[-1] - t[0]))


# ------------------------------------------------------------------------------------ runs


@pytest.fixture(scope="module")
def paper_config():
    return load_config(PAPER_TOML)


@pytest.fixture(scope="module")
def paper_model(paper_config):
    model = Model(paper_config)
    assert (model.n_elements, model.n_dof) == (24, 140)
    return model


@pytest.fixture(scope="module")
def full_run(paper_model):
    # DOPRI5: the undamped paper case is not mesh-converged (docs/theory/damping.md) and the
    # implicit default's dissipation of its highest modes moves the metrics by a few % (same page);
    # the paper-figure checks and the reduced-vs-full comparison use DOPRI5
    r = stickslip.simulate(paper_model, duration=DURATION_S, window_s=WINDOW_S, method="fast")
    assert r.response.ok, r.response.message
    return r


@pytest.fixture(scope="module")
def reduced_run(paper_model):
    # the plain modal truncation (no residual static modes): what the claims below are about;
    # the static correction is measured on the damped case in tests/test_reduction.py
    r = stickslip.simulate(paper_model, duration=DURATION_S, window_s=WINDOW_S, modes=REDUCED_MODES,
                           static_correction=False)
    assert r.response.ok, r.response.message
    return r


@pytest.fixture(scope="module")
def damped_runs(paper_config):
    """40 s each: (table rpm, mud torsional damping N m s/rad per m) -> result."""
    out = {}
    for rpm, c in ((300.0, 0.5), (110.0, 0.5), (110.0, 2.0)):
        model = Model(paper_config.with_top(rpm=rpm).with_damping(mud_torsional=c))
        r = stickslip.simulate(model, duration=40.0, window_s=WINDOW_S)
        assert r.response.ok, r.response.message
        out[rpm, c] = r
    return out


# ------------------------------------------------------------------------------ stick-slip


def test_paper_case_reaches_stick_slip(full_run):
    """Over 40-60 s the bit nearly stops and then overshoots to a few times the table speed.

    Measured: bit speed −0.67 … 26.7 rad/s at Ω = 11.52 rad/s, peak_ratio 2.32 (the paper says
    about 3), stick_fraction 0.018, period_s 3.86 s, mean TOB 4512 N m against μk·W0·f(Ω) =
    4689 N m.

    The mean TOB need not equal the steady value μk·W0·f(Ω): TOB = μk·WOB(t)·f(ω_b(t)) and f is
    nonlinear, so the mean of f over the cycle (1.07 here) is not f of the mean speed (1.17);
    WOB = W0 + kf·x0·sin(φ_b) does not average to W0 either (107 kN here: the bit lingers at
    the angles where it sticks, and kf·x0 = 25 kN), and the 20 s window is not a whole number of
    cycles. What does hold over whole cycles, and is checked: the mean bit speed equals the table
    speed (the twist stays bounded) and the mean torque at the top equals the mean TOB (angular
    momentum balance).
    """
    m = full_run.metrics
    omega = rpm_to_rad_s(110.0)
    assert m["table_speed_rad_s"] == pytest.approx(omega, rel=1e-12)
    assert m["window_s"] == pytest.approx(WINDOW_S)
    assert m["bit_speed_min_rad_s"] < 0.1 * omega
    assert m["stick_fraction"] > 0.0 and m["stick_slip"] is True and m["regime"] == "stick-slip"
    assert 1.8 <= m["peak_ratio"] <= 4.0, m["peak_ratio"]
    assert m["peak_ratio"] == pytest.approx(m["bit_speed_max_rad_s"] / omega)
    assert np.isfinite(m["period_s"]) and m["period_s"] > 0
    steady_tob = MU_K * W0 * friction(omega)
    assert steady_tob == pytest.approx(4689.3, abs=0.5)
    assert abs(m["tob_mean_nm"] / steady_tob - 1.0) < 0.15, m["tob_mean_nm"]
    # a limit cycle: at least 4 whole cycles in the window, of nearly equal length
    starts = cycles(full_run)
    assert starts.size >= 5
    periods = np.diff(starts)
    assert 2.0 < periods.mean() < 8.0 and periods.std() < 0.05 * periods.mean(), periods
    # over whole cycles: mean bit speed = table speed, mean top torque = mean TOB
    assert whole_cycle_mean(full_run, "bit_speed_rad_s") == pytest.approx(omega, rel=0.01)
    surface = whole_cycle_mean(full_run, "surface_torque_nm")
    assert surface == pytest.approx(whole_cycle_mean(full_run, "tob_nm"), rel=0.03)


def test_period_metric_is_the_limit_cycle_period(full_run):
    """metrics.period_s is the stick-slip cycle, not the ripple: 3.86 s (median, crossings of
    the mean) against 3.80 s here (mean, crossings of the middle of the range), cycles 3.78-3.83 s.
    Before the crossing detector had hysteresis, the ripple of the undamped string's higher
    torsional modes added crossings and the paper case reported 1.73 s."""
    cycle = np.diff(cycles(full_run)).mean()
    assert full_run.metrics["period_s"] == pytest.approx(cycle, rel=0.05)


# ------------------------------------------------------------------------- steady drilling


def test_friction_slope_small_at_300_rpm():
    """The velocity weakening that feeds stick-slip is the bit 'damping' μk·W0·f′(Ω) < 0 about
    steady drilling (docs/theory/control.md): −58.9 N m s/rad at 110 rpm, −8.1 at 300 rpm (7x
    weaker).
    f′ checked against a central difference of f."""
    slopes = {}
    for rpm in (110.0, 300.0):
        w = rpm_to_rad_s(rpm)
        fd = (friction(w + 1e-6) - friction(w - 1e-6)) / 2e-6
        assert friction_slope(w) == pytest.approx(fd, rel=1e-6)
        slopes[rpm] = MU_K * W0 * friction_slope(w)
    assert slopes[110.0] == pytest.approx(-58.94, abs=0.01)
    assert -10.0 < slopes[300.0] < 0.0
    assert slopes[110.0] / slopes[300.0] > 7.0


def assert_steady(result, omega, ssi_max):
    m = result.metrics
    assert m["stick_fraction"] == 0.0 and m["stick_slip"] is False
    assert m["regime"] == "steady", m["regime"]
    assert m["ssi"] < ssi_max, m["ssi"]
    assert m["bit_speed_min_rad_s"] > 0.9 * omega
    assert m["table_speed_rad_s"] == pytest.approx(omega, rel=1e-12)
    assert m["bit_speed_mean_rad_s"] == pytest.approx(omega, rel=0.005)
    # steady drilling: the mean TOB is the steady value μk·W0·f(Ω) (the WOB ripple averages out)
    assert m["tob_mean_nm"] == pytest.approx(MU_K * W0 * friction(omega), rel=0.01)


def test_raising_table_speed_gives_steady_drilling(damped_runs):
    """With the same light mud damping (0.5 N m s/rad per m), 110 rpm still sticks
    (stick_fraction 0.028) while 300 rpm drills steadily (SSI 0.003 over 20-40 s): the weaker
    velocity weakening at 300 rpm is outweighed by the damping, at 110 rpm it is not. Without any
    damping nothing would make transients die out (see the slow test below)."""
    slow = damped_runs[110.0, 0.5].metrics
    assert slow["regime"] == "stick-slip" and slow["stick_fraction"] > 0.0
    assert_steady(damped_runs[300.0, 0.5], rpm_to_rad_s(300.0), ssi_max=0.02)


def test_damping_gives_steady_drilling(damped_runs):
    """Enough mud damping at the paper's 110 rpm (2 N m s/rad per m) gives steady drilling: SSI
    0.019, the remaining ripple being the response to the WOB fluctuation kf·x0·sin(φ_b)
    (TOB ±1170 N m at the table frequency)."""
    r = damped_runs[110.0, 2.0]
    assert_steady(r, rpm_to_rad_s(110.0), ssi_max=0.05)
    assert r.metrics["tob_max_nm"] - r.metrics["tob_min_nm"] > 1000.0  # forced by the WOB ripple


@pytest.mark.slow
def test_undamped_300_rpm_does_not_stick_but_oscillates(paper_config):
    """300 rpm without damping: the bit never sticks (its speed stays above 2/3 of the table's),
    but with nothing to damp the start-up waves and a (weakly) negative friction slope the
    torsional oscillation persists (measured SSI 0.30 over 20-40 s): "torsional oscillation"."""
    model = Model(paper_config.with_top(rpm=300.0))
    r = stickslip.simulate(model, duration=40.0, window_s=WINDOW_S)
    m = r.metrics
    assert m["stick_fraction"] == 0.0 and m["bit_speed_min_rad_s"] > 0.5 * rpm_to_rad_s(300.0)
    assert m["regime"] == "torsional oscillation" and m["ssi"] > 0.1


# ---------------------------------------------------------------------------- reduced model


def test_reduced_model_reproduces_full_metrics(full_run, reduced_run):
    """16 torsional + axial complex modes (32 states) against the 140-DOF model, 40-60 s.

    Measured full / reduced: period_s 3.856 / 3.844 s (−0.3 %), mean bit speed 12.11 / 12.08
    rad/s (−0.3 %), mean TOB 4512 / 4516 N m (+0.1 %), peak ratio 2.321 / 2.304 (−0.8 %), SSI
    1.131 / 1.117 (−1.3 %), max TOB 9057 / 9031 N m. These are asserted within a few per cent;
    the period also as the mean cycle of an independent hysteresis detector (3.80 / 3.81 s).

    Looser, and why: the minimum bit speed (−0.67 / −0.45 rad/s), the stick fraction (0.018 /
    0.025) and the minimum TOB (−7422 / −5626 N m) are set by the brief backward swing at the end
    of each slip phase, where the high-frequency torsional ringing that the reduced model
    truncates decides how far the bit overshoots; f′(0) = 1 + α1 = 3 turns a 0.2 rad/s difference
    in that overshoot into ~2000 N m of TOB. Asserted: the minimum speeds agree within 5 % of the
    table speed, both models stick with stick fractions within a factor 2, and the minimum TOB
    within 35 %.
    """
    full, red = full_run.metrics, reduced_run.metrics
    assert red["regime"] == "stick-slip"
    assert reduced_run.response.reduced_modes == REDUCED_MODES
    summary = reduced_run.summary()
    assert summary["dof"] == REDUCED_MODES and summary["model"] == "reduced"
    for key, rel in (("period_s", 0.02), ("bit_speed_mean_rad_s", 0.01), ("tob_mean_nm", 0.01),
                     ("peak_ratio", 0.03), ("bit_speed_max_rad_s", 0.03), ("ssi", 0.05),
                     ("tob_max_nm", 0.03)):
        assert red[key] == pytest.approx(full[key], rel=rel), (key, full[key], red[key])
    cycle_full, cycle_red = np.diff(cycles(full_run)).mean(), np.diff(cycles(reduced_run)).mean()
    assert cycle_red == pytest.approx(cycle_full, rel=0.02)
    omega = full["table_speed_rad_s"]
    assert abs(red["bit_speed_min_rad_s"] - full["bit_speed_min_rad_s"]) < 0.05 * omega
    assert full["stick_fraction"] > 0 and red["stick_fraction"] > 0
    assert 0.5 < red["stick_fraction"] / full["stick_fraction"] < 2.0
    assert full["tob_min_nm"] < 0 and red["tob_min_nm"] < 0
    assert red["tob_min_nm"] == pytest.approx(full["tob_min_nm"], rel=0.35)


@pytest.mark.slow
@pytest.mark.parametrize("modes", [8, 12, 20])
def test_reduced_model_metrics_for_other_mode_counts(full_run, paper_model, modes):
    """The robust metrics stay within a few per cent for 8-20 modes too (measured: mean TOB
    within 0.1 %, mean bit speed 0.3 %, peak ratio 1.7 %, SSI 2.9 %, period_s 1.3 %)."""
    r = stickslip.simulate(paper_model, duration=DURATION_S, window_s=WINDOW_S, modes=modes,
                           static_correction=False)
    full, red = full_run.metrics, r.metrics
    assert red["regime"] == "stick-slip"
    for key, rel in (("period_s", 0.02), ("bit_speed_mean_rad_s", 0.01), ("tob_mean_nm", 0.01),
                     ("peak_ratio", 0.03), ("ssi", 0.05)):
        assert red[key] == pytest.approx(full[key], rel=rel), (key, full[key], red[key])
    assert np.diff(cycles(r)).mean() == pytest.approx(np.diff(cycles(full_run)).mean(), rel=0.02)


# ------------------------------------------------------------------------------------ output


def test_write_outputs(full_run, tmp_path):
    paths = full_run.write(tmp_path)
    names = [c[0] for c in stickslip.COLUMNS]
    csv = tmp_path / "timeseries.csv"
    assert paths[0] == csv and paths[1] == tmp_path / "timeseries.columns.txt"
    header = csv.read_text().splitlines()[0]
    assert header.split(",") == names
    assert names[:5] == ["t_s", "table_speed_rad_s", "speed_200m_above_bit_rad_s",
                         "bit_speed_rad_s", "tob_nm"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == (full_run.series["t_s"].size, len(names))
    for j, name in enumerate(names):
        assert np.allclose(data[:, j], full_run.series[name], rtol=1e-8, atol=1e-12), name
    # every column documented with its unit
    doc = (tmp_path / "timeseries.columns.txt").read_text()
    for name, unit, _ in stickslip.COLUMNS:
        assert f"{name} [{unit}]" in doc

    summary = json.loads((tmp_path / "summary.json").read_text())
    assert paths[2] == tmp_path / "summary.json"
    assert SUMMARY_KEYS <= set(summary), SUMMARY_KEYS - set(summary)
    for key in SUMMARY_KEYS - {"model", "dof", "wall_time_s"}:
        assert summary[key] == pytest.approx(full_run.metrics[key], rel=1e-12), key
    assert summary["model"] == "full" and summary["dof"] == 140
    assert summary["window_s"] == pytest.approx(WINDOW_S)
    assert summary["wall_time_s"] > 0

    assert paths[-1] == tmp_path / "manifest.json"  # what it wrote, for the report page
    figures = {p.stem: p for p in paths[3:-1]}
    assert {"fig12_table_speed", "fig13_speed_200m_above_bit", "fig14_bit_speed",
            "fig15_torque_on_bit", "fig16_phase_plane"} <= set(figures)
    for path in figures.values():
        path = Path(path)
        assert path.parent == tmp_path and path.suffix == ".png"
        blob = path.read_bytes()
        assert blob[:8] == b"\x89PNG\r\n\x1a\n" and len(blob) > 5000
