"""What a hostile but realistic user tries: each case ends in a one-line refusal (exit 2) before
any work, a kept partial result, or a right answer. Cheap on purpose (tiny meshes, seconds of
simulated time): a future change keeps every case green.

Refusals are checked where the user meets them (the CLI: exit code, one stderr line, nothing
written), partial results by what is on disk and what the report page says of it.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import dsfem
from dsfem.cli import main
from dsfem.dynamics.integrate import STATUS_INTERRUPTED, Dynamics, DynamicsOptions
from dsfem.errors import ConfigError, MemoryLimitError
from dsfem.model.config import config_from_dict, load_config
from conftest import EXAMPLES, PAPER, ROOT

BHA = EXAMPLES / "bha_whirl.toml"


def one_line(capsys, prefix="dsfem: error: ") -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith(prefix), lines[0]
    return lines[0]


def toml_with(tmp_path, src: Path, name: str = "case.toml", **replace) -> Path:
    text = src.read_text()
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text)
    return path


def paper_with_elements(tmp_path, pipe: int, collar: int) -> Path:
    return toml_with(tmp_path, PAPER, f"paper_{pipe}_{collar}.toml",
                     **{"elements = 18": f"elements = {pipe}", "elements = 6": f"elements = {collar}"})


def coarse_paper(tmp_path) -> Path:
    return paper_with_elements(tmp_path, 12, 3)


def sigint_after(calls: int):
    """A progress callable that sends this process SIGINT at its `calls`-th call."""
    seen = []

    def progress(t_reached, t_end):
        seen.append(t_reached)
        if len(seen) == calls:
            os.kill(os.getpid(), signal.SIGINT)

    return progress


# ----------------------------------------------------------------------------- conventions


def test_python_dash_m_dsfem_runs_the_cli():
    out = subprocess.run([sys.executable, "-m", "dsfem", "--version"], capture_output=True,
                         text=True, cwd=ROOT, timeout=60)
    assert out.returncode == 0 and out.stdout.startswith("dsfem "), out


@pytest.mark.parametrize("argv", [[], ["simulate"], ["simulate", str(PAPER), "--integrator", "x"],
                                  ["modes", str(PAPER), "--count", "many"], ["nonsense"]])
def test_usage_errors_are_one_line(argv, capsys):
    assert main(argv) == 2
    line = one_line(capsys)
    assert "usage:" not in line and "--help" in line


def test_reduced_model_refusal_names_the_cli_option(capsys):
    assert main(["simulate", str(BHA), "--model", "reduced", "--duration", "1"]) == 2
    line = one_line(capsys)
    assert "--model full" in line and "modes = None" not in line and "bha_whirl.toml" in line


def test_report_out_error_names_the_file_asked_for(tmp_path, capsys):
    folder = tmp_path / "res"
    assert main(["modes", str(coarse_paper(tmp_path)), "--json"]) == 0  # nothing to report yet
    capsys.readouterr()
    folder.mkdir()
    from dsfem.io.results import record_files, write_json

    record_files(folder, "demo", [write_json(folder / "summary.json", {"hook_load_n": 1.0,
                                                                        "dof": 3})])
    target = tmp_path / "no_such_dir" / "x.html"
    assert main(["report", str(folder), "--out", str(target)]) == 2
    line = one_line(capsys)
    assert str(target) in line and ".tmp" not in line


# ----------------------------------------------------------------------------- refuse first


def test_simulate_of_a_huge_duration_is_refused_before_any_work(tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["simulate", str(PAPER), "--duration", "1e9", "--out", str(out)]) == 2
    line = one_line(capsys)
    assert "--duration 1e9" in line and "GiB" in line and "shorter --duration" in line
    assert not out.exists()


def test_a_long_run_of_a_5000_element_mesh_is_refused_by_its_stored_history(tmp_path, capsys,
                                                                            monkeypatch):
    from dsfem.model import drillstring

    monkeypatch.setattr(drillstring, "build_mesh", lambda *a: pytest.fail("the model was built"))
    big = paper_with_elements(tmp_path, 3750, 1250)
    assert main(["simulate", str(big), "--duration", "600"]) == 2
    line = one_line(capsys)
    assert "output times" in line and "GiB" in line
    assert main(["transient", str(big), "--case", "initial-velocity", "--duration", "600",
                 "--out", str(tmp_path / "tr")]) == 2
    assert "GiB" in one_line(capsys)


def test_modes_of_a_million_elements_is_refused_from_the_config(tmp_path, capsys, monkeypatch):
    """Refused before the mesh is built (the model alone would take ~30 s and most of the
    memory), saying how much it needs and what to do."""
    from dsfem.model import drillstring

    monkeypatch.setattr(drillstring, "build_mesh", lambda *a: pytest.fail("the model was built"))
    monkeypatch.setattr(drillstring, "available_memory", lambda: 16 * 2**30)
    huge = paper_with_elements(tmp_path, 750_000, 250_000)
    assert main(["modes", str(huge)]) == 2
    line = one_line(capsys)
    assert "1000000 elements" in line and "GiB" in line and "fewer elements" in line


def test_the_memory_checks_pass_the_examples():
    for path in (PAPER, BHA):
        drillstring_check = dsfem.load(path)  # builds: the checks did not refuse
        assert drillstring_check.n_dof > 0


@pytest.mark.parametrize("replace, field", [
    ({"stiffness = 1e8": "stiffness = 1e20"}, "wellbore.contact.stiffness = 1e+20"),
    ({"shear_modulus = 76.923e9": "shear_modulus = 1e300"}, "material.shear_modulus = 1e+300"),
    ({"youngs_modulus = 210e9": "youngs_modulus = 1e14"}, "material.youngs_modulus"),
])
def test_absurd_stiffnesses_are_bounded_at_validation(tmp_path, replace, field, capsys):
    path = toml_with(tmp_path, BHA, **replace)
    with pytest.raises(ConfigError, match=re.escape(field) + ".*must be a number > 0 and <"):
        load_config(path)
    assert main(["static", str(path)]) == 2
    assert field in one_line(capsys)


def test_stabilizer_on_the_held_bit_node_is_refused_by_every_command(tmp_path, capsys):
    path = toml_with(tmp_path, BHA, **{"distance_from_bit = 5 ": "distance_from_bit = 0 "})
    for argv in (["modes", str(path)], ["static", str(path)],
                 ["simulate", str(path), "--duration", "1"]):
        assert main(argv) == 2
        line = one_line(capsys)
        assert str(path) in line and "stabilizers[0].distance_from_bit = 0" in line, line
        assert "must be >= 2.5 m" in line  # half the collar's 5 m elements
    ok = toml_with(tmp_path, BHA, "ok.toml", **{"distance_from_bit = 5 ": "distance_from_bit = 2.5 "})
    assert load_config(ok).stabilizers[0].distance_from_bit == 2.5


def test_converge_refuses_too_many_levels(capsys):
    assert main(["converge", str(PAPER), "--levels", "20"]) == 2
    assert "--levels 20: must be at most 10" in one_line(capsys)
    assert main(["converge", str(PAPER), "--levels", "10", "--duration", "600"]) == 2
    assert "GiB" in one_line(capsys)


def test_converge_stops_early_when_the_answer_moved_far(tmp_path, capsys):
    """The undamped paper case moves by >10 % from 1x to 2x the elements: stop there, say why
    and what the next level would cost; print the prediction before each level."""
    code = main(["converge", str(PAPER), "--levels", "4", "--duration", "8", "--window", "4",
                 "--no-lateral", "--tighten", "1", "--integrator", "dopri5",
                 "--out", str(tmp_path / "c")])
    assert code == 0
    captured = capsys.readouterr()
    assert "level 2 of 4" in captured.err and "predicted about" in captured.err
    doc = json.loads((tmp_path / "c" / "convergence.json").read_text())
    assert len(doc["levels"]) == 2 and doc["status"] == "stopped early"
    assert doc["verdict"] == "not converged"
    assert doc["reason"].startswith("stopped after level 2 of 4") and "10x" in doc["reason"]


def test_converge_interrupted_keeps_the_finished_levels(tmp_path, capsys, monkeypatch):
    from dsfem.analysis import converge as conv

    original = conv.simulate

    def simulate(model, **kwargs):
        if model.n_elements > 15:  # the second level: Ctrl-C a few chunks in
            kwargs["progress"] = sigint_after(2)
        return original(model, **kwargs)

    monkeypatch.setattr(conv, "simulate", simulate)
    out = tmp_path / "c"
    code = main(["converge", str(coarse_paper(tmp_path)), "--levels", "3", "--duration", "20",
                 "--window", "5", "--no-lateral", "--tighten", "1", "--all-levels",
                 "--out", str(out)])
    assert code == 130
    captured = capsys.readouterr()
    assert "interrupted: 1 of 3 levels finished" in captured.out
    assert "dsfem: interrupted; 1 of 3 levels finished" in captured.err
    doc = json.loads((out / "convergence.json").read_text())
    assert [lv["level"] for lv in doc["levels"]] == [1] and doc["status"] == "interrupted"


# ----------------------------------------------------------------------------- keep what was computed


def test_scipy_rows_are_solve_ivps_and_survive_ctrl_c(paper):
    from scipy.integrate import solve_ivp

    model = dsfem.model.drillstring.Model(paper.config, lateral=False)
    dyn = Dynamics(model, DynamicsOptions())
    t = np.linspace(0.0, 0.2, 21)
    own = dyn.run(t, method="scipy", rtol=1e-7, atol=1e-9)
    y0 = dyn.physical_to_state(np.zeros(dyn.n), np.zeros(dyn.n), None)
    ref = solve_ivp(dyn.rhs, (0.0, 0.2), y0, method="DOP853", t_eval=t, rtol=1e-7, atol=1e-9)
    assert np.array_equal(own.y, dyn.state_to_physical(ref.y.T))
    long_t = np.linspace(0.0, 30.0, 3001)
    r = dyn.run(long_t, method="scipy", rtol=1e-7, atol=1e-9, on_interrupt="stop",
                progress=sigint_after(2))  # Ctrl-C 400 steps in
    assert r.status == STATUS_INTERRUPTED and r.message == "interrupted"
    done = np.isfinite(r.y[:, 0])
    assert 2 <= done.sum() < long_t.size and np.all(np.isnan(r.y[~done]))
    assert long_t[done][-1] <= r.stats["t_reached"]


def test_interrupted_simulate_into_a_full_runs_folder(tmp_path, capsys, monkeypatch):
    """The older run's figures go (the new run did not rewrite them), the page says where the
    run stopped and shows no figure."""
    from dsfem.io import results as io_results

    cfg = coarse_paper(tmp_path)
    out = tmp_path / "run"
    assert main(["simulate", str(cfg), "--duration", "3", "--window", "1", "--no-lateral",
                 "--out", str(out)]) == 0
    assert (out / "fig14_bit_speed.png").exists()
    capsys.readouterr()
    original = io_results.run_progress
    monkeypatch.setattr(io_results, "run_progress", lambda label: sigint_after(3))
    assert main(["simulate", str(cfg), "--duration", "200", "--window", "1", "--no-lateral",
                 "--out", str(out)]) == 130
    monkeypatch.setattr(io_results, "run_progress", original)
    capsys.readouterr()
    assert not list(out.glob("*.png"))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["solver_status"] == "interrupted" and summary["duration_requested_s"] == 200
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["results"]["stickslip"]["status"] == "interrupted"
    assert main(["report", str(out)]) == 0
    page = (out / "report.html").read_text()
    assert "the run stopped" in page and "interrupted" in page and "<img" not in page
    assert "time reached" in page


def test_interrupted_paper_case_leaves_no_earlier_run_beside_it(tmp_path, capsys, monkeypatch):
    """dsfem run into the folder of an earlier full run, stopped in the full stick-slip run: the
    earlier summary and reduced stick-slip files are gone, the page shows only this run."""
    from dsfem.analysis import paper

    cfg = coarse_paper(tmp_path)
    out = tmp_path / "results"
    monkeypatch.setattr(paper, "TRANSIENT_DURATION_S", 0.5)  # the case, made cheap
    monkeypatch.setattr(paper, "CAMPBELL_RPM", np.linspace(0, 200, 3))
    assert main(["run", str(cfg), "--duration", "2", "--out", str(out)]) == 0
    assert (out / "summary.json").exists() and (out / "stickslip_reduced" / "summary.json").exists()
    monkeypatch.setattr(paper, "terminal_progress", lambda label: sigint_after(3))
    assert main(["run", str(cfg), "--duration", "200", "--out", str(out)]) == 130
    capsys.readouterr()
    assert not (out / "summary.json").exists()
    left = sorted(p.name for p in (out / "stickslip_reduced").iterdir())
    assert left == ["manifest.json"], left  # which records that this run did not reach it
    manifest = json.loads((out / "stickslip_reduced" / "manifest.json").read_text())
    assert manifest["results"]["stickslip"] == {**manifest["results"]["stickslip"],
                                                "files": [], "status": "not run"}
    assert json.loads((out / "stickslip_full" / "summary.json").read_text())["solver_status"] \
        == "interrupted"
    assert main(["report", str(out)]) == 0
    page = (out / "report.html").read_text()
    assert "stickslip_reduced" not in page and sections(page)[0] == "modes"
    assert "the run stopped" in page


def test_transient_interrupt_line_is_balanced(tmp_path, capsys, monkeypatch):
    original = Dynamics.run

    def run(self, t, *args, **kwargs):
        kwargs["progress"] = sigint_after(2)
        return original(self, t, *args, **kwargs)

    monkeypatch.setattr(Dynamics, "run", run)
    out = tmp_path / "tr"
    assert main(["transient", str(coarse_paper(tmp_path)), "--case", "initial-velocity",
                 "--duration", "20", "--out", str(out)]) == 130
    line = one_line(capsys, prefix="dsfem: interrupted")
    assert line.count("(") == line.count(")"), line
    rows = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1, ndmin=2)
    assert np.all(np.isfinite(rows)) and rows.shape[0] < 20 / 0.005


# ----------------------------------------------------------------------------- the page


@pytest.fixture(scope="module")
def sweep_folders(tmp_path_factory):
    """A one-point serial sweep and a two-controller recommend (seconds)."""
    root = tmp_path_factory.mktemp("sweeps")
    args = ["--wob", "80e3", "--rpm", "120", "--duration", "3", "--window", "1",
            "--scheduler", "serial"]
    assert main(["sweep", str(PAPER)] + args + ["--out", str(root / "sweep")]) == 0
    assert main(["recommend", str(EXAMPLES / "torque_feedback.toml")] + args
                + ["--controllers", "stiff,soft", "--out", str(root / "rec")]) == 0
    return root


def sections(page: str) -> list[str]:
    return re.findall(r'<section id="([^"]+)"', page)


def test_report_of_a_sweep_folder(sweep_folders, capsys):
    folder = sweep_folders / "sweep"
    assert main(["report", str(folder)]) == 0
    page = (folder / "report.html").read_text()
    assert sections(page) == ["severity"] and "Top-drive control" not in page
    assert 'data-file="ssi_map.png"' in page and "n/a" not in page


def test_report_of_a_recommend_folder(sweep_folders, capsys):
    folder = sweep_folders / "rec"
    assert main(["report", str(folder)]) == 0
    page = (folder / "report.html").read_text()
    assert sections(page) == ["recommendation", "severity"]
    for fig in ("envelopes.png", "stiff/ssi_map.png", "soft/ssi_map.png"):
        assert f'data-file="{fig}"' in page


def test_report_names_a_broken_summary_and_its_error(sweep_folders, tmp_path, capsys):
    import shutil

    folder = tmp_path / "broken"
    shutil.copytree(sweep_folders / "sweep", folder)
    text = (folder / "summary.json").read_text()
    (folder / "summary.json").write_text(text[: len(text) // 2])
    assert main(["report", str(folder)]) == 2
    line = one_line(capsys)
    assert str(folder / "summary.json") in line and "not valid JSON" in line


def test_a_result_kind_the_page_does_not_know_gets_its_declared_section(tmp_path):
    """A new analysis declares its ReportSpec; io/report.py needs no edit to show it."""
    from dsfem.io.report import build_report
    from dsfem.io.results import ReportSpec, Result, Row, write_json

    class Novel(Result):
        kind = "novel"

        def report_spec(self):
            return ReportSpec("novel", "A novel analysis", "novel.json",
                              rows=(Row("answer", "answer", ".3g", 1.0, " m"),))

        def write(self, out_dir):
            return [write_json(Path(out_dir) / "novel.json", {"answer": 42.0})]

    Novel().write(tmp_path)
    page = build_report(tmp_path)
    assert sections(page) == ["novel"] and "A novel analysis" in page and ">42<" in page


def test_a_rewrite_removes_only_its_own_stale_files(tmp_path):
    from dsfem.io.results import read_manifest, record_files

    for name in ("a.png", "b.png", "other.png", "user_notes.txt"):
        (tmp_path / name).write_text("x")
    record_files(tmp_path, "one", [tmp_path / "a.png", tmp_path / "b.png"])
    record_files(tmp_path, "two", [tmp_path / "other.png"])
    record_files(tmp_path, "one", [tmp_path / "a.png"])  # the new run did not rewrite b.png
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "manifest.json", "other.png",
                                                          "user_notes.txt"]
    assert read_manifest(tmp_path)["results"]["one"]["files"] == ["a.png"]


# ----------------------------------------------------------------------------- right answers


def test_the_transients_static_mode_starts_at_rest(paper):
    """With the residual static mode at rest, the initial-velocity runs are the plain
    truncation's (the correction no longer makes 8 modes worse than 5 there), and the constant
    force keeps the correction's gain over plain truncation."""
    from dsfem.analysis.transient import run_transient

    def errors(case, corrected):
        s = run_transient(paper, case, modes=(5, 8), duration=10.0,
                          static_correction=corrected).summary()
        return s["rms_error_reduced_vs_full"]

    corrected, plain = errors("initial-velocity", True), errors("initial-velocity", False)
    for k in ("5", "8"):
        assert corrected[k] == pytest.approx(plain[k], abs=1e-3)
    assert corrected["8"] < corrected["5"]  # 0.755 against 0.776
    corrected, plain = errors("constant-force", True), errors("constant-force", False)
    assert corrected["5"] < plain["5"] and corrected["8"] < plain["8"]


