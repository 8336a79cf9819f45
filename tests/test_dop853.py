"""The compiled DOP853 (dsfem.dynamics.schemes.dop853):

- its tables are SciPy's (Hairer's dop853.f);
- on a linear modal problem it matches the closed-form solution to its tolerance, at the step
  ends and in the dense output between them, and shows order 8 under step halving;
- on the 8-mode reduced transient it equals DOPRI5 at tight tolerance, is what
  method="implicit" runs for that basis, and a run in many chunks equals one call.
"""

from __future__ import annotations

import numpy as np
import pytest

from dsfem.dynamics.schemes import dop853
from dsfem.dynamics import integrate
from dsfem.dynamics import system
from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
from dsfem.analysis.transient import excitation

STICK_SLIP = ("torsional", "axial")


def test_tables_are_scipys():
    from scipy.integrate._ivp import dop853_coefficients as ref

    n = ref.N_STAGES
    assert (dop853.N_STAGES, dop853.N_STAGES_EXTENDED) == (n, ref.N_STAGES_EXTENDED)
    assert np.array_equal(dop853._C, ref.C)
    assert np.array_equal(dop853._A, ref.A)
    assert np.array_equal(dop853._B, ref.B)
    assert np.array_equal(dop853._E3, ref.E3)
    assert np.array_equal(dop853._E5, ref.E5)
    assert np.array_equal(dop853._D, ref.D)
    # order conditions a compiled table must keep: consistency and the weights' first moments
    assert np.allclose(dop853._A[:n, :n].sum(axis=1), dop853._C[:n], atol=1e-14)
    for q in range(8):
        assert dop853._B @ dop853._C[:n] ** q == pytest.approx(1.0 / (q + 1), abs=1e-14)


@pytest.fixture(scope="module")
def linear(paper):
    """A torsional-axial basis with the bit law and both couplings off: q̇ = Λq + c, each mode an
    oscillator with the closed-form solution q(t) = e^{Λt}(q0 + c/Λ) − c/Λ."""
    opts = DynamicsOptions(inertia_coupling=False, axial_bending=False, bit=False)
    dyn = Dynamics(paper, opts, modes=3, families=STICK_SLIP, static_correction=False)
    k = dyn.basis.k
    lam = dyn.basis.eigenvalues
    c = dyn.rhs(0.0, np.zeros(2 * k))
    c = c[:k] + 1j * c[k:]
    q0 = 1e-3 * (1.0 + 0.5j) * np.arange(1, k + 1)
    y0 = np.concatenate([q0.real, q0.imag])

    def exact(t):
        q = np.exp(np.outer(t, lam)) * (q0 + c / lam) - c / lam
        return np.hstack([q.real, q.imag])

    return dyn, y0, exact


def test_linear_oscillator_to_its_tolerance(linear):
    """20 s, 32 periods of the fastest mode (10.1 rad/s): the global error is the local
    tolerance accumulated over the steps, proportional to it (measured 58x rtol at 1e-6, 1e-9
    and 1e-12, DOPRI5 44x) and bounded by 100x; most outputs come from the dense output."""
    dyn, y0, exact = linear
    assert np.abs(dyn.basis.eigenvalues.imag).max() > 1.0  # oscillating modes, not a drift
    t = np.linspace(0.0, 20.0, 2001)
    scale = np.abs(exact(t)).max()
    errs = []
    for rtol in (1e-6, 1e-9):
        Y, stats, status = dop853.dop853(dyn.sys, y0, t, rtol, rtol * scale, 0.0, 1e300, 10**6,
                                     dyn.ws)
        assert status == system.STATUS_OK
        errs.append(np.abs(Y - exact(t)).max() / scale)
        assert errs[-1] < 100 * rtol, (rtol, errs[-1])
        assert stats[system.S_STEPS] < 0.25 * (t.size - 1)
    assert 0.3 < errs[0] / errs[1] / 1e3 < 3.0


