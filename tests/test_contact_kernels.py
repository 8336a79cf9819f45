"""The generated wall-contact kernels (derive/contact.py -> generated/contact_kernels.py).

Generated == SymPy (mpmath at 30 digits, 1e-12 relative to the largest entry) at random states
inside the onset band, beyond it and out of contact; the tangents == central differences of the
generated force; the elastic force == −∂E/∂q of the generated energy; and the law's physics in
closed form (normal force, friction direction, torque −μ N R on φ).
"""

from __future__ import annotations

import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from conftest import ROOT  # noqa: E402

sys.path.insert(0, str(ROOT / "derive"))

import contact as C  # noqa: E402
import kernels as K  # noqa: E402

from dsfem.generated import contact_kernels as G  # noqa: E402

SPECS = K.contact_kernel_specs()
RTOL = 1e-12
PROP = {n: i for i, n in enumerate(C.CONTACT_PROP_NAMES)}


def make_props(rng, damping=None, friction=None):
    p = np.empty(len(C.CONTACT_PROPS))
    p[PROP["stiffness"]] = 10.0 ** rng.uniform(6, 9)
    p[PROP["damping"]] = rng.uniform(0, 1e4) if damping is None else damping
    p[PROP["friction"]] = rng.uniform(0, 0.5) if friction is None else friction
    p[PROP["regularisation_speed"]] = 10.0 ** rng.uniform(-3, -1)
    p[PROP["clearance"]] = rng.uniform(0.01, 0.05)
    p[PROP["outer_radius"]] = rng.uniform(0.05, 0.15)
    p[PROP["onset_width"]] = 10.0 ** rng.uniform(-5, -3)
    p[PROP["Omega"]] = rng.uniform(-15, 15)
    return p


def make_state(rng, props, where):
    rc, s = props[PROP["clearance"]], props[PROP["onset_width"]]
    delta = {"band": rng.uniform(0.05, 0.95) * s, "beyond": s * (1 + 10.0 ** rng.uniform(-1, 1)),
             "free": -rng.uniform(0.05, 0.95) * rc}[where]
    angle = rng.uniform(0, 2 * np.pi)
    r = rc + delta
    e = np.array([r * np.cos(angle), r * np.sin(angle), rng.uniform(-1, 1)])
    ed = np.array([rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 2.0)])
    return e, ed


def call(name, props, e, ed):
    spec = next(s for s in SPECS if s.name == name)
    out = np.full(spec.shape, np.nan)
    args = {"props": props, "e": e, "ed": ed}
    getattr(G, name)(*[args[k] for k in spec.inputs], out)
    assert np.all(np.isfinite(out)), f"{name}: entries left unwritten"
    return out


@pytest.fixture(scope="module")
def references():
    table = {"props": list(C.CONTACT_PROPS), "e": list(C.q), "ed": list(C.qd)}
    return {s.name: sp.lambdify([table[k] for k in s.inputs], s.expr, modules="mpmath") for s in SPECS}


@pytest.mark.parametrize("where", ["band", "beyond", "free"])
@pytest.mark.parametrize("spec", SPECS, ids=[s.name for s in SPECS])
def test_contact_kernel_matches_sympy(spec, where, references):
    rng = np.random.default_rng(13 + len(where))
    for k in range(16):
        props = make_props(rng)
        e, ed = make_state(rng, props, where)
        got = call(spec.name, props, e, ed)
        with mpmath.workdps(30):
            args = {"props": props, "e": e, "ed": ed}
            value = references[spec.name](*[[mpmath.mpf(float(x)) for x in args[n]] for n in spec.inputs])
            rows = value.tolist() if isinstance(value, mpmath.matrix) else [[value]]
            want = np.array([[float(x) for x in row] for row in rows]).reshape(spec.shape)
        if where == "free":
            assert np.all(want == 0.0) and np.all(got == 0.0), f"{spec.name}: force out of contact"
            continue
        scale = np.max(np.abs(want))
        if scale == 0.0:  # e.g. separating fast enough that damping clips N to 0
            assert np.all(got == 0.0)
            continue
        err = np.max(np.abs(got - want)) / scale
        assert err <= RTOL, f"{spec.name} ({where}, set {k}): relative error {err:.2e}"


def _central(f, x, h):
    cols = []
    for j in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[j] += h[j]
        xm[j] -= h[j]
        cols.append((f(xp) - f(xm)) / (2 * h[j]))
    return np.array(cols).T


