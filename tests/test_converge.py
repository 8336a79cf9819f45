"""`dsfem converge`: mesh levels, tightened tolerances, the verdict and its reasons.

CI runs are short (20 s simulated, 2 levels, axial-torsional model); the issue's full check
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
    tolerance not tightened; the slow test below runs the issue's full check)."""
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
    """The issue's measurement: 60 s, 1x-8x elements, DOPRI5 at its tolerance (it has no
    numerical dissipation to hide a mode). The finest mesh's bit speed is dominated by a
    high-frequency mode, so the dominant frequency rises."""
    r = converge(load_config(PAPER), levels=4, duration=60.0, lateral=False, method="fast",
                 tighten=1.0)
    assert r.verdict == "not converged"
    assert "rises with refinement" in r.reason, r.table()
