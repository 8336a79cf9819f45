"""The derivation itself (docs/theory/kinematics.md and energies.md) and the generate stage
(its compare switch, determinism).

Kinematics are rebuilt here from rotation matrices written independently; energies are compared
with the formulas of docs/theory/energies.md typed in here. The generator is run as a subprocess
under two hash seeds (byte-identical, up to date) and its staleness check is made to fire.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

from conftest import ROOT  # noqa: E402

sys.path.insert(0, str(ROOT / "derive"))

import generate  # noqa: E402
import kernels as K  # noqa: E402
import symbolic as S  # noqa: E402

HASH_SEEDS = ("0", "12345")


@pytest.fixture(scope="module", autouse=True)
def hash_seed_runs():
    """Start `generate.py --check` under each seed at module start; they run beside the tests."""
    procs = {}
    for seed in HASH_SEEDS:
        env = dict(os.environ, PYTHONHASHSEED=seed)
        procs[seed] = subprocess.Popen([sys.executable, str(ROOT / "derive" / "generate.py"), "--check"],
                                       cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                       text=True)
    yield procs
    for proc in procs.values():
        if proc.poll() is None:
            proc.kill()
        proc.communicate()


@pytest.fixture(scope="module")
def rendered():
    return generate.render_all()


# ------------------------------------------------------------------------------------------
# kinematics (docs/theory/kinematics.md), rebuilt here
# ------------------------------------------------------------------------------------------
t = sp.Symbol("t", real=True)


def rotation_about(axis, a):
    c, s = sp.cos(a), sp.sin(a)
    return {
        "x": sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def angle_functions():
    return (sp.Function("theta_y", real=True)(t), sp.Function("theta_z", real=True)(t),
            sp.Function("psi", real=True)(t))


def trig_zero(expr):
    """Exact zero test for polynomials in sin/cos of the angles (cheaper than simplify)."""
    expr = sp.expand(expr).subs({sp.sin(a) ** 2: 1 - sp.cos(a) ** 2 for a in angle_functions()})
    return sp.expand(expr) == 0


def test_rotation_is_bending_then_spin():
    """θz about Z, then θy about the new y, then ψ about the deformed axis
    (docs/theory/kinematics.md)."""
    th_y, th_z, psi = angle_functions()
    R = S.cross_section_angular_velocity()["rotation"]
    want = rotation_about("z", th_z) * rotation_about("y", th_y) * rotation_about("x", psi)
    assert (R - want).applyfunc(sp.expand) == sp.zeros(3, 3)
    assert all(trig_zero(x) for x in R.T * R - sp.eye(3))
    # and not the spin-first sequence that the transcript lists (docs/theory/kinematics.md,
    # Decision)
    spin_first = rotation_about("x", psi) * rotation_about("z", th_z) * rotation_about("y", th_y)
    assert not all(trig_zero(x) for x in R - spin_first)


def test_axis_direction_matches_bending_slopes():
    """The deformed axis R·e_x = (1, θz, −θy) to first order: θz = v′ and θy = −w′."""
    th_y, th_z, psi = angle_functions()
    eps = sp.Symbol("eps")
    axis = S.cross_section_angular_velocity()["rotation"][:, 0].subs({th_y: eps * th_y, th_z: eps * th_z})
    first = axis.applyfunc(lambda x: sp.series(x, eps, 0, 2).removeO().subs(eps, 1))
    assert first == sp.Matrix([1, th_z, -th_y])


def test_exact_angular_velocity_from_rotation_matrices():
    th_y, th_z, psi = angle_functions()
    R = rotation_about("z", th_z) * rotation_about("y", th_y) * rotation_about("x", psi)
    W = R.T * R.diff(t)
    assert all(trig_zero(x) for x in W + W.T)  # a skew tensor
    mine = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])  # body-frame components
    derived = S.cross_section_angular_velocity()["omega_exact"]
    assert all(trig_zero(x) for x in derived - mine)
    # the classical closed forms
    dy, dz, dpsi = th_y.diff(t), th_z.diff(t), psi.diff(t)
    assert trig_zero(derived[0] - (dpsi - sp.sin(th_y) * dz))
    assert trig_zero(derived[1] ** 2 + derived[2] ** 2 - (dy**2 + sp.cos(th_y) ** 2 * dz**2))


def test_truncated_angular_velocity_is_reference_section_2():
    w = S.cross_section_angular_velocity()
    a_y, a_z, ad_y, ad_z, pd = w["symbols"]
    assert sp.expand(w["omega_x"] - (pd - ad_z * a_y)) == 0
    assert sp.expand(w["omega_yz_sq"] - (ad_y**2 + ad_z**2)) == 0


def test_truncation_error_is_fourth_order():
    """Independently of the series code: exact − truncated shrinks like ε⁴ (ω_x) and ε⁴ (ω_y²+ω_z²)
    when the bending angles and their rates scale with ε."""
    w = S.cross_section_angular_velocity()
    a_y, a_z, ad_y, ad_z, pd = w["symbols"]
    th_y, th_z, psi = angle_functions()
    values = {a_y: sp.Rational(3, 10), a_z: sp.Rational(-7, 10), ad_y: sp.Rational(11, 10),
              ad_z: sp.Rational(-13, 10), pd: sp.Rational(5, 1)}
    ex = w["omega_exact"]

    def errors(eps):
        scaled = {a_y: eps * values[a_y], a_z: eps * values[a_z], ad_y: eps * values[ad_y],
                  ad_z: eps * values[ad_z], pd: values[pd]}
        subs = {th_y.diff(t): scaled[ad_y], th_z.diff(t): scaled[ad_z], psi.diff(t): scaled[pd]}
        exact = ex.subs(subs).subs({th_y: scaled[a_y], th_z: scaled[a_z], psi: sp.Rational(2, 7)})
        e_x = exact[0] - w["omega_x"].subs(scaled)
        e_yz = exact[1] ** 2 + exact[2] ** 2 - w["omega_yz_sq"].subs(scaled)
        return abs(float(sp.N(e_x, 40))), abs(float(sp.N(e_yz, 40)))

    (x1, yz1), (x2, yz2) = errors(sp.Rational(1, 100)), errors(sp.Rational(1, 200))
    assert x1 / x2 == pytest.approx(16.0, rel=1e-2)
    assert yz1 / yz2 == pytest.approx(16.0, rel=1e-2)


# ------------------------------------------------------------------------------------------
# energies (docs/theory/energies.md)
# ------------------------------------------------------------------------------------------
def _density_symbols():
    r = lambda names: sp.symbols(names, real=True)  # noqa: E731  (same names as derive/)
    return {
        "u": r("u"), "ud": r("ud"), "vd": r("vd"), "wd": r("wd"), "phid": r("phid"),
        "up": r("u'"), "vp": r("v'"), "wp": r("w'"), "phip": r("phi'"), "vpp": r("v''"), "wpp": r("w''"),
    }


def test_kinetic_energy_density_is_reference():
    dens = S.energy_densities()
    a_y, a_z, ad_y, ad_z, phid = dens["symbols"]
    s = _density_symbols()
    Ip, ID, W = S.rho * S.J, S.rho * S.I, S.Omega
    T_ref = (sp.Rational(1, 2) * S.rho * S.A * (s["ud"] ** 2 + s["vd"] ** 2 + s["wd"] ** 2)
             + sp.Rational(1, 2) * ID * (ad_y**2 + ad_z**2) + sp.Rational(1, 2) * Ip * (W + phid) ** 2
             - Ip * W * a_y * ad_z - Ip * phid * a_y * ad_z)
    assert phid == s["phid"]
    assert sp.expand(dens["T"] - T_ref) == 0


def test_strain_and_potential_energy_density_are_reference():
    dens = S.energy_densities()
    s = _density_symbols()
    EA = S.E * S.A
    strain = s["up"] + sp.Rational(1, 2) * (s["vp"] ** 2 + s["wp"] ** 2)
    U_ref = (sp.Rational(1, 2) * EA * strain**2 + sp.Rational(1, 2) * S.E * S.I * (s["vpp"] ** 2 + s["wpp"] ** 2)
             + sp.Rational(1, 2) * S.G * S.J * s["phip"] ** 2)
    assert sp.expand(dens["U"] - U_ref) == 0
    # the expansion of ½EAε² (docs/theory/energies.md): axial + axial-bending coupling + quartic
    split = (sp.Rational(1, 2) * EA * s["up"] ** 2
             + sp.Rational(1, 2) * EA * s["up"] * (s["vp"] ** 2 + s["wp"] ** 2)
             + sp.Rational(1, 8) * EA * (s["vp"] ** 2 + s["wp"] ** 2) ** 2)
    assert sp.expand(sp.Rational(1, 2) * EA * strain**2 - split) == 0
    g = sp.Symbol("g", nonnegative=True)
    assert sp.expand(dens["V"] + S.rho * S.A * g * s["u"]) == 0  # x points down


def test_rotational_energy_split_into_the_five_terms():
    """element_matrices()["parts"] are exactly the five terms of ½I_p(Ω+φ̇)² + ½I_D(θ̇y²+θ̇z²)
    − I_pΩθyθ̇z − I_pφ̇θyθ̇z, grouped by what they become (docs/theory/energies.md)."""
    parts = S.element_matrices()["parts"]
    a_y, a_z, ad_y, ad_z, phid = S.energy_densities()["symbols"]
    Ip, ID, W = S.rho * S.J, S.rho * S.I, S.Omega
    expected = {
        "torsion": sp.Rational(1, 2) * Ip * phid**2,  # -> Mφ
        "rotary": sp.Rational(1, 2) * ID * (ad_y**2 + ad_z**2),  # -> Mr
        "gyro": -Ip * W * a_y * ad_z,  # -> G (per unit Ω)
        "coupling": -Ip * phid * a_y * ad_z,  # -> Me (state dependent)
        "constant": sp.Rational(1, 2) * Ip * W**2 + Ip * W * phid,  # no force at constant Ω
    }
    assert sorted(parts) == sorted(expected)
    for name, want in expected.items():
        assert sp.expand(parts[name] - want) == 0, name
    assert sp.expand(sum(parts.values()) - S.energy_densities()["rotational"]) == 0


def test_element_integration_is_exact():
    assert S.integrate_element(S.xi**3) == S.l / 4
    assert S.integrate_element(1 + S.xi) == sp.Rational(3, 2) * S.l


# ------------------------------------------------------------------------------------------
# generate stage
# ------------------------------------------------------------------------------------------
def test_render_all_equals_committed_files(rendered):
    committed = {p.name for p in (ROOT / "generated").iterdir() if p.is_file()}
    assert set(rendered) == committed - {"README.md"}
    for name, text in rendered.items():
        assert (ROOT / "generated" / name).read_text() == text, f"generated/{name} is stale"


def test_generated_headers(rendered):
    digest = generate.input_hash()
    for name, text in rendered.items():
        if not name.endswith(".py"):
            continue
        head = text.splitlines()[:6]
        assert head[0] == "# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`."
        assert f"# inputs sha256: {digest}" in head
        if name == "contact_kernels.py":  # node kernels: their own derivation and template
            assert "# derivation: derive/contact.py, derive/kernels.py" in head
            assert "# template:   derive/templates/contact_kernels.py.j2" in head
        elif name == "wall_kernels.py":  # the held model's wall friction: its own too
            assert "# derivation: derive/wall.py, derive/kernels.py" in head
            assert "# template:   derive/templates/wall_kernels.py.j2" in head
        elif name != "__init__.py":
            assert "# derivation: derive/symbolic.py, derive/kernels.py" in head
            assert "# template:   derive/templates/kernels.py.j2" in head
        if name != "__init__.py":
            assert any(line.startswith(f"# sympy {sp.__version__};") and "operations" in line for line in head)
    assert sp.__version__ == "1.14.0"  # pinned (pyproject): generated/ depends on it byte for byte


def test_check_reports_up_to_date(rendered, tmp_path, capsys):
    generate.write(rendered, tmp_path)
    assert generate.check(rendered, tmp_path) == 0
    assert "up to date" in capsys.readouterr().out


def test_check_detects_an_altered_file(rendered, tmp_path, capsys):
    generate.write(rendered, tmp_path)
    target = tmp_path / "element_kernels.py"
    lines = target.read_text().splitlines(True)
    k = next(i for i, line in enumerate(lines) if line.strip().startswith("out[0, 0] ="))
    original = lines[k]
    lines[k] = original.replace("out[0, 0] =", "out[0, 0] = 2.0*")
    target.write_text("".join(lines))
    assert generate.check(rendered, tmp_path) == 1
    out = capsys.readouterr().out
    assert "--- generated/element_kernels.py (committed)" in out
    assert "+++ generated/element_kernels.py (derived)" in out
    assert "@@" in out
    assert "-" + lines[k] in out and "+" + original in out
    assert "stale in 1 file(s)" in out


def test_check_detects_missing_and_extra_files(rendered, tmp_path, capsys):
    generate.write(rendered, tmp_path)
    (tmp_path / "manifest.json").unlink()
    (tmp_path / "old_kernels.py").write_text("# left over\n")
    assert generate.check(rendered, tmp_path) == 1
    out = capsys.readouterr().out
    assert "stale in 2 file(s)" in out
    assert "generated/manifest.json" in out and "generated/old_kernels.py" in out


@pytest.mark.parametrize("seed", HASH_SEEDS)
def test_generate_check_is_deterministic_across_hash_seeds(seed, hash_seed_runs):
    """Under each PYTHONHASHSEED the derivation reproduces the committed files byte for byte."""
    out, err = hash_seed_runs[seed].communicate(timeout=300)
    assert hash_seed_runs[seed].returncode == 0, out[-3000:] + err[-3000:]
    assert "generated/ is up to date with derive/." in out


def test_generator_refuses_symbols_no_input_provides():
    bad = K.KernelSpec("uses_omega", "element_kernels", "Ω is not a kernel input.",
                       sp.Matrix([[S.Omega * S.l]]), ("props",))
    with pytest.raises(ValueError, match="Omega"):
        generate.print_kernel(bad)
    state_in_props_kernel = K.KernelSpec("uses_state", "element_kernels", "e is not declared.",
                                         sp.Matrix([[S.e[0] * S.l]]), ("props",))
    with pytest.raises(ValueError, match="e_u1"):
        generate.print_kernel(state_in_props_kernel)