def test_sweep_warm_up_says_it_is_compiling_when_it_takes_long(monkeypatch):
    from dsfem.analysis import severity

    notices = []
    monkeypatch.setattr(severity, "WARM_UP_NOTICE_S", 0.05)
    monkeypatch.setattr(severity, "point_task", lambda *a: time.sleep(0.5))
    severity.warm_up(load_config(PAPER), {"wob_n": 8e4, "rpm": 120.0,
                                          "controller": "constant_speed"},
                     severity.SweepSettings(), notices.append)
    assert len(notices) == 1 and "compiling" in notices[0] and "once per machine" in notices[0]
    monkeypatch.setattr(severity, "point_task", lambda *a: None)
    severity.warm_up(load_config(PAPER), {}, severity.SweepSettings(), notices.append)
    time.sleep(0.1)
    assert len(notices) == 1  # a warm cache says nothing


def test_sweep_ctrl_c_exits_within_about_a_second(tmp_path):
    """Ctrl-C at a terminal during a two-worker sweep: exit 130 soon after (the busy workers
    are killed, not waited for; measured 0.3-0.7 s on the loaded 2-core machine)."""
    out = tmp_path / "sweep"
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.Popen([sys.executable, "-m", "dsfem", "sweep", str(PAPER), "--wob",
                             "50e3:150e3:2", "--rpm", "60:180:2", "--duration", "20",
                             "--window", "5", "--out", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=env, start_new_session=True)
    points = out / "points"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None and not (
            points.is_dir() and any(points.glob("*.json"))):
        time.sleep(0.05)
    start = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    elapsed = time.monotonic() - start
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert elapsed < 2.0, f"{elapsed:.2f} s from Ctrl-C to exit"


class _FastClock:
    """In place of dsfem.io.results' time module: every reading is 0.7 s after the last, so a
    run of a coarse model looks long without being so."""

    def __init__(self):
        self.now = 0.0

    def perf_counter(self):
        self.now += 0.7
        return self.now


@pytest.mark.parametrize("command", ["simulate", "transient"])
def test_a_long_run_says_how_long_and_how_far_off_a_terminal(tmp_path, capsys, monkeypatch,
                                                             command):
    """Off a terminal (a log, CI), a run predicted to take long says so a wall second into the
    integration, then reports each tenth; a large model announces what comes before its
    set-up (the thresholds lowered to the coarse model's size and its run time)."""
    from dsfem import cli
    from dsfem.io import results as io_results

    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr("sys.stderr.isatty", lambda: False)
    monkeypatch.setattr(io_results, "time", _FastClock())
    monkeypatch.setattr(cli, "LARGE_MODEL_DOF", 10)
    monkeypatch.setattr(io_results, "LONG_RUN_S", 1.0)
    cfg = coarse_paper(tmp_path)
    args = (["simulate", str(cfg), "--duration", "4", "--window", "1", "--no-lateral"]
            if command == "simulate" else
            ["transient", str(cfg), "--case", "initial-velocity", "--duration", "4",
             "--out", str(tmp_path / "out")])
    assert main(args) == 0
    err = capsys.readouterr().err.splitlines()
    assert re.fullmatch(r"dsfem: \d+ DOF: building the model takes about \d+ s", err[0]), err
    assert re.fullmatch(rf"dsfem {command}: \d+ DOF over [\d.]+ s: the static state, then the "
                        r"integration, whose time is predicted a second after it starts", err[1])
    label = "stick-slip \\(full\\)" if command == "simulate" else "dsfem transient \\(full\\)"
    predicted = [line for line in err if re.fullmatch(
        rf"{label}: about \d+ (s|min|h) in all at \S+ simulated s per wall s \(t = .*\)", line)]
    assert len(predicted) == 1, err
    tenths = [line for line in err if re.match(rf"{label}: \d+ % \(t = ", line)]
    assert tenths and tenths[-1].startswith(label.replace("\\", "") + ": 100 % ("), err
