import math

import numpy as np
import pytest
from numba import njit

from dsfem.laws.bit import (
    LAW_DETOURNAY,
    LAW_KARNOPP,
    LAW_PAPER,
    describe_law,
    friction_slope,
    pack_law,
    torque_on_bit,
    weight_on_bit,
)


def f_paper(w, a1=2.0, a2=1.0):
    """Paper friction law written out by hand (docs/theory/bit.md)."""
    return math.tanh(w) + a1 * w / (1.0 + a2 * w * w)


def central_difference(law, params, wob, omega, h=1e-6):
    up = torque_on_bit(law, params, wob, omega + h, 0.0)[0]
    down = torque_on_bit(law, params, wob, omega - h, 0.0)[0]
    return (up - down) / (2.0 * h)


UNIT_PAPER = pack_law("paper", {"mu_k": 1.0})[1]  # TOB = WOB*f with WOB = 1


# ---------------------------------------------------------------- paper law
def test_paper_friction_values():
    assert torque_on_bit(LAW_PAPER, UNIT_PAPER, 1.0, 0.0, 0.0) == (0.0, 3.0)  # f(0)=0, f'(0)=1+alpha1
    for w in (0.5, 1.4, 10.0):
        assert torque_on_bit(LAW_PAPER, UNIT_PAPER, 1.0, w, 0.0)[0] == pytest.approx(f_paper(w), rel=1e-14)
    # hand numbers: f(0.5) = tanh(0.5) + 1/1.25
    assert f_paper(0.5) == pytest.approx(0.46211715726 + 0.8, rel=1e-10)


def test_paper_tob_scales_with_mu_k_and_wob():
    law, params = pack_law("paper", {})
    wob = 100e3
    tob, slope = torque_on_bit(law, params, wob, 11.52, 0.0)
    assert tob == pytest.approx(0.04 * wob * f_paper(11.52), rel=1e-14)
    assert 0.04 * wob * 1.0 < tob < 0.04 * wob * 1.2  # about 4.7 kN m in slip (paper: ~5000)
    assert slope < 0.0  # velocity weakening at the table speed


@pytest.mark.parametrize("omega", [0.05, 0.7, 1.4, 2.5, 11.52, -3.0])
def test_paper_slope_matches_finite_difference(omega):
    law, params = pack_law("paper", {"alpha1": 1.7, "alpha2": 0.8})
    wob = 9e4
    slope = torque_on_bit(law, params, wob, omega, 0.0)[1]
    assert slope == pytest.approx(central_difference(law, params, wob, omega), rel=1e-6)
    assert friction_slope(law, params, wob, omega) == slope


def test_paper_peak_and_high_speed_limit():
    grid = np.linspace(0.0, 5.0, 50001)
    f = np.array([torque_on_bit(LAW_PAPER, UNIT_PAPER, 1.0, w, 0.0)[0] for w in grid])
    assert f.max() == pytest.approx(1.83, abs=0.01)
    assert grid[f.argmax()] == pytest.approx(1.4, abs=0.1)
    # velocity weakening beyond the peak: the stability slope is negative there
    assert friction_slope(LAW_PAPER, UNIT_PAPER, 1.0, 3.0) < 0.0
    for w in (50.0, 200.0):
        tail = torque_on_bit(LAW_PAPER, UNIT_PAPER, 1.0, w, 0.0)[0] - 1.0
        assert tail == pytest.approx(2.0 / w, rel=1e-3)  # alpha1/(alpha2*omega)


def test_paper_odd_symmetry():
    law, params = pack_law("paper", {"mu_k": 0.05, "alpha1": 3.0, "alpha2": 0.5})
    for w in (0.3, 1.0, 4.0, 20.0):
        tob_p, slope_p = torque_on_bit(law, params, 1e5, w, 0.0)
        tob_m, slope_m = torque_on_bit(law, params, 1e5, -w, 0.0)
        assert tob_m == pytest.approx(-tob_p, rel=1e-15)
        assert slope_m == pytest.approx(slope_p, rel=1e-15)