def test_order_8_under_step_halving(linear):
    """Fixed steps (max_step, with a tolerance that accepts every step): the error at the end
    falls by 2^8 = 256 per halving."""
    dyn, y0, exact = linear
    omega = np.abs(dyn.basis.eigenvalues.imag).max()
    t_end = 10.0
    errs = []
    for steps in (40, 80):
        h = t_end / steps
        t = np.linspace(0.0, t_end, steps + 1)
        Y, stats, status = dop853.dop853(dyn.sys, y0, t, 1.0, 1.0, h, h, 10**6, dyn.ws)
        assert status == system.STATUS_OK and stats[system.S_REJECTED] == 0
        assert stats[system.S_STEPS] == steps
        errs.append(np.abs(Y[-1] - exact(t)[-1]).max())
    assert omega * t_end / 40 > 0.1  # steps large enough for the error to stand above round-off
    order = np.log2(errs[0] / errs[1])
    assert 7.5 < order < 8.6, (errs, order)


@pytest.fixture(scope="module")
def transient(paper):
    """The bench's case: 8-mode reduced paper model, initial-velocity excitation, both couplings
    on, the excitation's pattern at node 10 (bench/run.py, section 7), here without the static
    mode."""
    e0, ed0, force = excitation(paper, "initial-velocity")
    opts = DynamicsOptions(inertia_coupling=True, axial_bending=True, bit=False,
                           external_force=force)
    pattern = np.zeros(paper.n_dof)
    pattern[paper.dof(10, "v")] = 1.0
    dyn = Dynamics(paper, opts, modes=8, static_correction=False, load_patterns=[pattern])
    return dyn, e0, ed0, paper.dof(3, "v")


def test_reduced_transient_equals_dopri5(transient):
    dyn, e0, ed0, node3 = transient
    t = np.linspace(0.0, 20.0, 4001)
    a = dyn.run(t, e0, ed0, rtol=1e-10, atol=1e-13)
    b = dyn.run(t, e0, ed0, method="fast", rtol=1e-10, atol=1e-13)
    assert a.ok and b.ok
    assert a.stats["integrator"] == "dop853 (reduced model)"
    assert b.stats["integrator"] == "dopri5 (reduced model)"
    peak = np.abs(b.y[:, node3]).max()
    assert peak > 0
    # measured 6e-11 of the peak; and 4.2x fewer evaluations than DOPRI5
    assert np.abs(a.y[:, node3] - b.y[:, node3]).max() < 1e-8 * peak
    assert a.stats["rhs_evaluations"] < 0.5 * b.stats["rhs_evaluations"]


def test_chunked_run_equals_one_call(transient, monkeypatch):
    """Dynamics.run in chunks (the driver's ~50 output chunks, and then chunks of 3 steps that
    stop inside output intervals) against one uninterrupted call of dop853."""
    dyn, e0, ed0, node3 = transient
    t = np.linspace(0.0, 20.0, 4001)
    y0 = dyn.physical_to_state(e0, ed0)
    Y, stats, status = dop853.dop853(dyn.sys, y0, t, 1e-8, 1e-11, 0.0, 1e300, 10**6, dyn.ws)
    assert status == system.STATUS_OK
    one = dyn.state_to_physical(Y)[:, node3]
    peak = np.abs(one).max()
    chunked = dyn.run(t, e0, ed0, rtol=1e-8, atol=1e-11)
    assert chunked.ok
    # the cut steps at chunk ends cost a few steps, not one per chunk
    assert chunked.stats["steps"] <= stats[system.S_STEPS] + 4
    assert np.abs(chunked.y[:, node3] - one).max() < 1e-7 * peak
    monkeypatch.setattr(integrate, "CHUNK_WORK", 3 * dyn.state_size)
    seen = []
    many = dyn.run(t, e0, ed0, rtol=1e-8, atol=1e-11, progress=lambda tr, te: seen.append(tr))
    assert many.ok and len(seen) > 8
    assert np.abs(many.y[:, node3] - one).max() < 1e-7 * peak
