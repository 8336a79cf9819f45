"""The nonlinear axial–bending coupling against an exact solution: a beam whose ends cannot move
axially stiffens as it bends (membrane stretching), and its free vibration in the first mode is
the Duffing oscillator of Woinowsky-Krieger (J. Appl. Mech. 17, 1950).

The reference (docs/validation/duffing.md): a uniform pipe of length L, pinned at both ends with
both ends held axially, no gravity, not rotating. With the axial inertia neglected the axial
force is uniform, N = (EA/L) ∫ ½ w′² dx, and w = q(t) sin(πx/L) is an exact solution with

    q̈ + ω0² q + β q³ = 0,   β = ω0² / (4 r²),   r² = I/A (radius of gyration).

Released from rest at q(0) = A its period is exact: T = 4 K(m) / √(ω0² + βA²),
m = βA² / (2(ω0² + βA²)), K the complete elliptic integral of the first kind.

dsfem has the axial inertia and the finite-element discretisation of ½EA u′(v′² + w′²) +
⅛EA(v′² + w′²)²; the tests compare the period shift T/T0 − 1 (T0 = 2π/ω0 with ω0 the model's own
first bending frequency, so the linear element error cancels) and check that the error in the
shift falls at the rate of the element (order 2) with the mesh. Nothing here is a recorded dsfem
output.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.special import ellipk

from dsfem.dynamics.integrate import Dynamics
from dsfem.model.config import config_from_dict
from dsfem.model.drillstring import Model

LENGTH, OD, ID = 10.0, 0.127, 0.095  # m: the paper's drill pipe, 10 m between pins
RADIUS_OF_GYRATION = np.sqrt((OD**2 + ID**2) / 16.0)


def _pinned_pipe(elements: int) -> Model:
    return Model(config_from_dict({
        "title": "pinned-pinned pipe, ends held axially",
        "material": {"density": 7850.0, "youngs_modulus": 210e9, "shear_modulus": 80e9},
        "environment": {"gravity": 0.0, "mud_density": 0.0},
        "sections": [{"name": "pipe", "length": LENGTH, "outer_diameter": OD,
                      "inner_diameter": ID, "elements": elements}],
        "top": {"lateral": "pinned", "rpm": 0.0, "model": "constant_speed"},
        "bit": {"lateral": "pinned", "axial": "fixed", "wob": 0.0, "on_bottom": False}}))


def exact_period_ratio(amplitude: float, r: float = RADIUS_OF_GYRATION) -> float:
    """T(A)/T0 of q̈ + ω0² q + (ω0²/4r²) q³ = 0 released from rest at q = A (independent of ω0)."""
    b = amplitude**2 / (4.0 * r * r)  # βA²/ω0²
    m = b / (2.0 * (1.0 + b))
    return 4.0 * ellipk(m) / np.sqrt(1.0 + b) / (2.0 * np.pi)


def simulated_period_ratio(elements: int, amplitude: float) -> tuple[float, float]:
    """(T/T0, ω0): the model released from rest in its first bending mode with midspan
    deflection `amplitude` (m); T from the zero crossings of the midspan deflection over 1 s
    (about three periods), T0 from the model's linear eigenvalue. DOP853 at rtol 1e-10."""
    model = _pinned_pipe(elements)
    w2, phi = eigh(model.stiffness, model.mass)
    mid = model.dof(elements // 2 + 1, "v")
    v_rows = model.dof_names == "v"
    first = next(i for i in range(w2.size)
                 if np.isclose(abs(phi[mid, i]), np.abs(phi[v_rows, i]).max()))
    omega0 = float(np.sqrt(w2[first]))
    e0 = phi[:, first] / phi[mid, first] * amplitude
    t = np.linspace(0.0, 1.0, 10001)
    res = Dynamics(model).run(t, e0=e0, method="dop853", rtol=1e-10, atol=1e-13)
    assert res.ok, res.message
    v = res.e[:, mid]
    i = np.where(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]
    crossings = t[i] - v[i] * (t[i + 1] - t[i]) / (v[i + 1] - v[i])
    assert crossings.size >= 5
    period = 2.0 * np.mean(np.diff(crossings))
    return period * omega0 / (2.0 * np.pi), omega0


def test_exact_solution_reduces_to_the_harmonic_balance_at_small_amplitude():
    # T/T0 ≈ 1 − (3/8) βA²/ω0² = 1 − 3A²/(32 r²) for A ≪ r (Woinowsky-Krieger's first term)
    a = 0.05 * RADIUS_OF_GYRATION
    assert exact_period_ratio(a) - 1.0 == pytest.approx(-3.0 * a * a / (32.0 * RADIUS_OF_GYRATION**2),
                                                         rel=1e-2)
    assert exact_period_ratio(0.0) == pytest.approx(1.0, abs=1e-15)


def test_membrane_stiffening_matches_the_duffing_period_and_converges_at_order_two():
    amplitude = RADIUS_OF_GYRATION  # midspan deflection = r: the period falls by about 8 %
    shift_exact = exact_period_ratio(amplitude) - 1.0
    errors = {}
    for elements in (10, 20):
        ratio, _ = simulated_period_ratio(elements, amplitude)
        errors[elements] = abs((ratio - 1.0) - shift_exact) / abs(shift_exact)
    assert errors[20] < 5e-3, errors  # measured 0.36 % of the shift at 20 elements
    order = np.log2(errors[10] / errors[20])
    assert 1.7 < order < 2.3, (errors, order)  # measured 1.98
