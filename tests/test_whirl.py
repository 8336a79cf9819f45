"""Whirl classification and shock metrics (dsfem.analysis.whirl) on orbits whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from dsfem.analysis.whirl import classify_whirl, shock_metrics

T = np.linspace(0.0, 20.0, 4001)  # 20 s at 200 Hz: 0.05 Hz resolution


@pytest.mark.parametrize("f_hz", [0.7, 3.0, -0.7, -3.0])
def test_circular_orbit_sense_and_frequency(f_hz):
    """z = r e^{2πi f t} about a static offset on the low side (+v): forward for f > 0."""
    r = 0.01
    v = 0.04 + r * np.cos(2 * np.pi * f_hz * T)
    w = r * np.sin(2 * np.pi * f_hz * T)
    res = classify_whirl(T, v, w, clearance=0.05)
    assert res.kind == ("forward" if f_hz > 0 else "backward")
    assert res.frequency_hz == pytest.approx(f_hz, abs=0.05)  # one bin
    assert res.rms_radius_m == pytest.approx(r, rel=1e-2)


def test_elliptic_orbit_follows_its_larger_circle():
    """An ellipse is a forward circle plus a smaller backward one: the larger decides."""
    a = 2 * np.pi * 1.5 * T
    v = 0.010 * np.cos(a) + 0.004 * np.cos(-a)
    w = 0.010 * np.sin(a) + 0.004 * np.sin(-a)
    res = classify_whirl(T, v, w, clearance=0.05)
    assert res.kind == "forward"
    assert res.forward_share == pytest.approx(0.01**2 / (0.01**2 + 0.004**2), abs=0.02)
    back = classify_whirl(T, v, -w, clearance=0.05)  # the mirror image whirls the other way
    assert back.kind == "backward" and back.frequency_hz == pytest.approx(-1.5, abs=0.05)


def test_still_node_and_a_planar_oscillation():
    res = classify_whirl(T, 0.04 + 1e-8 * np.cos(T), np.zeros_like(T), clearance=0.05)
    assert res.kind == "none" and res.frequency_hz == 0.0
    # a straight-line (planar) vibration is half forward, half backward: no sense dominates
    planar = classify_whirl(T, 0.01 * np.cos(2 * np.pi * 2.0 * T), np.zeros_like(T), clearance=0.05)
    assert planar.kind == "chaotic" and planar.forward_share == pytest.approx(0.5, abs=0.01)


def test_broadband_orbit_is_chaotic():
    rng = np.random.default_rng(3)
    v, w = rng.normal(size=(2, T.size)) * 0.01
    res = classify_whirl(T, v, w, clearance=0.05)
    assert res.kind == "chaotic" and res.dominant_share < 0.05


def test_wandering_backward_whirl_reports_its_mean_rate():
    """A whirl whose rate swings between −3 and −7 Hz (a collar rolling on the wall while the
    torsion oscillates) is backward, at its mean rate −5 Hz, though no single line dominates."""
    rate = -2 * np.pi * (5.0 + 2.0 * np.sin(2 * np.pi * 0.9 * T))
    angle = np.cumsum(rate) * (T[1] - T[0])
    res = classify_whirl(T, 0.04 * np.cos(angle), 0.04 * np.sin(angle), clearance=0.041)
    assert res.kind == "backward" and res.dominant_share < 0.5
    assert res.frequency_hz == pytest.approx(-5.0, rel=1e-2)


def test_bad_samples_rejected():
    with pytest.raises(ValueError, match="uniformly spaced"):
        classify_whirl(np.r_[0.0, 0.1, 0.3, np.arange(1, 10)], *np.zeros((2, 12)))
    with pytest.raises(ValueError, match="length"):
        classify_whirl(T[:5], T[:5], T[:5])


def test_shock_metrics_of_a_known_contact_history():
    """Contact during the first 0.25 s of each second, peak 2 kN: 10 impacts in 10 s."""
    t = np.linspace(0.0, 10.0, 10001)
    phase = t % 1.0
    n = np.where((phase > 0.0) & (phase < 0.25), 2000.0 * np.sin(np.pi * phase / 0.25), 0.0)
    s = shock_metrics(t, n)
    assert s.max_contact_force_n == pytest.approx(2000.0, rel=1e-4)
    assert s.contact_fraction == pytest.approx(0.25, abs=2e-3)
    assert s.impacts_per_s == pytest.approx(1.0)
    assert shock_metrics(t, np.zeros_like(t)).to_dict() == {
        "contact_fraction": 0.0, "max_contact_force_n": 0.0, "impacts_per_s": 0.0}


def test_string_impacts_count_contact_patches_not_nodes():
    """A blow that touches three neighbouring nodes at once is one impact; a node flickering at
    the edge of a patch already in contact is none; two separate patches appearing are two."""
    from dsfem.analysis.whirl import count_patch_impacts

    F, T_ = False, True
    history = np.array([
        [F, F, F, F, F, F],
        [F, T_, T_, T_, F, F],   # one blow over nodes 2-4
        [F, T_, T_, F, F, F],
        [F, T_, T_, T_, F, F],   # the patch's edge flickers: not a new blow
        [F, F, F, F, F, F],
        [T_, F, F, F, T_, T_],   # two new patches
    ])
    assert count_patch_impacts(history) == 3
    assert count_patch_impacts(history[:1]) == 0
