"""Buckling (docs/theory/borehole.md): one check in the model, used by every analysis.

The buckling WOB is where the lowest eigenvalue of the lateral stiffness Ke + Kg with the static
tension reaches zero. Past it the model has no valid state: modes, simulate, transient and
stability refuse it with one line; sweeps record such points as `buckled`; envelopes and
recommendations stay below it.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

import dsfem
from dsfem import cli
from dsfem.model.drillstring import BucklingError, Model
from dsfem.analysis.severity import SweepSettings, recommend
from dsfem.analysis.stability import stability_map
from conftest import EXAMPLES, PAPER

TF = EXAMPLES / "torque_feedback.toml"


def lowest_lateral_eigenvalue(config, wob):
    """Independent of the bisection: the dense lowest eigenvalue of K's lateral block."""
    m = Model(config.with_bit(wob=wob))
    lat = np.nonzero(m.dof_family == "lateral")[0]
    k = m.stiffness[np.ix_(lat, lat)]
    return sla.eigh(k, eigvals_only=True, subset_by_index=[0, 0])[0]


def write_config(tmp_path, text, name="case.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def error_line(capsys):
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("dsfem: error: ")
    return lines[0]


def test_paper_string_buckles_near_170_kN(paper):
    crit = paper.buckling_wob
    assert 169e3 < crit < 172e3  # about 170.5 kN with the bit held laterally (theory/borehole)
    # the lowest lateral eigenvalue changes sign there (a dense check, not the bisection)
    assert lowest_lateral_eigenvalue(paper.config, crit * (1 - 1e-4)) > 0
    assert lowest_lateral_eigenvalue(paper.config, crit * (1 + 1e-4)) < 0
    assert not paper.buckled
    assert Model(paper.config.with_bit(wob=crit * 1.001)).buckled


def test_axial_torsional_model_uses_the_same_lateral_check(paper):
    """Model(lateral=False) holds the lateral DOFs, but the string still buckles laterally."""
    flat = Model(paper.config.with_bit(wob=175e3), lateral=False)
    assert flat.buckling_wob == pytest.approx(paper.buckling_wob, rel=1e-6)
    assert flat.buckled
    with pytest.raises(BucklingError, match="buckling WOB 170"):
        flat.check_buckling()


def test_message_names_wob_buckling_wob_and_section(paper):
    with pytest.raises(BucklingError) as info:
        Model(paper.config.with_bit(wob=175e3)).check_buckling()
    text = str(info.value)
    assert "\n" not in text
    assert "bit.wob = 175000 N" in text and "buckling WOB 170.6 kN" in text
    assert "'drill collar'" in text and "above the bit" in text


def test_huge_wob_compresses_the_whole_string(paper):
    with pytest.raises(BucklingError, match="whole string is in compression"):
        Model(paper.config.with_bit(wob=2e6)).check_buckling()


@pytest.mark.parametrize("command", [
    ["simulate", "--duration", "1"],
    ["modes"],
    ["transient", "--case", "initial-velocity", "--duration", "0.1"],
])
def test_cli_refuses_a_buckled_string(tmp_path, capsys, command):
    cfg = write_config(tmp_path, PAPER.read_text().replace("wob = 100e3", "wob = 175e3"))
    out = tmp_path / "out"
    args = [command[0], str(cfg), *command[1:]] + ([] if command[0] == "modes" else ["--out", str(out)])
    assert cli.main(args) == 2
    line = error_line(capsys)
    assert "bit.wob = 175000 N" in line and "buckling WOB 170.6 kN" in line
    assert not out.exists()


def test_mud_as_dense_as_steel_buckles_at_the_paper_wob(tmp_path, capsys):
    """With mud of 7849 kg/m³ the string weighs almost nothing: W0 = 100 kN compresses it all."""
    cfg = write_config(tmp_path, PAPER.read_text().replace("mud_density = 0", "mud_density = 7849"))
    assert cli.main(["simulate", str(cfg), "--duration", "1"]) == 2
    line = error_line(capsys)
    assert "bit.wob = 100000 N" in line and "buckles" in line


def test_stability_refuses_a_single_buckled_point(capsys):
    assert cli.main(["stability", str(TF), "--wob", "250e3", "--rpm", "240"]) == 2
    assert "bit.wob = 250000 N: the string buckles" in error_line(capsys)


def test_stability_map_marks_buckled_points(tmp_path, capsys):
    model = dsfem.load(TF)
    res = stability_map(model, [100e3, 160e3, 180e3, 250e3], [60.0, 240.0])
    np.testing.assert_array_equal(res.buckled[:, 0], [False, False, True, True])
    assert np.all(np.isfinite(res.growth_rate[:2])) and np.all(np.isnan(res.growth_rate[2:]))
    assert not res.stable[2:].any()
    out = tmp_path / "map"
    assert cli.main(["stability", str(TF), "--wob", "100e3:250e3:4", "--rpm", "240",
                     "--out", str(out)]) == 0
    assert "2 buckled (W0 >= 170.6 kN" in capsys.readouterr().out
    rows = (out / "stability.csv").read_text().strip().splitlines()
    assert rows[0].endswith(",buckled")
    assert [r.split(",")[-1] for r in rows[1:]] == ["0", "0", "1", "1"]


def test_sweep_past_buckling_records_buckled_and_recommends_below(tmp_path):
    """A sweep over WOB up to 2 MN. The buckled points are neither ok nor
    failed, the envelope and the recommendation stay below the buckling WOB, and
    recommendation.json states it."""
    cfg = dsfem.load(PAPER).config
    settings = SweepSettings(duration_s=3.0, window_s=1.5)
    wob = [50e3, 120e3, 175e3, 2e6]
    rec = recommend(cfg, ["constant_speed"], wob, [240.0], tmp_path, settings, scheduler="serial")
    m = rec.maps["constant_speed"]
    assert list(m.status[:, 0]) == ["ok", "ok", "buckled", "buckled"]
    assert m.failed == 0 and m.buckled == 2
    buckled = [r for r in m.records if r["status"] == "buckled"]
    assert all("buckling WOB 170.6 kN" in r["error"] for r in buckled)
    d = json.loads((tmp_path / "recommendation.json").read_text())
    crit = d["buckling_wob_n"]
    assert crit == pytest.approx(dsfem.load(PAPER).buckling_wob)
    c = d["controllers"]["constant_speed"]
    assert c["buckling_wob_n"] == crit and c["buckled_points"] == 2 and c["failed"] == 0
    for env in c["envelope"] + c["linear_envelope"]:
        assert env["max_wob_n"] is None or env["max_wob_n"] < crit
    if c["recommended"] is not None:
        assert c["recommended"]["wob_n"] < crit
    summary = json.loads((tmp_path / "constant_speed" / "summary.json").read_text())
    assert summary["buckled_points"] == 2 and summary["failed"] == 0
    csv_rows = (tmp_path / "constant_speed" / "severity.csv").read_text().splitlines()
    assert sum(",buckled," in r for r in csv_rows) == 2
    # resuming keeps the buckled records: they are finished points, not failures
    again = recommend(cfg, ["constant_speed"], wob, [240.0], tmp_path, settings,
                      scheduler="serial")
    assert again.maps["constant_speed"].computed == 0


def test_cli_sweep_reports_buckled_points_apart(tmp_path, capsys):
    args = ["sweep", str(PAPER), "--wob", "100e3:2e6:2", "--rpm", "240", "--duration", "2",
            "--window", "1", "--scheduler", "serial", "--out", str(tmp_path)]
    assert cli.main(args) == 0  # a buckled point is not a failure
    out = capsys.readouterr().out
    assert "2 points (2 computed, 0 already done, 0 failed)" in out
    assert "buckled at 1 (W0 >= the buckling WOB 170.6 kN" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["buckled_points"] == 1 and summary["failed"] == 0
    assert summary["linearly_unstable_points"] <= 1  # the buckled point is not counted unstable