# ---------------------------------------------------------------- karnopp law
KARNOPP = {"mu_static": 0.08, "mu_kinetic": 0.05, "stribeck_speed": 2.0, "stick_band": 0.01}


def test_karnopp_stuck_bit_is_held():
    law, params = pack_law("karnopp", KARNOPP)
    wob = 1e5  # breakaway torque mu_s*WOB = 8000 N m
    for omega in (0.0, 0.005, -0.01):
        for hold in (0.0, 3000.0, -7999.0):
            assert torque_on_bit(law, params, wob, omega, hold) == (hold, 0.0)
        assert torque_on_bit(law, params, wob, omega, 12000.0) == (pytest.approx(8000.0), 0.0)
        assert torque_on_bit(law, params, wob, omega, -9000.0) == (pytest.approx(-8000.0), 0.0)
    assert friction_slope(law, params, wob, 0.0) == 0.0


def test_karnopp_stribeck_values():
    law, params = pack_law("karnopp", KARNOPP)
    wob = 1e5
    tob = torque_on_bit(law, params, wob, 2.0, 1e9)[0]  # omega = stribeck_speed; hold ignored
    assert tob == pytest.approx(wob * (0.05 + 0.03 / math.e), rel=1e-14)
    assert torque_on_bit(law, params, wob, -2.0, 0.0)[0] == pytest.approx(-tob, rel=1e-15)
    assert torque_on_bit(law, params, wob, 100.0, 0.0)[0] == pytest.approx(0.05 * wob, rel=1e-12)
    # just outside the band the friction is close to static
    assert torque_on_bit(law, params, wob, 0.0101, 0.0)[0] == pytest.approx(0.08 * wob, rel=2e-3)


@pytest.mark.parametrize("omega", [0.05, 1.0, 2.0, 7.0, -1.5])
def test_karnopp_slope_matches_finite_difference(omega):
    law, params = pack_law("karnopp", KARNOPP)
    slope = torque_on_bit(law, params, 1e5, omega, 0.0)[1]
    assert slope < 0.0
    assert slope == pytest.approx(central_difference(law, params, 1e5, omega), rel=1e-6)


# ---------------------------------------------------------------- detournay law
def detournay_hand(wob, omega, a=0.108, eps=60e6, mu=0.6, gamma=1.0, zeta=0.6, v=0.01, d_max=0.005, v_reg=0.1):
    d = min(2.0 * math.pi * v / abs(omega), d_max)
    t_cut = 0.5 * a**2 * eps * d
    w_fric = max(wob - a * zeta * eps * d, 0.0)
    return (t_cut + 0.5 * a * mu * gamma * w_fric) * math.tanh(omega / v_reg)


def test_detournay_capped_and_uncapped_depth():
    law, params = pack_law("detournay", {})
    wob = 1e5
    # omega = 10: 2*pi*0.01/10 = 6.28 mm > 5 mm, capped: Tc = 1749.6, Wc = 19440, Tf = 0.0324*80560
    capped = 0.5 * 0.108**2 * 60e6 * 0.005 + 0.5 * 0.108 * 0.6 * (wob - 0.108 * 0.6 * 60e6 * 0.005)
    assert capped == pytest.approx(1749.6 + 2610.144, rel=1e-12)
    assert torque_on_bit(law, params, wob, 10.0, 0.0)[0] == pytest.approx(capped * math.tanh(100.0), rel=1e-12)
    assert torque_on_bit(law, params, wob, 10.0, 0.0)[0] == pytest.approx(detournay_hand(wob, 10.0), rel=1e-12)
    # omega = 20: d = pi mm, not capped
    d = math.pi * 1e-3
    uncapped = 0.5 * 0.108**2 * 60e6 * d + 0.0324 * (wob - 3888.0e3 * d)
    assert torque_on_bit(law, params, wob, 20.0, 0.0)[0] == pytest.approx(uncapped, rel=1e-12)
    assert torque_on_bit(law, params, wob, -20.0, 0.0)[0] == pytest.approx(-uncapped, rel=1e-12)