@pytest.mark.parametrize("where", ["band", "beyond"])
def test_tangents_match_finite_differences_of_the_force(where):
    rng = np.random.default_rng(2007)
    checked = 0
    for _ in range(40):
        props = make_props(rng)
        e, ed = make_state(rng, props, where)
        s, rc = props[PROP["onset_width"]], props[PROP["clearance"]]
        delta = np.hypot(e[0], e[1]) - rc
        n_normal = call("contact_normal_force", props, e, ed)[0]
        # central differences need the state away from the law's kinks (δ = 0, δ = s, N = 0)
        h_q = np.array([1e-4 * min(delta, abs(delta - s))] * 2 + [1e-6])
        if n_normal <= 0.0:
            continue
        force = lambda x, which: call("contact_force", props, *((x, ed) if which == "q" else (e, x)))  # noqa: E731
        fd_k = _central(lambda x: force(x, "q"), e, h_q)
        fd_c = _central(lambda x: force(x, "qd"), ed, np.array([1e-7, 1e-7, 1e-7]))
        k = call("contact_stiffness", props, e, ed)
        c = call("contact_damping", props, e, ed)
        assert np.allclose(k, fd_k, rtol=1e-5, atol=1e-6 * np.max(np.abs(k))), (k, fd_k)
        assert np.allclose(c, fd_c, rtol=1e-5, atol=1e-6 * np.max(np.abs(c))), (c, fd_c)
        checked += 1
    assert checked >= 20


def test_elastic_force_is_minus_gradient_of_energy():
    rng = np.random.default_rng(5)
    for where in ("band", "beyond"):
        for _ in range(10):
            props = make_props(rng, damping=0.0, friction=0.0)
            e, ed = make_state(rng, props, where)
            delta = np.hypot(e[0], e[1]) - props[PROP["clearance"]]
            h = 1e-4 * min(delta, abs(delta - props[PROP["onset_width"]]))
            grad = _central(lambda x: call("contact_energy", props, x, ed), e, np.array([h, h, 1e-6]))[0]
            assert np.allclose(-grad, call("contact_force", props, e, ed), rtol=1e-6, atol=0.0)


def test_contact_law_in_closed_form():
    """Node pressed into the wall at angle a, beyond the onset band, at rest, table turning."""
    k, c, mu, vr, rc, R, s, Om = 1e8, 500.0, 0.3, 0.01, 0.04, 0.1, 1e-4, 11.5
    props = np.array([k, c, mu, vr, rc, R, s, Om])
    a, delta = 0.7, 5e-4
    n = np.array([np.cos(a), np.sin(a)])
    t = np.array([-n[1], n[0]])
    e = np.array([*((rc + delta) * n), 0.3])
    N = k * (delta - s / 2)
    Ft = -mu * N * np.tanh(R * Om / vr)
    want = np.array([*(-N * n + Ft * t), Ft * R])  # torque −μ N R (sliding at R Ω > 0)
    assert np.allclose(call("contact_force", props, e, np.zeros(3)), want, rtol=1e-13)
    assert call("contact_normal_force", props, e, np.zeros(3))[0] == pytest.approx(N, rel=1e-13)
    # moving outward at ṙ adds c ṙ to N; rolling without slip (r ψ̇ = −R Ω) cancels friction
    rdot, rate = 0.01, np.array([*(0.01 * n), 0.0])
    assert call("contact_normal_force", props, e, rate)[0] == pytest.approx(N + c * rdot, rel=1e-13)
    rolling = np.array([*(-R * Om * t), 0.0])
    f = call("contact_force", props, e, rolling)
    assert np.allclose(f, [*(-N * n), 0.0], rtol=1e-12, atol=1e-9 * N)
    # separating faster than N/c: the wall does not pull
    assert call("contact_normal_force", props, e, -np.array([*(N / c * 1.01 * n), 0.0]))[0] == 0.0


def test_manifest_lists_the_contact_kernels():
    import json

    manifest = json.loads((ROOT / "generated" / "manifest.json").read_text())
    assert [k["name"] for k in manifest["contact_kernels"]] == [s.name for s in SPECS]
    assert manifest["contact_prop_names"] == list(G.PROP_NAMES) == list(C.CONTACT_PROP_NAMES)
