"""Severity maps and recommendations with the regenerative bit (dsfem.analysis.rock_severity;
docs/guide/regenerative_bit.md): the axis follows the feed, each point is the simulation of its
config (SSI, stick fraction and bit bounce equal a direct run), the velocity-weakening law at the
same points, resume and Ctrl-C through the sweep engine, the recommendation and its axis, and the
CLI's one-line errors."""

import json
import math
import os
import signal

import numpy as np
import pytest

from conftest import EXAMPLES
from dsfem import cli
from dsfem.analysis import rock_severity as rs
from dsfem.analysis.severity import SweepSettings
from dsfem.analysis.stickslip import simulate
from dsfem.distributed import engine
from dsfem.errors import InputError, RangeError
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.drillstring import Model

RGD = EXAMPLES / "rgd_pdc.toml"
SHORT = SweepSettings(duration_s=6.0, window_s=3.0)


@pytest.fixture(scope="module")
def rate_fed():
    return load_config(RGD)


@pytest.fixture(scope="module")
def weight_fed():
    d = load_config(RGD).to_dict()
    bit = {k: v for k, v in d["bit"].items() if k != "rop_m_per_h"}
    return config_from_dict({**d, "bit": bit, "top": {**d["top"], "feed": "weight"}})


def test_the_axis_follows_the_feed_and_the_steady_point(rate_fed, weight_fed):
    """Rate-fed (or axially fixed): ROP; a constant hook load: WOB. The steady WOB and ROP of a
    point are each other's inverse (W0 = ζ ε a 2π V/Ω + σ a l)."""
    assert rs.rock_axis(rate_fed) == "rop_m_per_h" and rs.rock_axis(weight_fed) == "wob_n"
    rock = rate_fed.bit.rock
    w = rs.steady_wob(rock, 20.0, 110.0)
    d = 2 * math.pi * (20 / 3600) / (110 * math.pi / 30)
    assert w == pytest.approx(0.6 * 60e6 * 0.108 * d + 60e6 * 0.108 * 1e-3, rel=1e-12)
    assert rs.steady_rop(rock, w, 110.0) == pytest.approx(20.0, rel=1e-12)
    cfg = rs.rock_point_config(rate_fed, 40.0, 70.0, "constant_speed")
    assert cfg.bit.rop_m_per_h == 40.0 and cfg.top.rpm == 70.0
    assert cfg.bit.wob == pytest.approx(rs.steady_wob(rock, 40.0, 70.0), rel=1e-12)
    with pytest.raises(RangeError, match=r"wob: values must be > the wear-flat force"):
        rs.check_rock_grid(weight_fed, [5e3, 2e4], [100.0])
    with pytest.raises(RangeError, match=r"rop_m_per_h: values must be > 0 and < 10000 m/h"):
        rs.check_rock_grid(rate_fed, [0.0, 20.0], [100.0])
    vw = rs.velocity_weakening_config(weight_fed, "paper")
    assert vw.bit.rock is None and vw.top.feed is None and vw.bit.friction.law == "paper"
    with pytest.raises(InputError, match="compare_law = 'nope': must be one of"):
        rs.velocity_weakening_config(weight_fed, "nope")


