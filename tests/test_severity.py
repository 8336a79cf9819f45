"""Severity sweeps and recommendations (docs/theory/control.md and metrics.md): the physics sweep on
a 2-worker
LocalCluster agrees with linear stability away from the boundary; envelope and recommendation
logic; CLI input checks and resume."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import dsfem
from dsfem import cli
from dsfem.analysis.severity import (
    SeverityMap,
    SweepSettings,
    check_grid,
    recommend,
    severity_sweep,
)
from dsfem.analysis.stability import StabilityMap
from conftest import EXAMPLES

TF = EXAMPLES / "torque_feedback.toml"


@pytest.fixture(scope="module")
def tf_config():
    return dsfem.load(TF).config


def test_sweep_on_two_local_workers_agrees_with_linear_stability(tf_config, tmp_path):
    """Steady start (so the question is the stability of steady drilling), 40 s per point, WOB
    below the buckling WOB (170.6 kN):
    points with linear growth < −0.03 /s stay free of stick-slip, points with growth > 0.2 /s
    grow into severe torsional oscillation or stick-slip (SSI > 0.5)."""
    settings = SweepSettings(duration_s=40.0, window_s=10.0, start="steady")
    res = severity_sweep(tf_config, [40e3, 160e3], [40.0, 180.0], "torque_feedback", tmp_path,
                         settings, scheduler=None, n_workers=2)
    assert res.failed == 0 and res.computed == 4 and res.skipped == 0
    workers = {r["worker"] for r in res.records}
    assert all(w.startswith("tcp://127.0.0.1:") for w in workers), workers
    g = res.stability.growth_rate
    stable, unstable = g < -0.03, g > 0.2
    assert stable.sum() >= 2 and unstable.sum() >= 1, g
    assert np.all(res.ssi[stable] < 0.3) and np.all(res.stick_fraction[stable] == 0)
    assert np.all(res.ssi[unstable] > 0.5), (res.ssi, g)
    # files: one CSV row per point, the map, the linear map, the summary
    rows = (tmp_path / "severity.csv").read_text().strip().splitlines()
    assert len(rows) == 5 and rows[0].startswith("controller,rpm,wob_n,status,error,ssi")
    assert (tmp_path / "ssi_map.png").stat().st_size > 10_000
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["points"] == 4 and summary["failed"] == 0
    # started again on the same folder: nothing recomputed
    again = severity_sweep(tf_config, [40e3, 160e3], [40.0, 180.0], "torque_feedback", tmp_path,
                           settings, scheduler="serial")
    assert (again.computed, again.skipped) == (0, 4)
    np.testing.assert_array_equal(again.ssi, res.ssi)
    with pytest.raises(ValueError, match="different settings"):
        severity_sweep(tf_config, [40e3], [40.0], "torque_feedback", tmp_path,
                       SweepSettings(duration_s=20.0, window_s=10.0, start="steady"), scheduler="serial")


def _fake_map(free, wob=(50e3, 100e3, 150e3), rpm=(60.0, 120.0)):
    free = np.array(free, dtype=bool)
    shape = free.shape
    recs = [{"metrics": {"ssi": 0.1, "bit_speed_min_rad_s": 1.0, "surface_torque_mean_nm": 1.0}}
            for _ in range(free.size)]
    stab = StabilityMap(wob=np.array(wob), rpm=np.array(rpm), growth_rate=np.zeros(shape),
                        damping_ratio=np.zeros(shape), frequency_hz=np.zeros(shape))
    return SeverityMap(controller="soft", wob=np.array(wob), rpm=np.array(rpm), records=recs,
                       ssi=np.zeros(shape), stick_fraction=np.zeros(shape), free=free,
                       status=np.full(shape, "ok", dtype=object), stability=stab)


def test_envelope_stops_at_the_first_stick_slip_from_below():
    # rpm 60: free, free, sticks -> 100 kN; rpm 120: sticks at the lowest WOB -> none, even
    # though 150 kN is free again (an engineer raising the weight never gets there)
    m = _fake_map([[1, 0], [1, 0], [0, 1]])
    env = m.envelope()
    assert env[0] == 100e3 and math.isnan(env[1])
    from dsfem.analysis.severity import _best_point

    best = _best_point(m)
    assert (best["wob_n"], best["rpm"]) == (100e3, 60.0)
    assert best["rop_proxy"] == 100e3 * 60.0
    assert _best_point(_fake_map([[0, 0], [1, 1], [1, 1]])) is None


def test_recommend_writes_envelopes_and_states_the_criterion(tmp_path):
    cfg = dsfem.load(EXAMPLES / "soft_speed.toml").config
    settings = SweepSettings(duration_s=8.0, window_s=4.0, start="steady")
    rec = recommend(cfg, ["stiff", "torque_feedback"], [40e3, 160e3], [40.0, 160.0], tmp_path,
                    settings, scheduler="serial")
    d = json.loads((tmp_path / "recommendation.json").read_text())
    assert set(d["controllers"]) == {"stiff", "torque_feedback"}
    assert "WOB x RPM" in d["criterion"]["rop_proxy"] and "SSI < 0.5" in d["criterion"]["free_of_stick_slip"]
    for name, c in d["controllers"].items():
        assert len(c["envelope"]) == 2 and len(c["linear_envelope"]) == 2
        b = c["recommended"]
        if b is not None:  # inside its own envelope
            env = {e["rpm"]: e["max_wob_n"] for e in c["envelope"]}
            assert env[b["rpm"]] is not None and b["wob_n"] <= env[b["rpm"]]
            assert b["rop_proxy"] == pytest.approx(b["wob_n"] * b["rpm"])
    assert d["best_controller"] in (None, "stiff", "torque_feedback")
    assert (tmp_path / "envelopes.png").stat().st_size > 10_000
    assert (tmp_path / "stiff" / "severity.csv").exists()
    assert (tmp_path / "torque_feedback" / "ssi_map.png").exists()


@pytest.mark.parametrize("grid,match", [
    (([], [60.0]), "wob"), (([-1.0], [60.0]), "wob"), (([1e5], [0.0]), "rpm"),
    (([np.nan], [60.0]), "wob"), (([1e5, 1e5], [60.0]), "repeat"),
])
def test_bad_grids_rejected(grid, match):
    with pytest.raises(ValueError, match=match):
        check_grid(*grid)


def test_bad_settings_rejected():
    with pytest.raises(ValueError, match="duration_s"):
        SweepSettings(duration_s=-1.0)
    with pytest.raises(ValueError, match="window_s"):
        SweepSettings(duration_s=5.0, window_s=10.0)
    with pytest.raises(ValueError, match="start"):
        SweepSettings(start="warm")


@pytest.mark.parametrize("args,message", [
    (["--wob", "50e3:100e3:0", "--rpm", "60"], "--wob 50e3:100e3:0: N must be an integer >= 1"),
    (["--wob", "100e3:50e3:3", "--rpm", "60"], "--wob 100e3:50e3:3: A must not exceed B"),
    (["--wob=-5e3:100e3:3", "--rpm", "60"], "--wob -5e3:100e3:3: values must be >= 0"),
    (["--wob", "50e3", "--rpm", "0:100:3"], "--rpm 0:100:3: values must be > 0"),
    (["--wob", "50e3", "--rpm", "60", "--duration", "5", "--window", "10"], "--window 10: must not exceed"),
    (["--wob", "50e3", "--rpm", "60", "--workers", "0"], "--workers 0: must be an integer >= 1"),
    (["--wob", "50e3", "--rpm", "60", "--scheduler", "foo"], "scheduler: missing port number"),
    (["--wob", "50e3", "--rpm", "60", "--scheduler", "tcp://127.0.0.1:1"], "scheduler: cannot reach"),
])
def test_cli_sweep_rejects_bad_ranges_before_doing_anything(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    code = cli.main(["sweep", str(TF), *args, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and message in err, err
    assert not out.exists()  # nothing half-written


def test_cli_sweep_serial_then_resume(tmp_path, capsys):
    args = ["sweep", str(TF), "--wob", "60e3:120e3:2", "--rpm", "120", "--duration", "6",
            "--window", "3", "--start", "steady", "--scheduler", "serial", "--out", str(tmp_path)]
    assert cli.main(args) == 0
    first = capsys.readouterr().out
    assert "2 points (2 computed, 0 already done, 0 failed)" in first
    assert cli.main(args) == 0
    assert "2 points (0 computed, 2 already done, 0 failed)" in capsys.readouterr().out
    assert cli.main(["recommend", str(TF), "--controllers", "soft,bogus", "--out", str(tmp_path / "r")]) == 2
    assert "'bogus' is not one of" in capsys.readouterr().err


def test_cli_sweep_interrupted_by_sigint_resumes_without_recomputing(tmp_path):
    """The real command, stopped with Ctrl-C (SIGINT) once a point is on disk: exit 130 with a
    hint; started again, every point ends up exactly once and the finished ones are untouched."""
    import os
    import signal
    import subprocess
    import sys
    import time

    args = [sys.executable, "-m", "dsfem.cli", "sweep", str(TF), "--wob", "50e3:150e3:3",
            "--rpm", "60:180:3", "--duration", "10", "--window", "5", "--scheduler", "serial",
            "--out", str(tmp_path)]
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    points = tmp_path / "points"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(points.glob("*.json")) and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (proc.returncode, err)
    assert "run the same command again to resume" in err
    before = {p.name: p.read_text() for p in points.glob("*.json")}
    assert 1 <= len(before) < 9, len(before)
    assert cli.main(args[3:]) == 0
    after = {p.name: p.read_text() for p in points.glob("*.json")}
    assert len(after) == 9 and all(after[k] == v for k, v in before.items())
    rows = (tmp_path / "severity.csv").read_text().strip().splitlines()[1:]
    keys = [tuple(r.split(",")[:3]) for r in rows]
    assert len(keys) == 9 and len(set(keys)) == 9
