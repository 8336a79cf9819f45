"""Linear stability of steady drilling (docs/theory/control.md), against an independent
eigen-solution."""

from pathlib import Path

import numpy as np
import pytest

import dsfem
from dsfem.analysis.stability import stability_map, torsional_subsystem
from conftest import PAPER



def paper_f_slope(w, a1=2.0, a2=1.0):
    return 1.0 / np.cosh(w) ** 2 + a1 * (1 - a2 * w**2) / (1 + a2 * w**2) ** 2


def test_bit_damping_sign_decides_stability_of_the_undamped_string(paper):
    # undamped structure: any negative bit damping destabilises, positive damping stabilises
    w_low, w_high = 0.3, 11.52  # rad/s: f' > 0 at 0.3 rad/s, f' < 0 at the table speed
    assert paper_f_slope(w_low) > 0 > paper_f_slope(w_high)
    res = stability_map(paper, [100e3], [w_low * 60 / (2 * np.pi), w_high * 60 / (2 * np.pi)])
    assert res.growth_rate[0, 0] < 0 < res.growth_rate[0, 1]
    assert res.damping_ratio[0, 1] < 0


def test_growth_rate_matches_a_direct_quadratic_eigenproblem(paper):
    M, K, C, bit, _ = torsional_subsystem(paper)
    omega = 110 * 2 * np.pi / 60
    cb = 0.04 * 100e3 * paper_f_slope(omega)
    Cb = C.copy()
    Cb[bit, bit] += cb
    # independent route: generalized eigenproblem of the first-order form A z' = B z
    n = M.shape[0]
    import scipy.linalg as sla

    A = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    B = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -Cb]])
    lam = sla.eigvals(B, A)
    k = np.argmax(lam.real)
    res = stability_map(paper, [100e3], [110.0])
    assert res.growth_rate[0, 0] == pytest.approx(lam[k].real, rel=1e-8, abs=1e-12)
    assert res.frequency_hz[0, 0] == pytest.approx(abs(lam[k].imag) / (2 * np.pi), rel=1e-8)


def test_mud_damping_stabilises_high_speed_not_low(paper):
    damped = dsfem.model.drillstring.Model(paper.config.with_damping(mud_torsional=5.0))
    res = stability_map(damped, [100e3], [30.0, 300.0])
    # the velocity-weakening slope falls off as 1/ω² at high speed: damping wins there first
    assert res.growth_rate[0, 1] < 0 < res.growth_rate[0, 0]


@pytest.mark.parametrize("wob,rpm", [([-1.0], [100.0]), ([1e5], [0.0]), ([np.nan], [100.0])])
def test_bad_ranges_rejected(paper, wob, rpm):
    with pytest.raises(ValueError, match="wob|rpm"):
        stability_map(paper, wob, rpm)


def test_undamped_least_stable_mode_is_a_mesh_artefact(paper):
    """docs/theory/damping.md: undamped, the least stable mode is the
    highest bit-local torsional mode of the mesh. Halving the elements doubles its frequency
    (46 -> 100 -> 205 Hz measured) and its growth does not fall (5.20 -> 5.85 -> 6.34 /s at
    150 kN, 30 rpm; below the buckling WOB of 170.6 kN): it belongs to the discretisation, not
    to the string."""
    from dsfem.model.config import config_from_dict

    d = paper.config.to_dict()
    growth, freq = [], []
    for k in (1, 2, 4):
        fine = config_from_dict({**d, "sections": [{**s, "elements": s["elements"] * k}
                                                   for s in d["sections"]]})
        r = stability_map(dsfem.model.drillstring.Model(fine), [150e3], [30.0])
        growth.append(r.growth_rate[0, 0])
        freq.append(r.frequency_hz[0, 0])
    assert freq[0] > 40 and freq[1] / freq[0] > 1.9 and freq[2] / freq[1] > 1.9, freq
    assert growth[0] > 1 and growth[2] > growth[1] > growth[0], growth
