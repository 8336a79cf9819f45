"""Modal analysis against analytic references (docs/theory/kinematics.md, energies.md, equations.md,
bit.md and docs/validation/index.md).

Every reference value is computed here from the section data and closed-form or transcendental
formulas (roots by scipy.optimize.brentq); nothing is a recorded dsfem output. Tolerances come
from the a-priori discretisation error of the elements (docs/theory/kinematics.md):

* linear rod / shaft elements with consistent mass: ω_h/ω = 1 + (k h)²/24 + O((k h)⁴), from the
  element dispersion relation ω_h² = (c/h)²·6(1 − cos kh)/(2 + cos kh); the error is positive
  (Rayleigh–Ritz upper bound) and of order h²;
* cubic Hermite beam elements with consistent mass: ω_h/ω = 1 + (β h)⁴/1440 + O((β h)⁶) (ω_h² has
  the leading error (β h)⁴/720); positive, of order h⁴.

The beam tests also guard the code printer of derive/generate.py: an unparenthesised power in a
denominator (`12.0*t3/l*l*l`, i.e. 12 EI l instead of 12 EI/l³) once made every bending
stiffness wrong while the mass matrices, torsion and axial modes stayed right.
"""

from __future__ import annotations

import copy
import functools
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.optimize import brentq

from dsfem.model import assembly
from dsfem.model.config import config_from_dict
from dsfem.model.drillstring import Model
from dsfem.analysis import modes as modal
from conftest import PAPER as PAPER_TOML


# Table 1 (docs/theory/bit.md), restated here so that the references do not read dsfem's config.
RHO, E, G_SHEAR, GRAV = 7850.0, 210e9, 76.923e9, 9.81
PIPE = dict(length=1000.0, od=0.127, id=0.095)
COLLAR = dict(length=200.0, od=0.2286, id=0.0762)
W0 = 100e3


# ----------------------------------------------------------------------------- helpers


def area(od: float, id_: float) -> float:
    return math.pi / 4 * (od**2 - id_**2)


def second_moment(od: float, id_: float) -> float:
    return math.pi / 64 * (od**4 - id_**4)


def polar_moment(od: float, id: float, **_) -> float:  # noqa: A002  (J = 2 I)
    return 2 * second_moment(od, id)


def paper_dict() -> dict:
    with PAPER_TOML.open("rb") as fh:
        return tomllib.load(fh)


@functools.lru_cache(maxsize=None)
def paper_model(refine: int = 1, gravity: float | None = None, mud_density: float | None = None,
                wob: float | None = None, formation_stiffness: float | None = None) -> Model:
    """The paper case, optionally with `refine` times the elements per section and overrides."""
    data = copy.deepcopy(paper_dict())
    for s in data["sections"]:
        s["elements"] *= refine
    if gravity is not None:
        data["environment"]["gravity"] = gravity
    if mud_density is not None:
        data["environment"]["mud_density"] = mud_density
    if wob is not None:
        data["bit"]["wob"] = wob
    if formation_stiffness is not None:
        data["bit"]["formation_stiffness"] = formation_stiffness
    return Model(config_from_dict(data))


# Short, stocky uniform beam (a 5 m drill-collar piece): rotary inertia is visible,
# (π r/L)² = 1.4e-3 with r = sqrt(I/A) = 0.060 m.
BEAM = dict(length=5.0, od=0.2286, id=0.0762)


@functools.lru_cache(maxsize=None)
def beam_model(elements: int, top: str, bit: str, wob: float = 0.0) -> Model:
    """One uniform section, gravity off: tension is −wob along the whole beam."""
    return Model(config_from_dict({
        "title": f"uniform beam {top}-{bit}",
        "material": {"density": RHO, "youngs_modulus": E, "shear_modulus": G_SHEAR},
        "environment": {"gravity": 0.0},
        "sections": [{"name": "beam", "length": BEAM["length"], "outer_diameter": BEAM["od"],
                      "inner_diameter": BEAM["id"], "elements": elements}],
        "top": {"lateral": top},
        "bit": {"lateral": bit, "axial": "free", "wob": wob},
    }))


