"""Linear stability of steady drilling with the regenerative bit (dsfem.analysis.delay_stability;
docs/theory/regenerative_bit.md): the plant against the FE matrices, the roots against the
characteristic equation det(I + H K) = 0, and convergence with the collocation, the modal cap
and the mesh."""

import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import EXAMPLES
from dsfem.analysis import delay_stability as ds
from dsfem.errors import InputError
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.drillstring import Model
from dsfem.model.subsystems import torsional_subsystem

RGD = EXAMPLES / "rgd_pdc.toml"
POINTS = [(20.0, 60.0), (20.0, 150.0), (40.0, 200.0), (5.0, 35.0)]  # (m/h, rpm)


def _refined(config, factor):
    d = config.to_dict()
    return config_from_dict({**d, "sections": [{**s, "elements": s["elements"] * factor}
                                               for s in d["sections"]]})


@pytest.fixture(scope="module")
def rgd():
    return Model(load_config(RGD), lateral=False)


def _root(plant, rock, rop_m_per_h, rpm, nodes=ds.DEFAULT_NODES):
    """The rightmost root, of a conjugate pair the one with Im s >= 0."""
    s = ds.delay_roots(plant, rock, rop_m_per_h / 3600, rpm * math.pi / 30, nodes)[0]
    return complex(s.real, abs(s.imag))


def test_receptance_matches_the_finite_element_matrices(rgd):
    plant = ds.bit_plant(rgd, f_max_hz=1e9)  # every mode: H is then exact
    Mt, Kt, Ct, bit_t, _ = torsional_subsystem(rgd)
    # the axial block of the model (top held): the re-assembly of axial_subsystem must equal it
    idx = np.nonzero(rgd.dof_family == "axial")[0]
    Ma, Ka, Ca = (m[np.ix_(idx, idx)] for m in (rgd.mass, rgd.stiffness, rgd.damping))
    M2, K2, C2, bit_a, top = ds.axial_subsystem(rgd, top_free=False)
    assert top == -1 and idx[bit_a] == rgd.bit_axial_dof
    np.testing.assert_allclose(M2, Ma, rtol=1e-12, atol=1e-12 * np.abs(Ma).max())
    np.testing.assert_allclose(K2, Ka, rtol=1e-12, atol=1e-12 * np.abs(Ka).max())
    for s in (0.3j, 2.0 + 11.0j, -0.5 + 70.0j):
        H = plant.receptance(s)
        h_t = np.linalg.solve(Mt * s**2 + Ct * s + Kt, np.eye(Mt.shape[0])[bit_t])[bit_t]
        h_a = np.linalg.solve(Ma * s**2 + Ca * s + Ka, np.eye(Ma.shape[0])[bit_a])[bit_a]
        assert H[1, 1] == pytest.approx(h_t, rel=1e-8)
        assert H[0, 0] == pytest.approx(h_a, rel=1e-8)
        assert abs(H[0, 1]) < 1e-12 * abs(H[0, 0]) and abs(H[1, 0]) < 1e-12 * abs(H[1, 1])


def test_static_compliance_of_the_dropped_modes_keeps_low_frequencies(rgd):
    full = ds.bit_plant(rgd, f_max_hz=1e9)
    capped = ds.bit_plant(rgd, f_max_hz=10.0)
    assert capped.modes < full.modes / 2
    for s in (0.5j, 3.0j):
        assert capped.receptance(s) == pytest.approx(full.receptance(s), rel=2e-3)
    # without the static compliance the capped receptance misses the dropped modes' share
    bare = capped.C @ np.linalg.solve(3.0j * np.eye(capped.modes) - capped.A, capped.B)
    assert abs(bare[0, 0] - full.receptance(3.0j)[0, 0]) > 10 * abs(capped.receptance(3.0j)[0, 0] - full.receptance(3.0j)[0, 0])


@pytest.mark.parametrize("rop,rpm", POINTS)
def test_roots_solve_the_characteristic_equation(rgd, rop, rpm):
    """An independent check: det(I + H(s) K(s)) = 0 at each of the rightmost roots, with H the
    receptance and K(s) = κ (1 − e^{−s t_n}) [1, −V/Ω] the linearised law."""
    plant = ds.bit_plant(rgd)
    rock = rgd.config.bit.rock
    roots = ds.delay_roots(plant, rock, rop / 3600, rpm * math.pi / 30)[:6]
    for s in roots:
        # scale: the det's terms are O(1 + |H K|)
        t_n = 2 * math.pi / (rock.blades * rpm * math.pi / 30)
        size = 1 + np.abs(plant.receptance(s)).max() * ds.bit_gains(rock).max() * abs(1 - np.exp(-s * t_n))
        assert abs(ds.characteristic(plant, rock, rop / 3600, rpm * math.pi / 30, s)) < 1e-8 * size, s


