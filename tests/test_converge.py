"""`dsfem converge`: mesh levels, tightened tolerances, the verdict and its reasons.

CI runs are short (20 s simulated, 2 levels, axial-torsional model); the full check
(4 levels, 60 s) is marked slow.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dsfem.cli import main
from dsfem.model.config import load_config
from dsfem.analysis.converge import _verdict, change, converge, dominant_frequency, refined
from conftest import ROOT, PAPER, DAMPED



def test_refined_multiplies_every_section():
    cfg = load_config(PAPER)
    r = refined(cfg, 4)
    assert [s.elements for s in r.sections] == [4 * s.elements for s in cfg.sections]
    assert [s.length for s in r.sections] == [s.length for s in cfg.sections]


def test_damped_example_is_the_paper_string_with_damping():
    paper, damped = load_config(PAPER), load_config(DAMPED)
    assert not paper.damping.any  # the paper example stays undamped, as printed
    assert damped.damping.rayleigh_beta == 1e-3 and damped.damping.mud_torsional > 0
    assert damped.sections == paper.sections and damped.bit == paper.bit and damped.top == paper.top


@pytest.mark.parametrize("f0", [0.27, 3.3, 13.0])
def test_dominant_frequency_of_a_tone(f0):
    t = np.arange(2000) * 0.01
    x = 5.0 + np.sin(2 * np.pi * f0 * t) + 0.3 * np.sin(2 * np.pi * 0.5 * f0 * t + 1.0)
    assert dominant_frequency(t, x) == pytest.approx(f0, rel=5e-3)
    assert np.isnan(dominant_frequency(t, np.full_like(t, 2.0)))


def _row(level, f, peak=2.27, status="ok"):
    return {"level": level, "peak_ratio": peak, "ssi": 1.1, "stick_fraction": 0.03,
            "period_s": 1.0 / f, "tob_mean_nm": 4600.0, "dominant_frequency_hz": f,
            "status": status}


def test_verdict_rules():
    verdict, reason, ch = _verdict([_row(1, 0.262), _row(2, 0.2621, peak=2.2705)])
    assert verdict == "converged" and reason == "" and ch["peak_ratio"] < 0.01
    verdict, reason, _ = _verdict([_row(1, 0.26), _row(2, 0.47), _row(3, 13.0)])
    assert verdict == "not converged" and "rises with refinement" in reason
    assert "0.26 -> 0.47 -> 13 Hz" in reason
    verdict, reason, _ = _verdict([_row(1, 0.262), _row(2, 0.262, peak=2.5)])
    assert verdict == "not converged" and "peak_ratio" in reason and "rises" not in reason
    verdict, reason, _ = _verdict([_row(1, 0.262), _row(2, 0.262, status="stopped: x")])
    assert verdict == "not converged" and "stopped" in reason
    assert _verdict([_row(1, 0.262)])[0] == "not converged"
    assert change("stick_fraction", 0.03, 0.035) == pytest.approx(0.005)
    assert change("period_s", float("nan"), float("nan")) == 0.0
    assert change("period_s", 3.8, float("nan")) == float("inf")


def test_cli_converged_on_the_damped_example(capsys, tmp_path):
    code = main(["converge", str(DAMPED), "--levels", "2", "--duration", "20", "--window", "10",
                 "--no-lateral", "--json", "--out", str(tmp_path)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["verdict"] == "converged", data["reason"]
    assert [r["factor"] for r in data["levels"]] == [1, 2]
    assert data["levels"][1]["dof"] == 2 * data["levels"][0]["dof"]
    assert data["levels"][1]["rtol"] == pytest.approx(data["levels"][0]["rtol"] / 10)
    saved = json.loads((tmp_path / "convergence.json").read_text())
    assert saved["verdict"] == "converged"


def test_cli_not_converged_on_the_paper_example(capsys):
    """Undamped: the peak ratio moves by about 10 % from 24 to 48 elements (CI-cheap: 20 s,
    tolerance not tightened; the slow test below runs the full check)."""
    code = main(["converge", str(PAPER), "--levels", "2", "--duration", "20", "--window", "10",
                 "--no-lateral", "--tighten", "1"])
    assert code == 0
    text = capsys.readouterr().out
    assert "verdict: not converged" in text and "peak_ratio" in text


def test_bad_arguments(capsys):
    for args in (["--levels", "0"], ["--duration", "-1"], ["--tighten", "0.5"]):
        assert main(["converge", str(DAMPED)] + args) == 2


@pytest.mark.slow
def test_converged_on_the_damped_example_full_check():
    r = converge(load_config(DAMPED), levels=4, duration=60.0)
    assert r.verdict == "converged", r.table()


@pytest.mark.slow
def test_not_converged_on_the_paper_example_full_check():
    """The full measurement: 60 s, 1x-8x elements, DOPRI5 at its tolerance (it has no
    numerical dissipation to hide a mode). The finest mesh's bit speed is dominated by a
    high-frequency mode, so the dominant frequency rises."""
    r = converge(load_config(PAPER), levels=4, duration=60.0, lateral=False, method="fast",
                 tighten=1.0, stop_early=False)  # as make run: every level (--all-levels)
    assert r.verdict == "not converged"
    assert "rises with refinement" in r.reason, r.table()


def _lateral(contact=2e-3, impacts=0.5, force=5000.0, rms=(4e-3, 1e-4),
             whirl=("chaotic", "forward"), halves=None):
    nodes = [{"node": k, "depth_m": d, "orbit_rms_m": r, "whirl": w}
             for k, d, r, w in zip((19, 58), (1000.0, 1195.0), rms, whirl)]
    out = {"contact_fraction": contact, "impacts_per_s": impacts, "max_contact_force_n": force,
           "nodes": nodes, "halves": halves}
    return out


def _walled(level, **lateral):
    return {**_row(level, 0.262), "lateral": _lateral(**lateral)}


def test_verdict_watches_the_lateral_metrics_in_a_borehole():
    """A lateral metric that moves by 1 % or more, or a whirl label that changes, makes the
    verdict `not converged` with that reason, even when every stick-slip metric holds still."""
    same = _lateral()
    verdict, reason, ch = _verdict([_walled(1), _walled(2)])
    assert verdict == "converged" and reason == "" and ch["impacts_per_s"] == 0.0
    assert "orbit_rms_m@1000 m" in ch
    verdict, reason, ch = _verdict([_walled(1), _walled(2, impacts=0.6)])
    assert verdict == "not converged"
    assert "lateral metrics moved" in reason and "impacts_per_s" in reason
    assert "peak_ratio" not in reason and ch["impacts_per_s"] == pytest.approx(0.1 / 0.6)
    verdict, reason, _ = _verdict([_walled(1), _walled(2, rms=(4.2e-3, 1e-4))])
    assert verdict == "not converged" and "orbit_rms_m@1000 m" in reason
    verdict, reason, _ = _verdict([_walled(1), _walled(2, whirl=("backward", "forward"))])
    assert verdict == "not converged"
    assert "whirl label changes" in reason and "1000 m (chaotic -> backward)" in reason
    # one blow more in the window: named as a rare event
    one = _walled(2, impacts=0.05)
    one["lateral"]["window_s"] = 20.0
    verdict, reason, _ = _verdict([_walled(1, impacts=0.0), one])
    assert verdict == "not converged" and "one blow in the 20 s window" in reason
    # halves of the finest window that disagree: the reason says the motion is not steady
    halves = [dict(same, impacts_per_s=0.3), dict(same, impacts_per_s=0.7)]
    verdict, reason, _ = _verdict([_walled(1), _walled(2, impacts=0.6, halves=halves)])
    assert "not a steady state over the window" in reason
    # a wall-less case has no lateral part and no lateral reasons
    assert _verdict([_row(1, 0.262), _row(2, 0.262)])[0] == "converged"


def _tiny_borehole():
    """examples/bha_whirl.toml on a 6-element pipe (the collar keeps its 5 m elements, so the
    stabilizer keeps its node; the monitored nodes are renumbered to match)."""
    from dsfem.model.config import config_from_dict

    data = load_config(ROOT / "examples" / "bha_whirl.toml").to_dict()
    fewer = data["sections"][0]["elements"] - 6
    data["sections"][0]["elements"] = 6
    data["output"]["nodes"] = [k - fewer for k in data["output"]["nodes"]]
    return config_from_dict(data)


def test_converge_tabulates_the_lateral_metrics_of_a_borehole():
    r = converge(_tiny_borehole(), levels=2, duration=3.0, window=2.0)
    for row in r.levels:
        lat = row["lateral"]
        assert set(lat) >= {"contact_fraction", "impacts_per_s", "max_contact_force_n", "nodes",
                            "halves"}
        assert [n["depth_m"] for n in lat["nodes"]] == pytest.approx([1000.0, 1100.0, 1195.0])
        assert all(n["whirl"] in ("none", "forward", "backward", "chaotic") for n in lat["nodes"])
        assert len(lat["halves"]) == 2
    # the monitored nodes keep their place on the refined mesh
    assert [n["node"] for n in r.levels[1]["lateral"]["nodes"]] == [
        2 * (n["node"] - 1) + 1 for n in r.levels[0]["lateral"]["nodes"]]
    assert "max_contact_force_n" in r.changes and "orbit_rms_m@1100 m" in r.changes
    assert list(r.columns) == list(r.levels[0])  # the documented keys are the row's
    text = r.table()
    assert "lateral (over the same window):" in text and "1100 m: mm, whirl" in text
    data = json.loads(json.dumps(r.to_dict()))
    assert set(data) >= {"levels", "verdict", "reason"}
    if r.verdict == "not converged":
        assert r.reason


def test_a_wall_less_config_keeps_its_rows():
    r = converge(load_config(DAMPED), levels=1, duration=2.0, window=1.0, lateral=False)
    assert "lateral" not in r.levels[0] and "lateral" not in r.columns
    assert "lateral" not in r.table()