def family(result, name: str) -> np.ndarray:
    return result.frequencies_hz[np.array(result.families) == name]


def two_section_roots(s1: float, s2: float, l1: float, l2: float, count: int) -> np.ndarray:
    """Wavenumbers of two uniform sections in series, fixed at the top, free at the bottom.

    Section 1 (top): y = a sin(kx); section 2: y = b cos(k(L − x)) (y′(L) = 0). Continuity of y
    and of the force S y′ at x = L1 gives S1 cos(kL1) cos(kL2) − S2 sin(kL1) sin(kL2) = 0
    (docs/validation/index.md). At k = mπ/L the function has the sign (−1)^m, so each interval
    (mπ/L, (m+1)π/L) holds a root; a fine scan guards against further sign changes.
    """
    def f(k):
        return s1 * math.cos(k * l1) * math.cos(k * l2) - s2 * math.sin(k * l1) * math.sin(k * l2)

    total = l1 + l2
    grid = np.linspace(0.0, (count + 1) * math.pi / total, 400 * (count + 1) + 1)
    values = np.array([f(k) for k in grid])
    roots = [brentq(f, a, b, xtol=1e-14, rtol=4 * np.finfo(float).eps)
             for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]) if fa * fb < 0]
    assert len(roots) >= count
    return np.array(roots[:count])


def beam_roots(bc: str, count: int = 2) -> np.ndarray:
    """βL of the uniform Euler–Bernoulli beam (docs/validation/index.md)."""
    if bc == "pinned-pinned":
        return math.pi * np.arange(1, count + 1)
    if bc == "clamped-clamped":  # cos βL cosh βL = 1, one root in each (mπ, (m+1)π), m ≥ 1
        f = lambda x: math.cos(x) - 1.0 / math.cosh(x)
        return np.array([brentq(f, m * math.pi, (m + 1) * math.pi, xtol=1e-14)
                         for m in range(1, count + 1)])
    if bc == "clamped-pinned":  # tan βL = tanh βL, one root in each (mπ, mπ + π/2), m ≥ 1
        f = lambda x: math.sin(x) - math.cos(x) * math.tanh(x)
        return np.array([brentq(f, m * math.pi, m * math.pi + math.pi / 2, xtol=1e-14)
                         for m in range(1, count + 1)])
    raise ValueError(bc)


def lateral_plane_frequencies(model: Model, rotary: bool) -> np.ndarray:
    """Frequencies (Hz) of the (v, θz) bending plane from K and M built here from the bands.

    rotary=False: M = Mt + Mφ (Euler–Bernoulli); rotary=True adds Mr (Rayleigh beam). The
    plane must be decoupled from the other DOFs for the restriction to be exact; checked here.
    """
    names = ["mass_translational", "mass_torsional"] + (["mass_rotary"] if rotary else [])
    M = sum(assembly.band_to_dense(model.band(n)) for n in names)
    K = model.stiffness
    idx = np.nonzero(np.isin(model.dof_names, ["v", "theta_z"]))[0]
    rest = np.setdiff1d(np.arange(model.n_dof), idx)
    assert np.abs(M[np.ix_(idx, rest)]).max() <= 1e-14 * np.abs(M).max()
    assert np.abs(K[np.ix_(idx, rest)]).max() <= 1e-14 * np.abs(K).max()
    w2 = sla.eigh(K[np.ix_(idx, idx)], M[np.ix_(idx, idx)], eigvals_only=True)
    assert w2[0] > 0
    return np.sqrt(w2) / (2 * math.pi)