@pytest.mark.parametrize("rop,rpm", POINTS)
def test_rightmost_root_converges_with_the_chebyshev_nodes(rgd, rop, rpm):
    plant = ds.bit_plant(rgd)
    rock = rgd.config.bit.rock
    roots = [_root(plant, rock, rop, rpm, n) for n in (4, 8, ds.DEFAULT_NODES, 48)]
    errors = [abs(r - roots[-1]) for r in roots[:-1]]
    assert errors[2] < 1e-6 * abs(roots[-1]) and errors[1] <= max(errors[0], 1e-9), (roots, errors)


def test_rightmost_root_converges_with_the_modal_cap(rgd):
    rock = rgd.config.bit.rock
    exact = ds.bit_plant(rgd, f_max_hz=1e9)
    for rop, rpm in POINTS:
        ref = _root(exact, rock, rop, rpm)
        err = [abs(_root(ds.bit_plant(rgd, f), rock, rop, rpm) - ref) / abs(ref) for f in (6.0, ds.DEFAULT_F_MAX_HZ)]
        assert err[1] < 2e-3 and err[1] <= err[0], (rop, rpm, err)


def test_rightmost_root_converges_with_the_mesh(rgd):
    """Growth rate and frequency at 1x, 2x, 4x the elements: the changes shrink (about h²)."""
    rock = rgd.config.bit.rock
    roots = []
    for factor in (1, 2, 4):
        model = rgd if factor == 1 else Model(_refined(rgd.config, factor), lateral=False)
        plant = ds.bit_plant(model)
        roots.append([_root(plant, rock, rop, rpm) for rop, rpm in POINTS[:3]])
    roots = np.array(roots)
    first, second = np.abs(roots[1] - roots[0]), np.abs(roots[2] - roots[1])
    assert np.all(second < 0.5 * first), (first, second)
    assert np.all(second < 2e-4 * np.abs(roots[2])), second


def test_weight_feed_maps_over_wob_and_skips_a_bit_that_does_not_cut():
    d = load_config(RGD).to_dict()
    bit = {k: v for k, v in d["bit"].items() if k != "rop_m_per_h"}
    model = Model(config_from_dict({**d, "bit": bit, "top": {**d["top"], "feed": "weight"}}), lateral=False)
    rock = model.config.bit.rock
    w_f = rock.wear_flat_weight
    res = ds.delay_stability_map(model, [60.0, 120.0], wob=[0.5 * w_f, w_f + 5e3, w_f + 20e3])
    assert np.all(np.isnan(res.growth_rate[0])) and np.all(np.isfinite(res.growth_rate[1:]))
    # the steady ROP of each point: d = (W0 − σ a l)/(ζ ε a), V = d Ω/2π
    k_w = rock.cutting_ratio * rock.intrinsic_specific_energy * rock.radius
    assert res.rop_m_per_h[1, 1] == pytest.approx(5e3 / k_w * (120 * math.pi / 30) / (2 * math.pi) * 3600)
    # the weight-fed string has a free rigid-body drift, which is neutral and left out; the
    # rate-fed one at the same steady point differs (the top is held)
    rate = ds.delay_stability_map(Model(load_config(RGD), lateral=False), [120.0],
                                  rop_m_per_h=[res.rop_m_per_h[1, 1]])
    assert rate.wob_n[0, 0] == pytest.approx(w_f + 5e3)
    assert rate.growth_rate[0, 0] != pytest.approx(res.growth_rate[1, 1], rel=1e-6)


def test_map_is_consistent_with_point_roots(rgd):
    res = ds.delay_stability_map(rgd, [60.0, 150.0], rop_m_per_h=[20.0])
    plant = ds.bit_plant(rgd)
    s = _root(plant, rgd.config.bit.rock, 20.0, 150.0)
    assert res.growth_rate[0, 1] == pytest.approx(s.real, rel=1e-12)
    assert res.frequency_hz[0, 1] == pytest.approx(abs(s.imag) / (2 * math.pi), rel=1e-12)
    assert res.wob_n[0, 0] == pytest.approx(rgd.config.bit.rock.wear_flat_weight + 0.6 * 60e6 * 0.108
                                            * 2 * math.pi * (20 / 3600) / (60 * math.pi / 30))