def test_detournay_friction_weight_clipped_at_zero():
    law, params = pack_law("detournay", {})
    wob = 5e3  # below the cutting weight Wc = 19440 N at d = 5 mm: pure cutting
    tob, slope = torque_on_bit(law, params, wob, 10.0, 0.0)
    assert tob == pytest.approx(1749.6 * math.tanh(100.0), rel=1e-12)
    assert tob == pytest.approx(detournay_hand(wob, 10.0), rel=1e-12)
    assert slope == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("wob,omega", [(1e5, 15.0), (1e5, 40.0), (1e5, 0.3), (1e5, -25.0), (5e3, 30.0), (1e5, 8.0)])
def test_detournay_slope_matches_finite_difference(wob, omega):
    law, params = pack_law("detournay", {})
    slope = friction_slope(law, params, wob, omega)
    expected = (detournay_hand(wob, omega + 1e-6) - detournay_hand(wob, omega - 1e-6)) / 2e-6
    assert slope == pytest.approx(expected, rel=1e-6, abs=1e-6)
    assert slope == pytest.approx(central_difference(law, params, wob, omega), rel=1e-6, abs=1e-6)


# ---------------------------------------------------------------- weight on bit, packing
def test_weight_on_bit():
    w0, kf, x0 = 100e3, 25e6, 1e-3
    assert weight_on_bit(w0, kf, x0, 0.0) == w0
    assert weight_on_bit(w0, kf, x0, math.pi / 2) == pytest.approx(125e3, rel=1e-15)
    assert weight_on_bit(w0, kf, x0, -math.pi / 2) == pytest.approx(75e3, rel=1e-15)


def test_pack_law_defaults_and_order():
    law, params = pack_law("paper", {})
    assert law == LAW_PAPER == 0 and params.dtype == np.float64
    np.testing.assert_array_equal(params, [0.04, 2.0, 1.0])
    law, params = pack_law("Karnopp", {"stick_band": 0.02})
    assert law == LAW_KARNOPP == 1
    np.testing.assert_array_equal(params, [0.06, 0.04, 1.0, 0.02])
    law, params = pack_law("detournay", None)
    assert law == LAW_DETOURNAY == 2
    np.testing.assert_array_equal(params, [0.108, 60e6, 0.6, 1.0, 0.6, 0.01, 0.005, 0.1])


@pytest.mark.parametrize(
    "law,params,match",
    [
        ("paper", {"mu_s": 0.1}, "mu_s"),
        ("paper", {"mu_k": 0.0}, "mu_k.*> 0"),
        ("paper", {"alpha2": -1.0}, "alpha2.*>= 0"),
        ("karnopp", {"stribeck_speed": -1.0}, "stribeck_speed.*> 0"),
        ("karnopp", {"mu_kinetic": 0.1}, "mu_kinetic"),
        ("detournay", {"max_depth_of_cut": float("nan")}, "max_depth_of_cut"),
        ("coulomb", {}, "coulomb"),
    ],
)
def test_pack_law_rejects_bad_input(law, params, match):
    with pytest.raises(ValueError, match=match):
        pack_law(law, params)


def test_describe_law():
    info = describe_law(*pack_law("karnopp", {"mu_static": 0.1}))
    assert info == {"law": "karnopp", "law_id": 1,
                    "params": {"mu_static": 0.1, "mu_kinetic": 0.04, "stribeck_speed": 1.0, "stick_band": 1e-3}}
    with pytest.raises(ValueError, match="params"):
        describe_law(LAW_PAPER, np.zeros(4))


def test_callable_from_compiled_code():
    @njit
    def tob_at(law, params, phi, omega):
        wob = weight_on_bit(1e5, 25e6, 1e-3, phi)
        return torque_on_bit(law, params, wob, omega, 0.0)[0]

    for name in ("paper", "karnopp", "detournay"):
        law, params = pack_law(name, {})
        wob = weight_on_bit(1e5, 25e6, 1e-3, 0.3)
        assert tob_at(law, params, 0.3, 5.0) == torque_on_bit(law, params, wob, 5.0, 0.0)[0]