def beam_constants() -> tuple[float, float, float]:
    """(f scale sqrt(EI/(ρ A L⁴))/2π in Hz, radius of gyration r, L) of BEAM."""
    a, i = area(BEAM["od"], BEAM["id"]), second_moment(BEAM["od"], BEAM["id"])
    length = BEAM["length"]
    return math.sqrt(E * i / (RHO * a * length**4)) / (2 * math.pi), math.sqrt(i / a), length


# ----------------------------------------------------------------------------- paper case


def test_paper_case_has_140_free_dof():
    m = paper_model()
    nodes = 18 + 6 + 1
    # top: all six fixed; bit: v, w, θy, θz fixed, u and φ free (docs/theory/equations.md)
    assert m.n_dof == 6 * nodes - 6 - 4 == 140
    assert m.mass.shape == m.stiffness.shape == m.gyroscopic.shape == (140, 140)
    names = ("u", "v", "w", "theta_y", "theta_z", "phi")
    counts = {n: int(np.sum(m.dof_names == n)) for n in names}
    assert counts == {"u": 24, "v": 23, "w": 23, "theta_y": 23, "theta_z": 23, "phi": 24}
    assert m.dof(1, "u") == m.dof(1, "phi") == m.dof(25, "v") == -1
    assert m.dof(25, "u") >= 0 and m.dof(25, "phi") >= 0
    res = modal.modes(m, rpm=0)
    assert res.dof == 140 and res.frequencies_hz.shape == (140,)