@pytest.mark.parametrize("kwargs,word", [({"rop_m_per_h": [0.0]}, "rop_m_per_h"),
                                         ({"rop_m_per_h": [np.nan]}, "rop_m_per_h"),
                                         ({"wob": [1e4]}, "not wob"),
                                         ({"rop_m_per_h": [10.0], "nodes": 1}, "nodes")])
def test_bad_input_is_one_line(rgd, kwargs, word):
    with pytest.raises(InputError, match=word):
        ds.delay_stability_map(rgd, [100.0], **kwargs)


def test_cli_writes_the_columns_and_a_figure(tmp_path):
    out = tmp_path / "map"
    run = subprocess.run([sys.executable, "-m", "dsfem.cli", "stability", str(RGD), "--rop", "5:40:3",
                          "--rpm", "40:200:4", "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    lines = (out / "stability.csv").read_text().splitlines()
    assert lines[0] == "rop_m_per_h,rpm,wob_n,growth_rate_1_s,frequency_hz" and len(lines) == 13
    assert (out / "stability.png").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "dsfem.cli", "stability", str(RGD), "--wob", "1:2:2",
                          "--rpm", "40:200:4"], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--wob" in bad.stderr


# ----------------------------------------------------------------------------- torsional only

PIPE = {"title": "uniform drill pipe, torsional only, constant-speed table",
        "material": {"density": 7850.0, "youngs_modulus": 210e9, "shear_modulus": 76.923e9},
        "environment": {"gravity": 0.0},
        "sections": [{"name": "pipe", "length": 1000.0, "outer_diameter": 0.127,
                      "inner_diameter": 0.095, "elements": 50}],
        "top": {"rpm": 100.0}, "bit": {"axial": "fixed", "rop_m_per_h": 20.0,
                                       "rock": {"law": "rgd"}},
        "damping": {"mud_torsional": 0.05}}


def _pipe(elements):
    return Model(config_from_dict({**PIPE, "sections": [{**PIPE["sections"][0], "elements": elements}]}),
                 lateral=False)


def test_pipe_numbers_follow_the_definitions():
    model = _pipe(10)
    rock = model.config.bit.rock
    p = ds.pipe_numbers(model, 20 / 3600, 10.0)
    J = math.pi / 32 * (0.127**4 - 0.095**4)
    t_t = 1000.0 / math.sqrt(76.923e9 / 7850.0)
    K_t = (20 / 3600 / 10.0) * 0.108**2 * 60e6 * 4 / (2 * J * math.sqrt(76.923e9 * 7850.0))
    assert p.t_t == pytest.approx(t_t) and p.gain == pytest.approx(K_t * t_t, rel=1e-12)
    assert p.omega_bar == pytest.approx(t_t * rock.blades * 10.0 / (2 * math.pi))
    assert p.damping == pytest.approx(0.05 * t_t / (7850.0 * J))


def test_fe_roots_are_the_wave_equation_roots_of_the_torsional_only_case():
    model = _pipe(100)
    plant = ds.bit_plant(model, f_max_hz=1e9)
    rock = model.config.bit.rock
    for rpm in (60.0, 150.0, 250.0):
        omega = rpm * math.pi / 30
        p = ds.pipe_numbers(model, 20 / 3600, omega)
        for s in ds.delay_roots(plant, rock, 20 / 3600, omega)[:4]:
            wave = ds.pipe_root(s * p.t_t, p) / p.t_t
            assert abs(wave - s) < 1e-3 * abs(s), (rpm, s, wave)


def test_critical_speed_of_the_torsional_only_case_agrees_with_the_wave_equation():
    """Aarsnes & van de Wouw's nondimensional torsional model with distributed damping: the
    critical speed from the FE string converges to the wave equation's as h² (the FE
    discretisation's dispersion of the first torsional mode) and is within 1e-4 at 50 elements.
    The argument principle confirms that no other root is unstable just above it."""
    rop = 20 / 3600
    wave_rpm, wave_root = ds.pipe_critical_rpm(_pipe(10), rop, 100.0, 300.0)
    assert abs(wave_root.real) < 1e-8
    model = _pipe(10)
    below = ds.pipe_numbers(model, rop, 0.99 * wave_rpm * math.pi / 30)
    above = ds.pipe_numbers(model, rop, 1.01 * wave_rpm * math.pi / 30)
    assert ds.pipe_unstable_count(above) == 0 and ds.pipe_unstable_count(below) >= 1
    errors = []
    for elements in (25, 50, 100):
        model = _pipe(elements)
        plant = ds.bit_plant(model)
        fe_rpm = ds.critical_rpm(
            lambda r: ds.least_stable(plant, model.config.bit.rock, rop, r * math.pi / 30)[0] < 0,
            100.0, 300.0, 1e-10)
        errors.append((fe_rpm - wave_rpm) / wave_rpm)
        _, f_hz = ds.least_stable(plant, model.config.bit.rock, rop, fe_rpm * math.pi / 30)
        assert 2 * math.pi * f_hz * ds.pipe_numbers(model, rop, 1.0).t_t == pytest.approx(wave_root.imag, rel=1e-3)
    assert abs(errors[1]) < 1e-4, errors
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.2) and errors[1] / errors[2] == pytest.approx(4.0, rel=0.2), errors


