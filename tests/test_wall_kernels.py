"""The generated wall-friction kernels of the held-lateral model (derive/wall.py ->
generated/wall_kernels.py).

Generated == SymPy (mpmath at 30 digits, 1e-12 relative to the largest entry) at random rates
stuck, near the Stribeck speed and sliding fast; the tangent == central differences of the
generated force; and the law's physics in closed form: the force opposes the sliding velocity,
its magnitude is μk N sliding fast and approaches μs N just past the regularisation speed, the
torque is r times the tangential force.
"""

from __future__ import annotations

import sys

import mpmath
import numpy as np
import pytest
import sympy as sp

from conftest import ROOT  # noqa: E402

sys.path.insert(0, str(ROOT / "derive"))

import kernels as K  # noqa: E402
import wall as W  # noqa: E402

from dsfem.generated import wall_kernels as G  # noqa: E402

SPECS = K.wall_kernel_specs()
RTOL = 1e-12
PROP = {n: i for i, n in enumerate(W.WALL_PROP_NAMES)}


def make_props(rng):
    p = np.empty(len(W.WALL_PROPS))
    p[PROP["normal_force"]] = 10.0 ** rng.uniform(2, 4)
    p[PROP["kinetic_friction"]] = rng.uniform(0.1, 0.3)
    p[PROP["static_friction"]] = p[PROP["kinetic_friction"]] + rng.uniform(0.0, 0.2)
    p[PROP["contact_radius"]] = rng.uniform(0.05, 0.15)
    p[PROP["stribeck_speed"]] = 10.0 ** rng.uniform(-3, -1)
    p[PROP["regularisation_speed"]] = 10.0 ** rng.uniform(-5, -3)
    p[PROP["Omega"]] = rng.uniform(0, 15)
    p[PROP["trip_speed"]] = rng.normal(0, 0.1)
    return p


def make_rates(rng, props, where):
    """Rates (u̇, φ̇) whose sliding speed is about: 'stuck' a few v_reg, 'stribeck' a few v_s,
    'fast' well past v_s."""
    scale = {"stuck": props[PROP["regularisation_speed"]] * rng.uniform(0.1, 3),
             "stribeck": props[PROP["stribeck_speed"]] * rng.uniform(0.3, 2),
             "fast": props[PROP["stribeck_speed"]] * rng.uniform(10, 100)}[where]
    angle = rng.uniform(0, 2 * np.pi)
    va, vt = scale * np.cos(angle), scale * np.sin(angle)
    r = props[PROP["contact_radius"]]
    return np.array([va - props[PROP["trip_speed"]], vt / r - props[PROP["Omega"]]])


def call(name, props, ed):
    spec = next(s for s in SPECS if s.name == name)
    out = np.full(spec.shape, np.nan)
    getattr(G, name)(props, ed, out)
    assert np.all(np.isfinite(out)), f"{name}: entries left unwritten"
    return out


@pytest.fixture(scope="module")
def references():
    return {s.name: sp.lambdify([list(W.WALL_PROPS), list(W.qd)], s.expr, modules="mpmath")
            for s in SPECS}


@pytest.mark.parametrize("where", ["stuck", "stribeck", "fast"])
@pytest.mark.parametrize("spec", SPECS, ids=[s.name for s in SPECS])
def test_wall_kernel_matches_sympy(spec, where, references):
    rng = np.random.default_rng(31 + len(where))
    for k in range(16):
        props = make_props(rng)
        ed = make_rates(rng, props, where)
        got = call(spec.name, props, ed)
        with mpmath.workdps(30):
            value = references[spec.name]([mpmath.mpf(float(x)) for x in props],
                                          [mpmath.mpf(float(x)) for x in ed])
            rows = value.tolist()
            want = np.array([[float(x) for x in row] for row in rows]).reshape(spec.shape)
        err = np.max(np.abs(got - want)) / np.max(np.abs(want))
        assert err <= RTOL, f"{spec.name} ({where}, set {k}): relative error {err:.2e}"


@pytest.mark.parametrize("where", ["stuck", "stribeck", "fast"])
def test_tangent_matches_finite_differences_of_the_force(where):
    rng = np.random.default_rng(2018)
    for _ in range(20):
        props = make_props(rng)
        ed = make_rates(rng, props, where)
        r = props[PROP["contact_radius"]]
        v = np.hypot(ed[0] + props[PROP["trip_speed"]], r * (ed[1] + props[PROP["Omega"]]))
        # the step: a small share of the speed over which the law changes there
        scale = {"stuck": props[PROP["regularisation_speed"]],
                 "stribeck": props[PROP["stribeck_speed"]], "fast": v}[where]
        h = 1e-5 * scale * np.array([1.0, 1.0 / r])
        cols = []
        for j in range(2):
            xp, xm = ed.copy(), ed.copy()
            xp[j] += h[j]
            xm[j] -= h[j]
            cols.append((call("wall_friction_force", props, xp)
                         - call("wall_friction_force", props, xm)) / (2 * h[j]))
        fd = np.array(cols).T
        got = call("wall_friction_damping", props, ed)
        assert np.max(np.abs(got - fd)) <= 1e-6 * np.max(np.abs(got))


def test_the_law_opposes_sliding_with_the_two_coefficients():
    props = np.zeros(len(W.WALL_PROPS))
    n, mus, muk, r = 2000.0, 0.3, 0.2, 0.08
    props[[PROP["normal_force"], PROP["static_friction"], PROP["kinetic_friction"],
           PROP["contact_radius"], PROP["stribeck_speed"], PROP["regularisation_speed"],
           PROP["Omega"], PROP["trip_speed"]]] = [n, mus, muk, r, 0.01, 1e-5, 6.0, 0.0]
    # turning fast (r Ω = 0.48 m/s ≫ v_s), no axial motion: torque −μk N r, no axial force
    f = call("wall_friction_force", props, np.array([0.0, 0.0]))
    assert f[0] == 0.0
    assert f[1] == pytest.approx(-muk * n * r, rel=1e-8)
    # at rest but for 20 v_reg around: the force is within 0.2 % of the static μs N r
    ed = np.array([0.0, 20 * 1e-5 / r - 6.0])
    assert call("wall_friction_force", props, ed)[1] == pytest.approx(-mus * n * r, rel=2e-3)
    # sliding down the hole at 1 m/s while turning: the force lies along −(v_a, v_t), |F| = μk N
    props[PROP["trip_speed"]] = 1.0
    f = call("wall_friction_force", props, np.array([0.0, 0.0]))
    va, vt = 1.0, r * 6.0
    assert np.hypot(f[0], f[1] / r) == pytest.approx(muk * n, rel=1e-8)
    assert f[0] / (f[1] / r) == pytest.approx(va / vt, rel=1e-12)
    assert f[0] < 0.0 and f[1] < 0.0