def test_a_rate_fed_map_beside_the_velocity_weakening_law(rate_fed, tmp_path):
    """2 x 2 over ROP x rpm with the paper's law at the same points: every point's metrics are
    those of a direct simulation of its config (SSI, stick fraction, bounce fraction equal);
    the velocity-weakening points run at the regenerative point's steady WOB; the files; a
    second run resumes (nothing recomputed)."""
    res = rs.rock_sweep(rate_fed, [20.0, 60.0], [70.0, 110.0], "constant_speed", tmp_path, SHORT,
                        compare_law="paper", scheduler=engine.SERIAL)
    assert res.axis == "rop_m_per_h" and res.failed == 0 and res.computed == 4
    assert res.stability.growth_rate.shape == (2, 2)
    np.testing.assert_allclose(res.steady_rop, [[20.0, 20.0], [60.0, 60.0]])
    i, j = 1, 0  # 60 m/h, 70 rpm
    direct = simulate(Model(rs.rock_point_config(rate_fed, 60.0, 70.0, "constant_speed"),
                            lateral=False), duration=SHORT.duration_s, window_s=SHORT.window_s,
                      dt_out=SHORT.dt_out_s)
    met = res.records[i * 2 + j]["metrics"]
    for key in ("ssi", "stick_fraction", "bounce_fraction", "rop_mean_m_per_h"):
        assert met[key] == pytest.approx(direct.metrics[key], rel=1e-12, abs=1e-15), key
    t, depth = direct.series["t_s"], direct.series["depth_of_cut_m"]
    window = t >= t[-1] - SHORT.window_s - 1e-9
    assert direct.metrics["bounce_fraction"] == pytest.approx(np.mean(depth[window] <= 0.0))
    assert res.bounce_fraction[i, j] == met["bounce_fraction"]
    other = res.compare
    assert other.law == "paper" and other.failed == 0
    for a, b in zip(res.records, other.records):
        assert b["metrics"]["steady_wob_n"] == a["metrics"]["steady_wob_n"]
        assert b["metrics"].get("bounce_fraction") is None  # no depth of cut with that law
    assert np.isnan(other.bounce_fraction).all()
    header = (tmp_path / "severity.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["controller", "rop_m_per_h", "rpm"] and "bounce_fraction" in header
    for name in ("ssi_map.png", "law_comparison.png", "delay_stability.csv", "summary.json",
                 "compare_paper/severity.csv", "compare_paper/summary.json"):
        assert (tmp_path / name).stat().st_size > 0, name
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["axis"] == "rop_m_per_h" and summary["compare"]["law"] == "paper"
    again = rs.rock_sweep(rate_fed, [20.0, 60.0], [70.0, 110.0], "constant_speed", tmp_path, SHORT,
                          compare_law="paper", scheduler=engine.SERIAL)
    assert (again.computed, again.skipped) == (0, 4)
    assert (again.compare.computed, again.compare.skipped) == (0, 4)
    np.testing.assert_array_equal(again.ssi, res.ssi)
    with pytest.raises(ValueError, match="different settings"):
        rs.rock_sweep(rate_fed, [20.0, 60.0], [70.0, 110.0], "constant_speed", tmp_path,
                      SweepSettings(duration_s=8.0, window_s=3.0), scheduler=engine.SERIAL)


def test_ctrl_c_keeps_the_finished_points_and_resumes(rate_fed, tmp_path):
    """SIGINT after the first point of a serial rock sweep: KeyboardInterrupt, the finished
    point's record kept; the same call again computes only the rest."""
    def interrupt(done, total, record=None):
        if done == 1:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        rs.rock_sweep(rate_fed, [20.0, 40.0], [90.0, 110.0], "constant_speed", tmp_path, SHORT,
                      scheduler=engine.SERIAL, progress=interrupt)
    kept = engine.load_records(tmp_path)
    assert 1 <= len(kept) < 4
    res = rs.rock_sweep(rate_fed, [20.0, 40.0], [90.0, 110.0], "constant_speed", tmp_path, SHORT,
                        scheduler=engine.SERIAL)
    assert res.skipped == len(kept) and res.computed == 4 - len(kept) and res.failed == 0


def test_a_weight_fed_recommendation_names_its_axis(weight_fed, tmp_path):
    """WOB x rpm under a constant hook load, two controllers: the envelope runs over WOB, the
    recommended point is the free point inside it with the largest steady ROP, and the
    recommendation says which axis it is on."""
    rec = rs.rock_recommend(weight_fed, ["constant_speed", "soft"], [12e3, 30e3], [60.0, 150.0],
                            tmp_path, SHORT, scheduler=engine.SERIAL)
    d = json.loads((tmp_path / "recommendation.json").read_text())
    assert d["axis"] == "wob_n" and d["axis_unit"] == "N"
    for name, m in rec.maps.items():
        assert m.axis == "wob_n" and m.failed == 0
        env = m.envelope()
        inside = [(float(m.steady_rop[i, j]), i, j) for i in range(2) for j in range(2)
                  if np.isfinite(env[j]) and m.values[i] <= env[j]]
        best = rec.best[name]
        if not inside:
            assert best is None
            continue
        rop, i, j = max(inside)
        assert best["wob_n"] == m.values[i] and best["rpm"] == m.rpm[j]
        assert best["steady_rop_m_per_h"] == pytest.approx(rs.steady_rop(
            weight_fed.bit.rock, m.values[i], m.rpm[j]), rel=1e-12)
        assert d["controllers"][name]["envelope"][0].keys() == {"rpm", "max_wob_n"}
    assert (tmp_path / "envelopes.png").stat().st_size > 0


def test_the_cli_takes_the_axis_of_the_feed_in_one_line(tmp_path, capsys, weight_fed):
    from test_cli import error_line

    weight = tmp_path / "weight.toml"
    weight.write_text(RGD.read_text().replace('feed = "rate"', 'feed = "weight"').replace(
        "rop_m_per_h = 20 ", "# rop_m_per_h = 20 "))
    out = str(tmp_path / "o")
    cases = [
        (["sweep", str(RGD), "--wob", "1e4:2e4:2", "--rpm", "60:120:2", "--out", out],
         '--wob: only with top.feed = "weight"'),
        (["sweep", str(RGD), "--rpm", "60:120:2", "--out", out], "--rop: required for this [bit.rock]"),
        (["sweep", str(weight), "--rop", "10:20:2", "--rpm", "60:120:2", "--out", out],
         '--rop: not with top.feed = "weight"'),
        (["sweep", str(weight), "--wob", "1e3:2e4:2", "--rpm", "60:120:2", "--out", out],
         "--wob 1e3:2e4:2: values must be > the wear-flat force"),
        (["sweep", str(EXAMPLES / "khulief2007.toml"), "--rop", "10:20:2", "--rpm", "60:120:2",
          "--out", out], "--rop: only for a [bit.rock] config"),
        (["sweep", str(EXAMPLES / "khulief2007.toml"), "--wob", "1e4:2e4:2", "--rpm", "60:120:2",
          "--compare-law", "paper", "--out", out], "--compare-law: only for a [bit.rock] config"),
        (["sweep", str(EXAMPLES / "khulief2007.toml"), "--rpm", "60:120:2", "--out", out],
         "--wob: required"),
        (["recommend", str(RGD), "--rpm", "60:120:2", "--out", out], "--rop: required"),
    ]
    for argv, text in cases:
        assert cli.main(argv) == 2, argv
        assert text in error_line(capsys), argv
    assert not (tmp_path / "o").exists()


def test_the_cli_sweep_and_its_section_on_the_report_page(tmp_path, capsys):
    """`dsfem sweep` on a [bit.rock] config with --compare-law (as make run does, smaller): exit
    0, its files, and the report page's declared section with both laws' columns and the maps."""
    from dsfem.io.report import build_report

    out = tmp_path / "rgd_sweep"
    argv = ["sweep", str(RGD), "--rop", "20:40:2", "--rpm", "90:110:2", "--duration", "4",
            "--window", "2", "--compare-law", "paper", "--scheduler", "serial", "--out", str(out)]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "regenerative bit over rop_m_per_h x rpm: 4 points (4 computed" in text
    assert "paper law at the same points" in text
    page = build_report(tmp_path)
    start = page.index('<section id="rock_severity">')
    section = page[start:page.index("</section>", start)]
    assert "rgd_sweep/summary.json" in section and "rgd_sweep/compare_paper/summary.json" in section
    assert section.count("<img") == 3  # the rgd map, the comparison, the paper law's map
    assert "law_comparison.png" in section or "same points" in section
    assert 'id="regenerative"' not in page  # the sweep's delay map is not a `dsfem stability` map