def test_report_page_shows_the_regenerative_map(rgd, tmp_path):
    from dsfem.io.report import build_report

    ds.delay_stability_map(rgd, [40.0, 200.0], rop_m_per_h=[5.0, 40.0]).write(tmp_path / "rgd" / "rgd_pdc")
    page = build_report(tmp_path)
    assert "Regenerative bit: linear stability with the delay" in page and "rgd/rgd_pdc/stability.csv" in page


def test_the_regenerative_section_is_declared_and_reads_as_before(rgd, tmp_path):
    """The section comes from the map's declaration (its manifest entry) and holds what the
    hand-written layout drew (tests/legacy_report_sections.py), counts of unstable points
    included, for two maps."""
    from legacy_report_sections import (_regenerative_folders, _regenerative_section,
                                        legacy_section, section_html)

    from dsfem.io.report import build_report
    from dsfem.io.results import read_manifest

    result = ds.delay_stability_map(rgd, [40.0, 200.0], rop_m_per_h=[5.0, 40.0])
    unstable = result.summary()["unstable_points"]
    result.write(tmp_path / "rgd" / "rgd_pdc")
    result.write(tmp_path / "rgd" / "again")
    spec = read_manifest(tmp_path / "rgd" / "rgd_pdc")["results"]["stability"]["report"]
    assert spec["section"] == "regenerative"
    page = build_report(tmp_path)
    folders = _regenerative_folders(tmp_path)
    assert len(folders) == 2
    assert section_html(page, "regenerative") == legacy_section(tmp_path, _regenerative_section,
                                                                folders)
    assert f'data-key="unstable_points" data-scale="1.0" data-fmt="d">{unstable}<' in page


def test_cli_maps_a_weight_fed_bit_over_wob(tmp_path):
    text = RGD.read_text().replace('feed = "rate"', 'feed = "weight"').replace(
        "rop_m_per_h = 20 ", "# rop_m_per_h = 20 ")
    config = tmp_path / "weight.toml"
    config.write_text(text)
    out = tmp_path / "map"
    run = subprocess.run([sys.executable, "-m", "dsfem.cli", "stability", str(config), "--wob",
                          "5e3:30e3:3", "--rpm", "60:120:2", "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    rows = [line.split(",") for line in (out / "stability.csv").read_text().splitlines()[1:]]
    assert [float(r[2]) for r in rows] == [5e3, 5e3, 17.5e3, 17.5e3, 30e3, 30e3]
    assert rows[0][3] == "nan" and rows[2][3] != "nan"  # 5 kN is below sigma a l = 6.48 kN: no cut
    bad = subprocess.run([sys.executable, "-m", "dsfem.cli", "stability", str(config), "--rop", "5:10:2",
                          "--rpm", "60:120:2"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--rop: not with top.feed" in bad.stderr


def test_single_threaded_blas_restores_the_thread_counts():
    from dsfem.io import blas

    handles = blas._openblas_handles()
    if not handles:
        pytest.skip("no OpenBLAS loaded in this process")
    before = [int(get()) for _, get in handles]
    with blas.single_threaded_blas():
        assert all(int(get()) == 1 for _, get in handles)
    assert [int(get()) for _, get in handles] == before
