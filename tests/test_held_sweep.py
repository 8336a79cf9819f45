"""rpm sweeps and the stick-free rpm of an off-bottom string in a curved well with the
held-lateral model (dsfem.analysis.held_severity, docs/guide/well_dynamics.md): the
recommendation's logic on synthetic results, a 3-point sweep of a small J-well, resume and
Ctrl-C on the engine, the CLI's refusals and the report section."""

from __future__ import annotations

import csv
import json
import os
import signal

import numpy as np
import pytest

from dsfem.analysis import held_severity as hs
from dsfem.analysis.severity import SweepSettings
from dsfem.analysis.stickslip import simulate
from dsfem.cli import main
from dsfem.distributed import engine
from dsfem.errors import InputError
from dsfem.model.config import load_config
from dsfem.model.drillstring import Model
from test_held_lateral import SMALL

#: short start-ups: the small J-well breaks free within ~2 s; 12 s leaves a 5 s window after it
SHORT = SweepSettings(duration_s=12.0, window_s=5.0, start="standstill")
SHORT_ARGS = ["--duration", "12", "--window", "5", "--scheduler", "serial"]


@pytest.fixture
def small(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    return load_config(path), path


# ----------------------------------------------------------------------------- logic, synthetic


@pytest.mark.parametrize("free, expected", [
    ([True, True, True], 10.0),  # free over the whole range: its lowest
    ([False, True, True], 30.0),
    ([False, False, True], 60.0),
    ([True, False, True], 60.0),  # free at 10 but sticking at 30: only from 60 on
    ([False, True, False], None),  # the highest still sticks: none in the range
    ([False, False, False], None),
])
def test_stick_free_rpm_is_the_lowest_from_which_every_higher_is_free(free, expected):
    assert hs.stick_free_rpm([10.0, 30.0, 60.0], free) == expected


def test_stick_free_rpm_refuses_an_unsorted_axis():
    with pytest.raises(InputError, match="sorted"):
        hs.stick_free_rpm([30.0, 10.0], [True, True])


@pytest.mark.parametrize("metrics, free", [
    ({"ssi": 0.2, "stick_fraction": 0.0}, True),
    ({"ssi": 0.2, "stick_fraction": 0.01}, False),  # sticks, however briefly
    ({"ssi": 0.6, "stick_fraction": 0.0}, False),  # oscillates more than the criterion
    ({"ssi": 0.2, "stick_fraction": 0.0, "torque_limited": True}, False),
    ({"ssi": None, "stick_fraction": 0.0}, False),
])
def test_a_point_is_free_by_the_maps_criterion(metrics, free):
    assert hs.is_free(metrics, 0.5) is free


def _synthetic_map(controller, rpm, stick, ssi=None, status=None):
    rpm = np.asarray(rpm, float)
    stick = np.asarray(stick, float)
    ssi = np.full(rpm.size, 0.2) if ssi is None else np.asarray(ssi, float)
    status = np.array(["ok"] * rpm.size if status is None else status, dtype=object)
    free = np.array([s == "ok" and hs.is_free({"ssi": a, "stick_fraction": f}, 0.5)
                     for s, a, f in zip(status, ssi, stick)])
    nan = np.full(rpm.size, np.nan)
    return hs.HeldSeverityMap(controller=controller, rpm=rpm, records=[], ssi=ssi,
                              stick_fraction=stick, torque_mean=nan, torque_swing=nan,
                              torque_peak=nan, free=free, status=status)


def test_recommendation_on_synthetic_maps(tmp_path):
    """Per controller the stick-free rpm, the next lower swept speed that sticks, whether the
    range starts free; the best controller has the lowest stick-free rpm; a controller that
    still sticks at the top of the range has none; a failed point is not free."""
    rpm = [10.0, 40.0, 70.0, 100.0]
    rec = hs.HeldRecommendation(maps={
        "stiff": _synthetic_map("stiff", rpm, [0.7, 0.2, 0.0, 0.0]),
        "soft": _synthetic_map("soft", rpm, [0.6, 0.0, 0.0, 0.0]),
        "torque_feedback": _synthetic_map("torque_feedback", rpm, [0.0, 0.0, 0.0, 0.3]),
        "constant_speed": _synthetic_map("constant_speed", rpm, [0.0, 0.0, 0.0, 0.0],
                                         status=["ok", "error", "ok", "ok"]),
    }, ssi_max=0.5)
    d = rec.to_dict()
    c = d["controllers"]
    assert (c["stiff"]["stick_free_rpm"], c["stiff"]["highest_not_free_rpm"]) == (70.0, 40.0)
    assert (c["soft"]["stick_free_rpm"], c["soft"]["highest_not_free_rpm"]) == (40.0, 10.0)
    assert c["torque_feedback"]["stick_free_rpm"] is None
    assert c["constant_speed"]["stick_free_rpm"] == 70.0  # the failed 40 rpm point is not free
    assert d["best_controller"] == "soft"
    assert not c["soft"]["free_below_range"]
    all_free = hs.HeldRecommendation(maps={"stiff": _synthetic_map("stiff", rpm, [0.0] * 4)},
                                     ssi_max=0.5).to_dict()["controllers"]["stiff"]
    assert all_free["stick_free_rpm"] == 10.0 and all_free["free_below_range"]
    assert all_free["highest_not_free_rpm"] is None
    rec.write(tmp_path)
    assert json.loads((tmp_path / "recommendation.json").read_text())["best_controller"] == "soft"
    assert (tmp_path / "stick_free.png").stat().st_size > 0


# ----------------------------------------------------------------------------- sweeps


def test_three_point_sweep_sticks_slow_and_slides_fast(small, tmp_path):
    """10, 35 and 60 rpm from standstill: at 10 rpm the bit sticks in the window, at 60 rpm the
    string slides; each point is the simulation of the config at its rpm (the same metrics as a
    direct run), the swing is max − min, and the stick-free rpm follows from the free points."""
    cfg, _ = small
    res = hs.held_sweep(cfg, [60.0, 10.0, 35.0], "stiff", tmp_path, SHORT, scheduler=engine.SERIAL)
    assert res.failed == 0 and res.computed == 3
    np.testing.assert_array_equal(res.rpm, [10.0, 35.0, 60.0])
    assert res.stick_fraction[0] > 0.2 and res.stick_fraction[-1] == 0.0 and res.free[-1]
    assert res.stick_free_rpm() == hs.stick_free_rpm(res.rpm, res.free)
    direct = simulate(Model(hs.held_point_config(cfg, 10.0, "stiff")), duration=SHORT.duration_s,
                      window_s=SHORT.window_s, dt_out=SHORT.dt_out_s, start="standstill").summary()
    m = res.records[0]["metrics"]
    assert m["surface_torque_mean_nm"] == pytest.approx(direct["surface_torque_mean_nm"], rel=1e-9)
    assert m["stick_fraction"] == pytest.approx(direct["stick_fraction"], abs=1e-12)
    assert m["surface_torque_swing_nm"] == pytest.approx(
        direct["surface_torque_max_nm"] - direct["surface_torque_min_nm"], rel=1e-9)
    # the break-away from standstill is above the sliding torque of the window
    assert m["surface_torque_peak_nm"] > m["surface_torque_mean_nm"]
    with (tmp_path / "severity.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [float(r["rpm"]) for r in rows] == [10.0, 35.0, 60.0]
    assert set(hs.HELD_COLUMNS) <= set(rows[0])
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["stick_free_rpm"] == res.stick_free_rpm() and s["settings"]["start"] == "standstill"
    assert (tmp_path / "rpm_map.png").stat().st_size > 0


def test_a_sweep_resumes_and_refuses_other_settings(small, tmp_path):
    """A record removed: the same call computes only it and gives the same map; other
    settings on the same folder are refused."""
    cfg, _ = small
    first = hs.held_sweep(cfg, [10.0, 35.0, 60.0], "stiff", tmp_path, SHORT,
                          scheduler=engine.SERIAL)
    records = sorted((tmp_path / "points").glob("*.json"))
    assert len(records) == 3
    records[1].unlink()
    again = hs.held_sweep(cfg, [10.0, 35.0, 60.0], "stiff", tmp_path, SHORT,
                          scheduler=engine.SERIAL)
    assert (again.computed, again.skipped, again.failed) == (1, 2, 0)
    np.testing.assert_array_equal(again.ssi, first.ssi)
    np.testing.assert_array_equal(again.torque_swing, first.torque_swing)
    with pytest.raises(ValueError, match="different settings"):
        hs.held_sweep(cfg, [10.0, 35.0, 60.0], "stiff", tmp_path,
                      SweepSettings(duration_s=10.0, window_s=5.0, start="standstill"),
                      scheduler=engine.SERIAL)


def test_ctrl_c_keeps_the_finished_points_and_resumes(small, tmp_path):
    cfg, _ = small

    def interrupt(done, total, record=None):
        if done == 1:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        hs.held_sweep(cfg, [10.0, 60.0], "stiff", tmp_path, SHORT, scheduler=engine.SERIAL,
                      progress=interrupt)
    kept = engine.load_records(tmp_path)
    assert 1 <= len(kept) < 2
    res = hs.held_sweep(cfg, [10.0, 60.0], "stiff", tmp_path, SHORT, scheduler=engine.SERIAL)
    assert res.skipped == len(kept) and res.computed == 2 - len(kept) and res.failed == 0


# ----------------------------------------------------------------------------- CLI


def test_cli_sweep_and_recommend_over_rpm_alone(small, tmp_path, capsys):
    """--rpm alone on the config with the table key, and on the same config without it and
    --lateral held; recommend writes the stick-free rpm of the config's controller; the
    report page shows both sections."""
    from dsfem.io.report import build_report

    _, path = small
    out = tmp_path / "results"
    assert main(["sweep", str(path), "--rpm", "10:60:2", *SHORT_ARGS,
                 "--out", str(out / "rpm_sweep")]) == 0
    text = capsys.readouterr().out
    assert "off bottom, held-lateral model, from standstill" in text
    plain = tmp_path / "plain.toml"
    plain.write_text(SMALL.replace('[dynamics]\nlateral = "held"', ""))
    assert main(["recommend", str(plain), "--lateral", "held", "--rpm", "10:60:2", *SHORT_ARGS,
                 "--out", str(out / "rpm_recommend")]) == 0
    d = json.loads((out / "rpm_recommend" / "recommendation.json").read_text())
    assert list(d["controllers"]) == ["stiff"]
    sweep = json.loads((out / "rpm_sweep" / "summary.json").read_text())
    assert d["controllers"]["stiff"]["stick_free_rpm"] == sweep["stick_free_rpm"]
    html = build_report(out)
    assert "start-up stick-slip over rpm" in html and "the stick-free rpm" in html


@pytest.mark.parametrize("args, message", [
    (["--rpm", "10:60:2", "--wob", "1e3:2e3:2"], "--wob 1e3:2e3:2: the bit is off bottom"),
    (["--rpm", "0:60:2"], "--rpm 0:60:2: values must be > 0"),
    (["--rpm", "10:60:2", "--rop", "1:2:2"], "--rop: only for a [bit.rock] config"),
    (["--rpm", "10:60:2", "--controller", "constant_speed"],
     "a rotary table at constant speed cannot start the string from standstill"),
])
def test_cli_refusals_are_one_line(small, tmp_path, capsys, args, message):
    _, path = small
    out = tmp_path / "out"
    assert main(["sweep", str(path), *args, *SHORT_ARGS, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (out / "points").exists()


def test_cli_refuses_an_on_bottom_held_sweep(tmp_path, capsys):
    path = tmp_path / "on_bottom.toml"
    path.write_text(SMALL.replace("on_bottom = false", "on_bottom = true"))
    for command in ("sweep", "recommend"):
        assert main([command, str(path), "--rpm", "10:60:2", "--wob", "1e3:2e3:2",
                     "--out", str(tmp_path / command)]) == 2
        err = capsys.readouterr().err
        assert "on bottom they do not run yet" in err and err.count("\n") == 1
