"""The generated wall-contact kernels (derive/contact.py -> generated/contact_kernels.py).

Generated == SymPy (mpmath at 30 digits, 1e-12 relative to the largest entry) at random states
inside the onset band, beyond it and out of contact; the tangents == central differences of the
generated force; the elastic force == −∂E/∂q of the generated energy; and the law's physics in
closed form (normal force, friction direction, torque −μ N R on φ, the axial drag, the static
and kinetic coefficients), and the one-coefficient law it extends recovered to round-off where
μs = μk and nothing slides axially.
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
    # the two-coefficient law's props and the axial DOF from their own generator, so that the
    # (v, w, φ) states are the ones the one-coefficient law was checked at
    extra = np.random.default_rng(int(p[PROP["stiffness"]]))
    p[PROP["static_friction"]] = p[PROP["friction"]] * extra.uniform(1.0, 2.0)
    p[PROP["static_speed"]] = p[PROP["regularisation_speed"]] * 10.0 ** extra.uniform(0.3, 1.5)
    p[PROP["axial_speed"]] = extra.choice([0.0, extra.uniform(-0.01, 0.01)])
    return p


def make_state(rng, props, where):
    rc, s = props[PROP["clearance"]], props[PROP["onset_width"]]
    delta = {"band": rng.uniform(0.05, 0.95) * s, "beyond": s * (1 + 10.0 ** rng.uniform(-1, 1)),
             "free": -rng.uniform(0.05, 0.95) * rc}[where]
    angle = rng.uniform(0, 2 * np.pi)
    r = rc + delta
    e = np.array([r * np.cos(angle), r * np.sin(angle), rng.uniform(-1, 1)])
    ed = np.array([rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 2.0)])
    extra = np.random.default_rng(int(1e6 * angle))
    return np.append(e, extra.uniform(-1, 1)), np.append(ed, extra.normal(0, 0.05))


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
        h_q = np.array([1e-4 * min(delta, abs(delta - s))] * 2 + [1e-6, 1e-6])
        if n_normal <= 0.0:
            continue
        force = lambda x, which: call("contact_force", props, *((x, ed) if which == "q" else (e, x)))  # noqa: E731
        fd_k = _central(lambda x: force(x, "q"), e, h_q)
        fd_c = _central(lambda x: force(x, "qd"), ed, np.full(4, 1e-7))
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
            grad = _central(lambda x: call("contact_energy", props, x, ed), e, np.array([h, h, 1e-6, 1e-6]))[0]
            assert np.allclose(-grad, call("contact_force", props, e, ed), rtol=1e-6, atol=0.0)


def law_props(k=1e8, c=500.0, mu=0.3, vr=0.01, rc=0.04, R=0.1, s=1e-4, Om=11.5, mu_s=None,
              v_s=0.1, V=0.0):
    return np.array([k, c, mu, vr, rc, R, s, Om, mu if mu_s is None else mu_s, v_s, V])


def test_contact_law_in_closed_form():
    """Node pressed into the wall at angle a, beyond the onset band, at rest, table turning."""
    k, c, mu, vr, rc, R, s, Om = 1e8, 500.0, 0.3, 0.01, 0.04, 0.1, 1e-4, 11.5
    props = law_props(k, c, mu, vr, rc, R, s, Om)
    a, delta = 0.7, 5e-4
    n = np.array([np.cos(a), np.sin(a)])
    t = np.array([-n[1], n[0]])
    e = np.array([*((rc + delta) * n), 0.3, 0.2])
    N = k * (delta - s / 2)
    Ft = -mu * N * np.tanh(R * Om / vr)
    want = np.array([*(-N * n + Ft * t), Ft * R, 0.0])  # torque −μ N R (sliding at R Ω > 0)
    assert np.allclose(call("contact_force", props, e, np.zeros(4)), want, rtol=1e-13)
    assert call("contact_normal_force", props, e, np.zeros(4))[0] == pytest.approx(N, rel=1e-13)
    # moving outward at ṙ adds c ṙ to N; rolling without slip (r ψ̇ = −R Ω) cancels friction
    rdot, rate = 0.01, np.array([*(0.01 * n), 0.0, 0.0])
    assert call("contact_normal_force", props, e, rate)[0] == pytest.approx(N + c * rdot, rel=1e-13)
    rolling = np.array([*(-R * Om * t), 0.0, 0.0])
    f = call("contact_force", props, e, rolling)
    assert np.allclose(f, [*(-N * n), 0.0, 0.0], rtol=1e-12, atol=1e-9 * N)
    # separating faster than N/c: the wall does not pull
    assert call("contact_normal_force", props, e, -np.array([*(N / c * 1.01 * n), 0.0, 0.0]))[0] == 0.0


def test_friction_opposes_the_whole_sliding_velocity():
    """Axial and tangential sliding together: F ∥ −s, |F| = μ(|s|) N tanh(|s|/v_reg), the static
    coefficient at a crawl, the kinetic one sliding fast; the axial drag on u."""
    k, mu_k, mu_s, vr, rc, R, s_on, v_s = 1e8, 0.2, 0.3, 0.01, 0.04, 0.1, 1e-4, 0.1
    a, delta = 1.1, 5e-4
    n = np.array([np.cos(a), np.sin(a)])
    e = np.array([*((rc + delta) * n), 0.0, 0.0])
    N = k * (delta - s_on / 2)
    for Om, ud, V in ((5.0, 0.3, 0.0), (0.0, -0.2, 0.05), (0.2, 0.0, 0.01), (-3.0, 0.04, 0.0)):
        props = law_props(k, 0.0, mu_k, vr, rc, R, s_on, Om, mu_s, v_s, V)
        ed = np.array([0.0, 0.0, 0.0, ud])
        s_t, s_a = R * Om, ud + V
        speed = np.hypot(s_t, s_a)
        mu = mu_k + (mu_s - mu_k) * np.exp(-(speed / v_s) ** 2)
        f = call("contact_force", props, e, ed)
        t = np.array([-n[1], n[0]])
        f_t = float(f[:2] @ t)
        assert f[2] == pytest.approx(R * f_t, rel=1e-13)  # the torque is the tangential force × R
        assert np.hypot(f_t, f[3]) == pytest.approx(mu * N * np.tanh(speed / vr), rel=1e-12)
        assert np.allclose([f[3], f_t], -mu * N * np.tanh(speed / vr) * np.array([s_a, s_t]) / speed, rtol=1e-12)
    # fast: the kinetic coefficient; at a crawl (v_reg ≪ |s| ≪ v_s) nearly the static one
    fast = call("contact_force", law_props(k, 0, mu_k, vr, rc, R, s_on, 0.0, mu_s, v_s), e, np.array([0, 0, 0, 1.0]))
    crawl = call("contact_force", law_props(k, 0, mu_k, 1e-4, rc, R, s_on, 0.0, mu_s, v_s), e, np.array([0, 0, 0, 1e-3]))
    assert -fast[3] == pytest.approx(mu_k * N, rel=1e-12)
    assert -crawl[3] == pytest.approx(mu_s * N, rel=2e-4)


def test_one_coefficient_law_is_recovered():
    """μs = μk and no axial sliding: the force on (v, w, φ) and its tangents are the
    one-coefficient law's −μ N tanh(s_t/v_reg) (the straight-hole examples' answers), and
    nothing acts on u."""
    rng = np.random.default_rng(77)
    for k in range(40):
        props = make_props(rng)
        props[PROP["static_friction"]] = props[PROP["friction"]]
        props[PROP["axial_speed"]] = 0.0
        e, ed = make_state(rng, props, "beyond" if k % 2 else "band")
        ed[3] = 0.0
        if k == 0:
            ed[2] = -props[PROP["Omega"]]  # at rest: s_t = 0 exactly (the floor ε keeps it finite)
            ed[:2] = 0.0

        def one_coefficient(x, xd):
            v, w = x[0], x[1]
            r = np.hypot(v, w)
            nrm = np.array([v, w]) / r
            tan = np.array([-nrm[1], nrm[0]])
            N = call("contact_normal_force", props, x, xd)[0]
            s_t = tan @ xd[:2] + props[PROP["outer_radius"]] * (props[PROP["Omega"]] + xd[2])
            F = -props[PROP["friction"]] * N * np.tanh(s_t / props[PROP["regularisation_speed"]])
            return np.array([*(-N * nrm + F * tan), F * props[PROP["outer_radius"]], 0.0])

        got = call("contact_force", props, e, ed)
        want = one_coefficient(e, ed)
        assert np.allclose(got, want, rtol=1e-13, atol=1e-13 * np.max(np.abs(want)))
        assert got[3] == 0.0 or abs(got[3]) < 1e-15 * np.max(np.abs(got))
        # the velocity tangent of (v, w, φ) equals the one-coefficient law's (central differences)
        c = call("contact_damping", props, e, ed)
        fd = _central(lambda x: one_coefficient(e, np.array([*x, 0.0])), ed[:3], np.full(3, 1e-8))
        assert np.allclose(c[:3, :3], fd[:3], rtol=1e-5, atol=1e-6 * np.max(np.abs(c)))


def test_manifest_lists_the_contact_kernels():
    import json

    manifest = json.loads((ROOT / "generated" / "manifest.json").read_text())
    assert [k["name"] for k in manifest["contact_kernels"]] == [s.name for s in SPECS]
    assert manifest["contact_prop_names"] == list(G.PROP_NAMES) == list(C.CONTACT_PROP_NAMES)
