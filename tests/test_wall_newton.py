"""generalized-α with the string on the wall (docs/theory/integrators.md, "A string on the
wall"): the Newton of the smooth forces (extrapolated predictor, the stop on the measured
contraction) must cut the iterations of a contact run without moving its answer beyond the
tolerance: both iterations are
measured against the same tight reference, on examples/bha_whirl.toml (the string lying on the
low side of a 2° hole, its collar rocked by an imbalance)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import EXAMPLES
from dsfem.analysis.stickslip import simulate
from dsfem.dynamics.integrate import Dynamics
from dsfem.model.config import load_config
from dsfem.model.drillstring import Model

DURATION = 0.5


@pytest.fixture(scope="module")
def runs():
    model = Model(load_config(EXAMPLES / "bha_whirl.toml"))
    out = {}
    try:
        for label, wall_newton, rtol in (("reference", False, 1e-8), ("iterate", False, None),
                                         ("wall", True, None)):
            Dynamics.contact_newton = wall_newton
            out[label] = simulate(model, DURATION, window_s=0.2, rtol=rtol,
                                  atol=None if rtol is None else 1e-2 * rtol)
    finally:
        Dynamics.contact_newton = True
    return model, out


def _per_step(res, key):
    stats = res.response.stats
    return stats[key] / stats["steps"]


def test_the_run_touches_the_wall(runs):
    _, out = runs
    assert out["wall"].summary()["contact_fraction"] > 0.5


def test_wall_newton_takes_fewer_iterations(runs):
    _, out = runs
    old, new = out["iterate"], out["wall"]
    # every step of the old iteration makes two updates at least (the second one shows the
    # first converged); the stop on the measured contraction makes about one (measured over
    # 1 s: 2.31 -> 1.42 iterations per step)
    assert _per_step(old, "newton_iterations") >= 2.0
    assert _per_step(new, "newton_iterations") <= 1.6
    # the steps themselves are set by the error estimate, which neither changes
    assert 0.8 <= new.response.stats["steps"] / old.response.stats["steps"] <= 1.2


def test_wall_newton_is_as_close_to_a_tight_reference_as_the_old_iteration(runs):
    model, out = runs
    n = model.n_dof
    ref = out["reference"].response.y[:, :n]
    err = {label: np.abs(out[label].response.y[:, :n] - ref).max(axis=0)
           for label in ("iterate", "wall")}
    lateral = model.dof_family == "lateral"
    for part in (lateral, ~lateral):
        old, new = err["iterate"][part].max(), err["wall"][part].max()
        assert old > 0.0
        # measured over 1 s: lateral 1.28e-6 -> 1.31e-6 m, all 3.85e-4 -> 4.01e-4 (the twist)
        assert new <= 1.25 * old, (new, old)