def test_paper_case_families_are_sensible():
    """Torsional and axial labels pick the analytic rod/shaft modes; lateral modes come in
    degenerate (v, w) pairs at rpm 0; the lowest 40 modes hold every family."""
    m = paper_model()
    res = modal.modes(m, rpm=0, count=40)
    fams = np.array(res.families)
    assert set(fams) == {"axial", "lateral", "torsional"}
    assert np.all(res.energy_fractions.max(axis=1) > 0.99)  # families do not mix at rpm 0
    a1, a2 = area(PIPE["od"], PIPE["id"]), area(COLLAR["od"], COLLAR["id"])
    j1, j2 = polar_moment(**PIPE), polar_moment(**COLLAR)
    kt = two_section_roots(j1, j2, PIPE["length"], COLLAR["length"], 1)
    ka = two_section_roots(a1, a2, PIPE["length"], COLLAR["length"], 1)
    f_t = kt[0] * math.sqrt(G_SHEAR / RHO) / (2 * math.pi)  # 0.2714 Hz
    f_a = ka[0] * math.sqrt(E / RHO) / (2 * math.pi)  # 0.6378 Hz
    assert family(res, "torsional")[0] == pytest.approx(f_t, rel=1e-3)
    assert family(res, "axial")[0] == pytest.approx(f_a, rel=1e-3)
    # exactly one torsional and one axial mode below 1.2 × their first analytic frequency
    assert np.sum((fams == "torsional") & (res.frequencies_hz < 1.2 * f_t)) == 1
    assert np.sum((fams == "axial") & (res.frequencies_hz < 1.2 * f_a)) == 1
    lat = family(res, "lateral")
    lat = lat[: 2 * (len(lat) // 2)]
    np.testing.assert_allclose(lat[0::2], lat[1::2], rtol=1e-8)


def test_paper_case_lowest_mode_is_lateral_below_rayleigh_bound():
    """A 1200 m string in tension is far softer laterally than in torsion.

    Upper bound on the lowest lateral ω²: the Rayleigh quotient of the clamped–clamped trial
    function w = sin²(πx/L), R = ∫(EI w″² + P w′²) dx / ∫ ρA w² dx (rotary inertia left out of
    the denominator, which only raises R). The FE space contains the Hermite interpolant of w,
    whose quotient differs from R by O(h⁴), so the FE lowest lateral frequency is ≤ sqrt(R)/2π
    up to that (2 % allowed). The bound is 0.056 Hz, below the first torsional mode (0.27 Hz).
    """
    from scipy.integrate import quad

    m = paper_model()
    length = PIPE["length"] + COLLAR["length"]
    a1, a2 = area(PIPE["od"], PIPE["id"]), area(COLLAR["od"], COLLAR["id"])
    i1, i2 = second_moment(PIPE["od"], PIPE["id"]), second_moment(COLLAR["od"], COLLAR["id"])

    def tension(x):
        if x <= PIPE["length"]:
            return RHO * GRAV * (a1 * (PIPE["length"] - x) + a2 * COLLAR["length"]) - W0
        return RHO * GRAV * a2 * (length - x) - W0

    q = math.pi / length
    w = lambda x: math.sin(q * x) ** 2
    w1 = lambda x: q * math.sin(2 * q * x)
    w2 = lambda x: 2 * q * q * math.cos(2 * q * x)
    num = den = 0.0
    for (lo, hi), a, i in (((0.0, PIPE["length"]), a1, i1), ((PIPE["length"], length), a2, i2)):
        num += quad(lambda x: E * i * w2(x) ** 2 + tension(x) * w1(x) ** 2, lo, hi, limit=200)[0]
        den += quad(lambda x: RHO * a * w(x) ** 2, lo, hi, limit=200)[0]
    bound = math.sqrt(num / den) / (2 * math.pi)
    res = modal.modes(m, rpm=0, count=4)
    assert res.families[:2] == ["lateral", "lateral"]
    assert res.frequencies_hz[0] <= 1.02 * bound


# ----------------------------------------------------------------------------- torsion and axial


def _rod_check(model_coarse, model_fine, fam, s1, s2, wave_speed):
    """Compare the first 3 modes of `fam` with the two-section roots; return (errors, orders)."""
    k = two_section_roots(s1, s2, PIPE["length"], COLLAR["length"], 3)
    exact = k * wave_speed / (2 * math.pi)
    errors = []
    for m in (model_coarse, model_fine):
        f = family(modal.modes(m, rpm=0), fam)[:3]
        err = f / exact - 1
        refine = m.n_elements / model_coarse.n_elements
        h_max = max(PIPE["length"] / 18, COLLAR["length"] / 6) / refine
        # a-priori: 0 < error ≤ (k h)²/24 with the coarsest element (25 % margin for the mixed
        # mesh and the O((kh)⁴) terms); for 24 elements this is 4.8e-5, 1.7e-3, 6.4e-3
        assert np.all(err > 0), (fam, f, exact)
        assert np.all(err <= 1.25 * (k * h_max) ** 2 / 24), (fam, err, (k * h_max) ** 2 / 24)
        errors.append(err)
    ratio = model_fine.n_elements / model_coarse.n_elements
    orders = np.log(errors[0] / errors[1]) / math.log(ratio)
    np.testing.assert_allclose(orders, 2.0, atol=0.3)
    return errors, orders


def test_two_section_torsion_matches_analytic_and_converges_as_h2():
    """Paper string (gravity is irrelevant for torsion): fixed at the table, free at the bit;
    J1 cos kL1 cos kL2 − J2 sin kL1 sin kL2 = 0, ω = k sqrt(G/ρ). First mode error 1.6e-5 at 24
    elements (well inside 0.5 %), ratio 16 (order 2) with 4× the elements."""
    j1, j2 = polar_moment(**PIPE), polar_moment(**COLLAR)
    errors, _ = _rod_check(paper_model(), paper_model(refine=4), "torsional", j1, j2,
                           math.sqrt(G_SHEAR / RHO))
    assert errors[0][0] < 5e-3


def test_two_section_axial_matches_analytic_and_converges_as_h2():
    """Axial rod with A1, A2 and c = sqrt(E/ρ); bit axially free; gravity, W0 and the formation
    stiffness off so that the axial modes are isolated."""
    a1, a2 = area(PIPE["od"], PIPE["id"]), area(COLLAR["od"], COLLAR["id"])
    off = dict(gravity=0.0, wob=0.0, formation_stiffness=0.0)
    errors, _ = _rod_check(paper_model(**off), paper_model(refine=4, **off), "axial", a1, a2,
                           math.sqrt(E / RHO))
    assert errors[0][0] < 5e-3


# ----------------------------------------------------------------------------- uniform beams

BEAM_BCS = {"pinned-pinned": ("pinned", "pinned"), "clamped-clamped": ("clamped", "clamped"),
            "clamped-pinned": ("clamped", "pinned")}


def test_beam_roots_are_the_textbook_values():
    np.testing.assert_allclose(beam_roots("clamped-clamped"), [4.7300, 7.8532], atol=5e-5)
    np.testing.assert_allclose(beam_roots("clamped-pinned"), [3.9266, 7.0686], atol=5e-5)


@pytest.mark.parametrize("bc", list(BEAM_BCS))
def test_euler_bernoulli_beam_converges_as_h4(bc):
    """ω = (βL)² sqrt(EI/(ρ A L⁴)) for the first 2 modes, M without rotary inertia.

    For each of 4, 8, 16 elements: 0 < error ≤ 1.3 (β h)⁴/1440 (leading dispersion error of the
    cubic Hermite element); observed order from the exact values and, without them, from the
    three meshes (Richardson), 4 ± 0.5.
    """
    fscale, _, length = beam_constants()
    bl = beam_roots(bc)
    exact = bl**2 * fscale
    meshes = (4, 8, 16)
    freqs = np.array([lateral_plane_frequencies(beam_model(n, *BEAM_BCS[bc]), rotary=False)[:2]
                      for n in meshes])
    errors = freqs / exact - 1
    for n, err in zip(meshes, errors):
        estimate = (bl / n) ** 4 / 1440  # (β h)⁴/1440, β h = βL/n
        assert np.all(err > 0), (bc, n, err)
        assert np.all(err <= 1.3 * estimate), (bc, n, err, estimate)
    orders = np.log2(errors[:-1] / errors[1:])
    np.testing.assert_allclose(orders, 4.0, atol=0.5)
    richardson = np.log2((freqs[0] - freqs[1]) / (freqs[1] - freqs[2]))
    np.testing.assert_allclose(richardson, 4.0, atol=0.5)


@pytest.mark.parametrize("bc", list(BEAM_BCS))
def test_rotary_inertia_lowers_frequencies_by_the_rayleigh_correction(bc):
    """Rayleigh beam (M with Mr) against Euler–Bernoulli (M without), same mesh (16 elements).

    Pinned–pinned: the sines diagonalise everything, ω² (ρA + ρI k²) = EI k⁴, so exactly
    ω_R/ω_EB = 1/sqrt(1 + (nπr/L)²) ≈ 1 − (nπr/L)²/2, r² = I/A. The FE drop
    d = 1 − f_R/f_EB differs from it by e_R − e_EB, the difference of the two discretisation
    errors, bounded here by 3 |e_EB| (e_R ≈ e_EB: same mode shape).
    Any ends with w = 0 (all three cases): ∫w′² = −∫w w″ ≤ (∫w²∫w″²)^½ = β²∫w², so to first
    order 0 < d ≤ (β r)²/2, with equality for the sines. Also `model.modes` (which uses the full
    M) returns these Rayleigh frequencies, in (v, w) pairs.
    """
    fscale, r, length = beam_constants()
    bl = beam_roots(bc)
    model = beam_model(16, *BEAM_BCS[bc])
    f_eb = lateral_plane_frequencies(model, rotary=False)[:2]
    f_r = lateral_plane_frequencies(model, rotary=True)[:2]
    e_eb = f_eb / (bl**2 * fscale) - 1
    drop = 1 - f_r / f_eb
    first_order = (bl * r / length) ** 2 / 2
    assert np.all(drop > 0)
    assert np.all(drop <= first_order * 1.01), (drop, first_order)
    # hence the Rayleigh FE frequency lies in f_EB·[1 − (βr)²/2, 1 + FE error]
    f_exact = bl**2 * fscale
    estimate = (bl / 16) ** 4 / 1440
    assert np.all(f_r <= f_exact * (1 + 1.3 * estimate)), (f_r / f_exact - 1, estimate)
    assert np.all(f_r >= f_exact * (1 - 1.01 * first_order)), (f_r / f_exact - 1, first_order)
    if bc == "pinned-pinned":
        exact_drop = 1 - 1 / np.sqrt(1 + (bl * r / length) ** 2)
        assert np.all(np.abs(drop - exact_drop) <= 3 * np.abs(e_eb) + 1e-12), (drop, exact_drop)
        # the first-order formula, within its second-order term 3x²/8 (x = (nπr/L)²)
        second_order = 3 / 8 * (2 * first_order) ** 2
        assert np.all(np.abs(drop - first_order) <= second_order + 3 * np.abs(e_eb))
    res = modal.modes(model, rpm=0, count=4)
    assert res.families == ["lateral"] * 4
    np.testing.assert_allclose(res.frequencies_hz[0::2], f_r, rtol=1e-10)
    np.testing.assert_allclose(res.frequencies_hz[1::2], f_r, rtol=1e-10)


def test_compression_lowers_pinned_beam_frequencies_as_euler_buckling_predicts():
    """Gravity off, W0 = P_cr/2 compresses the whole beam: P(x) = −W0. Pinned–pinned Euler–
    Bernoulli beam: ω_n² = (EI k⁴ − W0 k²)/(ρA), k = nπ/L, i.e. ω_n/ω_n0 = sqrt(1 − W0/(n² P_cr)),
    P_cr = π² EI/L². Guards the sign and the magnitude of Kg (a doubled prestress would halve
    the square root for n = 1). Tolerance: the FE error of ω² ((βh)⁴/720 per stiffness term)
    is amplified by 1/(1 − W0/(n²P_cr)) ≤ 2, so 4 × (βh)⁴/1440 on ω."""
    fscale, _, length = beam_constants()
    p_cr = math.pi**2 * E * second_moment(BEAM["od"], BEAM["id"]) / length**2
    n = np.array([1.0, 2.0])
    model = beam_model(16, "pinned", "pinned", wob=0.5 * p_cr)
    np.testing.assert_allclose(model.mesh.tension, -0.5 * p_cr, rtol=1e-12)
    f = lateral_plane_frequencies(model, rotary=False)[:2]
    exact = (n * math.pi) ** 2 * fscale * np.sqrt(1 - 0.5 / n**2)
    tol = 4 * (n * math.pi / 16) ** 4 / 1440
    assert np.all(np.abs(f / exact - 1) <= tol), (f / exact - 1, tol)


def test_buckling_load_is_detected():
    """Just above P_cr the stiffness is indefinite and `modes` must say so (the error class is
    not part of the check, only that it names buckling); just below it the lowest frequency is
    ω_0 sqrt(1 − W0/P_cr) (the FE P_cr exceeds the exact one only by O(h⁴))."""
    fscale, _, length = beam_constants()
    p_cr = math.pi**2 * E * second_moment(BEAM["od"], BEAM["id"]) / length**2
    with pytest.raises((RuntimeError, ValueError), match="buckl"):
        modal.modes(beam_model(16, "pinned", "pinned", wob=1.02 * p_cr), rpm=0, count=2)
    f = lateral_plane_frequencies(beam_model(16, "pinned", "pinned", wob=0.98 * p_cr), rotary=False)
    assert f[0] == pytest.approx(math.pi**2 * fscale * math.sqrt(0.02), rel=0.01)


# ----------------------------------------------------------------------------- gravity


def _exact_statics(mud_density: float):
    """Hook load and neutral-point height above the bit from Table 1, buoyed."""
    buoy = 1 - mud_density / RHO
    w_pipe = RHO * GRAV * buoy * area(PIPE["od"], PIPE["id"])  # N/m
    w_collar = RHO * GRAV * buoy * area(COLLAR["od"], COLLAR["id"])
    weight = w_pipe * PIPE["length"] + w_collar * COLLAR["length"]
    assert W0 < w_collar * COLLAR["length"]  # the neutral point lies in the collar
    return weight, weight - W0, W0 / w_collar, (w_pipe, w_collar)


@pytest.mark.parametrize("mud_density", [0.0, 1200.0])
def test_static_tension_hook_load_and_neutral_point(mud_density):
    """P(x) = buoyed weight below x − W0 (docs/theory/energies.md). Paper (no mud): hook load ≈ 892
    kN and neutral point ≈ 36 m above the bit (Table 1, rounded); exact: 891.57 kN and 35.59 m. With
    1200 kg/m³ mud the buoyancy factor is 1 − 1200/7850 = 0.847: 740.0 kN, 42.0 m."""
    m = paper_model(mud_density=mud_density)
    weight, hook, neutral, (w_pipe, w_collar) = _exact_statics(mud_density)
    if mud_density == 0.0:
        assert hook == pytest.approx(892e3, abs=0.5e3)  # the paper's rounded number
        assert neutral == pytest.approx(36.0, abs=0.5)
    assert m.hook_load == pytest.approx(hook, rel=1e-12)
    assert m.neutral_point_height == pytest.approx(neutral, rel=1e-9)
    x = m.mesh.node_x
    total = PIPE["length"] + COLLAR["length"]
    below = np.where(x <= PIPE["length"],
                     w_pipe * (PIPE["length"] - x) + w_collar * COLLAR["length"],
                     w_collar * (total - x))
    np.testing.assert_allclose(m.mesh.tension, below - W0, rtol=0, atol=1e-9 * weight)
    # the static state balances gravity, the prestress and W0 to round-off
    assert np.abs(m.static_residual()).max() <= 1e-12 * weight


def test_tension_raises_the_lowest_lateral_frequencies():
    """Same mesh: the paper case (gravity on, W0 = 100 kN, tension over 97 % of the length)
    against gravity = 0 and W0 = 0 (no prestress, Kg = 0). Kg is positive semidefinite for
    P ≥ 0, and here the weight term dominates, so the lowest lateral pairs rise."""
    loaded = paper_model()
    bare = paper_model(gravity=0.0, wob=0.0)
    assert np.abs(bare.band("stiffness_geometric")).max() == 0.0
    assert np.abs(bare.static_residual()).max() == 0.0
    f_loaded = family(modal.modes(loaded, rpm=0, count=40), "lateral")[:6]
    f_bare = family(modal.modes(bare, rpm=0, count=40), "lateral")[:6]
    assert np.all(f_loaded > 1.05 * f_bare), (f_loaded, f_bare)


# ----------------------------------------------------------------------------- gyroscopic


def test_whirl_labels_and_split_in_the_paper_case():
    """rpm 0: no whirl labels. rpm 110: each degenerate lateral pair splits into a backward
    (lower) and a forward (higher) mode; the split is small (slender string, rotary inertia
    share ~1e-5); torsional and axial frequencies do not depend on Ω (G couples only the
    lateral planes, docs/theory/energies.md)."""
    m = paper_model()
    still = modal.modes(m, rpm=0, count=40)
    assert all(w is None for w in still.whirl)
    spun = modal.modes(m, rpm=110, count=40)
    fams = np.array(spun.families)
    assert all(w is None for w, f in zip(spun.whirl, fams) if f != "lateral")
    lat = np.nonzero(fams == "lateral")[0]
    lat = lat[: 2 * (len(lat) // 2)]
    assert len(lat) >= 20
    for lo, hi in zip(lat[0::2], lat[1::2]):
        assert (spun.whirl[lo], spun.whirl[hi]) == ("backward", "forward")
        f_b, f_f = spun.frequencies_hz[lo], spun.frequencies_hz[hi]
        assert 0 < f_f - f_b < 1e-2 * f_b
    for name in ("torsional", "axial"):
        a, b = family(still, name), family(spun, name)
        n = min(len(a), len(b))
        assert n >= 1
        np.testing.assert_allclose(b[:n], a[:n], rtol=1e-9)


def test_gyroscopic_split_of_a_spinning_pinned_beam_is_analytic():
    """Spinning Rayleigh shaft, pinned–pinned, I_p = 2 I_D: with k = nπ/L the whirl speeds solve
    ω² (ρA + ρI k²) ∓ ρJ Ω k² ω − EI k⁴ = 0, so ω_f − ω_b = 2Ω (kr)²/(1 + (kr)²) and
    ω_f ω_b = ω_R(Ω=0)² exactly. 16 elements; the split is a ratio of FE integrals of the same
    mode shape, its error is far below 0.1 %."""
    _, r, length = beam_constants()
    rpm = 3000.0
    omega = rpm * math.pi / 30
    model = beam_model(16, "pinned", "pinned")
    still = modal.modes(model, rpm=0, count=4).frequencies_hz
    spun = modal.modes(model, rpm=rpm, count=4)
    assert spun.families == ["lateral"] * 4
    assert spun.whirl == ["backward", "forward"] * 2
    for n in (1, 2):
        kr2 = (n * math.pi * r / length) ** 2
        split = 2 * omega * kr2 / (1 + kr2) / (2 * math.pi)
        f_b, f_f = spun.frequencies_hz[2 * n - 2: 2 * n]
        assert f_f - f_b == pytest.approx(split, rel=1e-3)
        assert math.sqrt(f_f * f_b) == pytest.approx(still[2 * n - 2], rel=1e-6)


def test_campbell_shapes_and_continuity():
    """`campbell` returns (speeds × modes) arrays, and the frequencies move with Ω no faster
    than the gyroscopic coupling allows: for a (v, w) pair with rotary-inertia energy share s
    (mass-normalised), the two-mode reduction ω² ∓ ω Ω g − ω0² = 0 with |g| ≤ 2s gives
    |dω/dΩ| ≤ |g| ≤ 2s, hence |Δf| ≤ 2 s_max Δrpm/60 Hz for every sorted mode index."""
    m = paper_model()
    speeds = [0.0, 100.0, 200.0]
    c = modal.campbell(m, rpm=speeds, count=8)
    np.testing.assert_array_equal(c.rpm, speeds)
    assert c.frequencies_hz.shape == (3, 8)
    assert len(c.families) == len(c.whirl) == 3
    assert all(len(row) == 8 for row in c.families + c.whirl)
    assert all(w is None for w in c.whirl[0])
    for row_f, row_w in zip(c.families[1:], c.whirl[1:]):
        assert all((w is not None) == (f == "lateral") for f, w in zip(row_f, row_w))
    assert np.all(np.diff(c.frequencies_hz, axis=1) >= 0)  # sorted at each speed
    for i, rpm in enumerate(speeds):
        np.testing.assert_allclose(c.frequencies_hz[i], modal.modes(m, rpm=rpm, count=8).frequencies_hz,
                                   rtol=1e-12)
    still = modal.modes(m, rpm=0, count=12)
    mr = assembly.band_to_dense(m.band("mass_rotary"))
    phi = still.shapes
    share = np.einsum("im,ij,jm->m", phi, mr, phi) / np.einsum("im,ij,jm->m", phi, m.mass, phi)
    bound = 2 * share.max() * 100.0 / 60.0
    step = np.abs(np.diff(c.frequencies_hz, axis=0))
    assert np.all(step <= bound + 1e-12 * c.frequencies_hz.max()), (step.max(), bound)
    # the lateral pairs do split: the change is not zero but of the first-order size s Δrpm/60
    assert step.max() >= 0.1 * share.max() * 100.0 / 60.0
