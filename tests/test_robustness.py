"""Issue 9, parts 2-5: large meshes, wrong answers that looked right, one-line errors, messages.

Every case is checked where the user meets it: the CLI (exit code, one stderr line, nothing
written) or the Python API (exception type and message).
"""

import math
import os
import signal
import subprocess
import sys
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

import dsfem
from dsfem import cli
from dsfem.model import drillstring as model_module
from dsfem.model.config import ConfigError, config_from_dict, load_config
from dsfem.model.drillstring import MemoryLimitError, Model
from dsfem.analysis import modes as modal
from conftest import ROOT, EXAMPLES, PAPER

TF = EXAMPLES / "torque_feedback.toml"


def one_error_line(capsys, prefix="dsfem: error: "):
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(prefix), lines[0]
    return lines[0]


def paper_text(**replace):
    text = PAPER.read_text()
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    return text


def refined(config, elements: int):
    d = config.to_dict()
    d["sections"][0]["elements"] = int(0.75 * elements)
    d["sections"][1]["elements"] = elements - int(0.75 * elements)
    return config_from_dict(d)


# ----------------------------------------------------------------------------- large meshes


def test_modes_of_a_large_mesh_use_the_sparse_solver_and_stay_right(monkeypatch):
    """2000 elements (12 000 DOF): the dense 24 000-state problem would need ~46 GB; the
    shift-invert ARPACK route gives the lowest modes, and the first torsional one is the
    analytic two-section frequency (docs/validation/index.md)."""
    from test_modes_analytic import COLLAR, G_SHEAR, PIPE, RHO, polar_moment, two_section_roots

    import scipy.linalg

    def no_dense(*a, **k):
        raise AssertionError("the dense eigensolver was called")

    big = Model(refined(dsfem.load(PAPER).config, 2000))
    assert big.n_dof > 10_000
    monkeypatch.setattr(scipy.linalg, "eig", no_dense)
    monkeypatch.setattr(scipy.linalg, "eigh", no_dense)
    res = modal.modes(big, rpm=0, count=30)
    kt = two_section_roots(polar_moment(**PIPE), polar_moment(**COLLAR), PIPE["length"],
                           COLLAR["length"], 1)
    f_t = kt[0] * math.sqrt(G_SHEAR / RHO) / (2 * math.pi)
    tors = res.frequencies_hz[np.array(res.families) == "torsional"]
    assert tors[0] == pytest.approx(f_t, rel=1e-6)
    assert np.all(np.diff(res.frequencies_hz) >= -1e-12)
    spinning = modal.modes(big, count=12)  # 110 rpm: gyroscopic state space, still sparse
    assert set(spinning.whirl[:12]) == {"forward", "backward"}
    np.testing.assert_allclose(spinning.frequencies_hz[0::2], res.frequencies_hz[0:12:2], rtol=1e-3)


def test_sparse_and_dense_modes_agree_on_the_paper_mesh():
    m = dsfem.load(PAPER)
    for rpm in (0.0, 110.0):
        d, s = modal.modes(m, rpm=rpm, count=12, solver="dense"), modal.modes(m, rpm=rpm, count=12, solver="sparse")
        np.testing.assert_allclose(s.frequencies_hz, d.frequencies_hz, rtol=1e-9)
        assert s.families == d.families and s.whirl == d.whirl


def test_dense_problem_too_large_for_memory_is_refused_in_one_line(tmp_path, monkeypatch, capsys):
    """The estimate comes before the allocation: with 1 MB available the paper's 280-state
    problem (about 6 MB) is refused with what it needs and what to do instead."""
    monkeypatch.setattr(model_module, "available_memory", lambda: 1e6)
    m = dsfem.load(PAPER)
    with pytest.raises(MemoryLimitError, match=r"needs about .* GiB of memory, .* GiB are available; "
                                               r"ask for the lowest modes only"):
        modal.modes(m, count=None)
    out = tmp_path / "out"
    assert cli.main(["transient", str(PAPER), "--case", "initial-velocity", "--duration", "0.1",
                     "--out", str(out)]) == 2
    assert "the dense state-space eigenproblem of 280 x 280 needs about" in one_error_line(capsys)
    assert not out.exists()
    monkeypatch.setattr(model_module, "available_memory", lambda: 4e9)
    big = Model(refined(m.config, 4000))  # (with 1 MB its own 36 MB are refused: hostile tests)
    with pytest.raises(MemoryLimitError, match="a dense matrix of 23996 x 23996 needs about 4.3 GiB"):
        big.stiffness  # noqa: B018


def test_cli_large_stability_map_refused_with_memory_in_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(model_module, "available_memory", lambda: 1e9)
    cfg = tmp_path / "big.toml"
    cfg.write_text(paper_text(**{"elements = 18": "elements = 7500", "elements = 6": "elements = 2500"}))
    out = tmp_path / "out"
    assert cli.main(["stability", str(cfg), "--wob", "100e3", "--rpm", "110", "--out", str(out)]) == 2
    line = one_error_line(capsys)
    assert "the linear stability eigenproblem" in line and "GiB" in line
    assert not out.exists()


# ----------------------------------------------------------------------------- wrong answers


def test_non_finite_eigenvalues_are_an_error_not_an_empty_table(tmp_path, capsys, monkeypatch):
    """A reported case (a 0.1 m collar of 6 elements, WOB 0) with the element-length guard
    lifted: LAPACK returns non-finite eigenvalues; `modes` says so instead of printing nothing."""
    monkeypatch.setattr(model_module, "MAX_ELEMENT_LENGTH_RATIO", math.inf)
    cfg = tmp_path / "c.toml"
    cfg.write_text(paper_text(**{"length = 200": "length = 0.1", "wob = 100e3": "wob = 0"}))
    assert cli.main(["modes", str(cfg)]) == 2
    line = one_error_line(capsys)
    assert "eigenvalues are not finite" in line


def test_rpm_zero_is_not_stick_slip():
    from dsfem.analysis.stickslip import simulate

    cfg = dsfem.load(PAPER).config.with_top(rpm=0.0)
    res = simulate(Model(cfg, lateral=False), duration=2.0, window_s=1.0)
    assert res.metrics["regime"] == "not turning"
    assert res.metrics["stick_slip"] is False
    assert res.summary()["regime"] == "not turning"


@pytest.mark.parametrize("command", [
    ["modes"],
    ["simulate", "--duration", "1"],
    ["stability", "--wob", "100e3", "--rpm", "110"],
    ["sweep", "--wob", "100e3", "--rpm", "110", "--scheduler", "serial", "--duration", "1",
     "--window", "0.5"],
])
def test_tiny_section_is_refused_naming_it(tmp_path, capsys, command):
    """A 1e-9 m section next to 55 m elements: refused before any analysis, naming the section
    (not bit.wob, no RuntimeError or ZeroDivisionError)."""
    text = PAPER.read_text() + '''
[[sections]]
name = "sliver"
length = 1e-9
outer_diameter = 0.2286
inner_diameter = 0.0762
elements = 1
'''
    cfg = tmp_path / "sliver.toml"
    cfg.write_text(text)
    out = tmp_path / "out"
    args = [command[0], str(cfg), *command[1:]] + (["--out", str(out)] if command[0] != "modes" else [])
    assert cli.main(args) == 2
    line = one_error_line(capsys)
    assert "sections 'sliver'" in line and "differ by a factor" in line and "bit.wob" not in line
    assert not out.exists()


def test_element_length_ratio_limit():
    cfg = dsfem.load(PAPER).config.with_bit(wob=0.0)  # pipe 55.6 m elements
    d = cfg.to_dict()
    d["sections"][1]["length"] = 0.06  # 0.01 m elements: ratio 5560
    with pytest.raises(ConfigError, match="sections 'drill collar'.*factor 5.56e\\+03"):
        Model(config_from_dict(d))
    d["sections"][1]["elements"] = 1  # 0.06 m: ratio 926, within the limit
    modal.modes(Model(config_from_dict(d)), count=3)


# ----------------------------------------------------------------------------- tracebacks


def test_dask_distributed_is_a_core_dependency():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert any(d.replace(" ", "").startswith("dask[distributed]") for d in project["dependencies"])


def test_sweep_ctrl_c_at_a_terminal_gives_no_worker_tracebacks(tmp_path):
    """SIGINT to the whole process group (what a terminal's Ctrl-C does) during a LocalCluster
    sweep: exit 130, the resume hint, no tracebacks from the workers or at exit."""
    out = tmp_path / "sweep"
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.Popen([sys.executable, "-m", "dsfem.cli", "sweep", str(PAPER), "--wob",
                             "50e3:150e3:3", "--rpm", "60:180:3", "--duration", "20", "--window",
                             "5", "--out", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=env, start_new_session=True)
    deadline = time.monotonic() + 120
    points = out / "points"
    while time.monotonic() < deadline and proc.poll() is None and not (
            points.is_dir() and any(points.glob("*.json"))):
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "Error" not in err, err
    assert "run the same command again to resume" in err
    assert len(err.strip().splitlines()) <= 12  # progress lines and the hint


# ----------------------------------------------------------------------------- messages


def test_changed_window_on_resume_names_the_field_and_both_values(tmp_path, capsys):
    base = ["sweep", str(PAPER), "--wob", "60e3", "--rpm", "120", "--duration", "2",
            "--scheduler", "serial", "--out", str(tmp_path)]
    assert cli.main(base + ["--window", "1"]) == 0
    capsys.readouterr()
    assert cli.main(base + ["--window", "1.5"]) == 2
    line = one_error_line(capsys)
    assert "settings.window_s: 1.0 -> 1.5" in line


def test_meta_differences_are_not_cut():
    from dsfem.distributed.engine import _meta_differences

    old = {"settings": {"duration_s": 60.0, "dt_out_s": 0.01, "start": "rest", "window_s": 20.0},
           "config_sha256": "a" * 16}
    new = {"settings": {**old["settings"], "window_s": 10.0}, "config_sha256": "a" * 16}
    assert _meta_differences(old, new) == "settings.window_s: 20.0 -> 10.0"


OUT_COMMANDS = [
    ["campbell", "--rpm", "0:100:3"],
    ["transient", "--case", "initial-velocity"],
    ["simulate"],
    ["stability", "--wob", "100e3", "--rpm", "110"],
    ["sweep", "--wob", "100e3", "--rpm", "110"],
    ["recommend"],
    ["run"],
]


@pytest.mark.parametrize("command", OUT_COMMANDS, ids=[c[0] for c in OUT_COMMANDS])
def test_unwritable_out_is_refused_before_any_work(tmp_path, capsys, command):
    locked = tmp_path / "locked"
    locked.mkdir()
    for target in ("/proc/dsfem-x", str(locked / "sub")):
        if target.startswith(str(locked)):
            locked.chmod(0o500)
            if os.access(locked, os.W_OK) and os.geteuid() == 0:
                # root ignores permissions: the probe still has to try, and succeeds
                locked.chmod(0o700)
                continue
        start = time.perf_counter()
        assert cli.main([command[0], str(PAPER), *command[1:], "--out", target]) == 2
        line = one_error_line(capsys)
        assert f"--out {target}: cannot write there" in line, line
        assert time.perf_counter() - start < 5.0  # before the work (60 s simulations etc.)
        locked.chmod(0o700)
    assert not any(locked.iterdir())


@pytest.mark.parametrize("args, message", [
    (["--duration=-1"], "--duration -1: must be > 0 s"),
    (["--duration", "0"], "--duration 0: must be > 0 s"),
    (["--duration", "0.005"], "--duration 0.005: must be at least 0.01 s (one output step"),
    (["--window=-1"], "--window -1: must be > 0 s"),
])
def test_simulate_duration_messages(capsys, args, message):
    assert cli.main(["simulate", str(PAPER), *args]) == 2
    line = one_error_line(capsys)
    assert message in line and "dt_out" not in line


def test_huge_rpm_is_refused_without_a_warning(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert cli.main(["modes", str(PAPER), "--rpm", "1e308"]) == 2
        assert "--rpm 1e308: must be < 100000" in one_error_line(capsys)
        assert cli.main(["campbell", str(PAPER), "--rpm", "0:1e308:3", "--out", "unused"]) == 2
        assert "values must be < 100000" in one_error_line(capsys)
    with pytest.raises(ConfigError, match="top.rpm = 1e\\+308: must be a number >= 0 and < 100000"):
        config_from_dict({**dsfem.load(PAPER).config.to_dict(), "top": {"rpm": 1e308}})


def test_utf8_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + PAPER.read_bytes())
    assert load_config(path).to_dict() == load_config(PAPER).to_dict()


def test_api_argument_types_are_named():
    from dsfem.analysis.severity import severity_sweep
    from dsfem.analysis.stability import stability_map
    from dsfem.analysis.stickslip import simulate
    from dsfem.analysis.transient import run_transient

    m = dsfem.load(PAPER)
    with pytest.raises(TypeError, match="^config: expected a dsfem Config"):
        Model(str(PAPER))
    with pytest.raises(TypeError, match="^path: expected a file name"):
        load_config(42)
    with pytest.raises(TypeError, match="^model: expected a dsfem Model"):
        simulate(str(PAPER))
    with pytest.raises(TypeError, match="^duration: expected a number of seconds, got str"):
        simulate(m, duration="60")
    with pytest.raises(TypeError, match="^model: expected a dsfem Model"):
        stability_map(m.config, [1e5], [60.0])
    with pytest.raises(ValueError, match="^wob, rpm: must be lists of numbers"):
        stability_map(m, ["a"], [60.0])
    with pytest.raises(TypeError, match="^model: expected a dsfem Model"):
        m.config and dsfem.analysis.modes.modes(m.config)
    with pytest.raises(ValueError, match="^rpm = 'fast': must be a number"):
        modal.modes(m, rpm="fast")
    with pytest.raises(ValueError, match="^count = 2.5: must be an integer"):
        modal.modes(m, count=2.5)
    with pytest.raises(TypeError, match="^config: expected a dsfem Config"):
        severity_sweep(m.config.to_dict(), [1e5], [60.0], "stiff", "unused")
    with pytest.raises(TypeError, match="^model: expected a dsfem Model"):
        run_transient(None, "initial-velocity")


def test_window_is_checked_before_the_simulation(monkeypatch):
    from dsfem.analysis import stickslip

    class NoRun:
        def __init__(self, *a, **k):
            raise AssertionError("the simulation started before window_s was checked")

    monkeypatch.setattr(stickslip, "Dynamics", NoRun)
    with pytest.raises(ValueError, match="^window_s = -1.0: must be a finite number of seconds > 0"):
        stickslip.simulate(dsfem.load(PAPER), duration=1.0, window_s=-1)


@pytest.mark.slow
def test_modes_of_10000_elements_from_the_cli(tmp_path, capsys):
    """A reported case: 10 000 elements (60 000 DOF) used to end in _ArrayMemoryError; the
    sparse solver answers (16 s for the whole CLI process on the standard machine)."""
    cfg = tmp_path / "fine.toml"
    cfg.write_text(paper_text(**{"elements = 18": "elements = 7500", "elements = 6": "elements = 2500"}))
    assert cli.main(["modes", str(cfg), "--json"]) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert data["dof"] == 59996 and len(data["modes"]) == 12
    assert data["modes"][0]["frequency_hz"] == pytest.approx(0.02326, rel=1e-3)


# ----------------------------------------------------------------------------- one check per rule


@pytest.mark.parametrize("kwargs, message", [
    ({"duration": -1.0}, "duration = -1.0: must be a finite number of seconds > 0"),
    ({"duration": 5.0, "dt_out": 10.0}, "duration = 5: must be at least dt_out = 10 s (the output step)"),
    ({"duration": 5.0, "window": 10.0, "window_within_duration": True},
     "window_s = 10: must not exceed duration = 5 s"),
    ({"window": math.nan}, "window_s = nan: must be a finite number of seconds > 0"),
])
def test_check_times_names_the_field_and_its_range(kwargs, message):
    from dsfem.model.options import RangeError, check_times

    with pytest.raises(RangeError) as err:
        check_times(**kwargs)
    assert str(err.value) == message and isinstance(err.value, ValueError)
    assert check_times(5.0, 10.0, 0.01) == (5.0, 10.0, 0.01)  # a window may exceed by default


def test_the_analyses_share_the_time_check():
    from dsfem.analysis.converge import converge
    from dsfem.analysis.metrics import stick_slip_metrics
    from dsfem.analysis.severity import SweepSettings
    from dsfem.model.options import RangeError

    with pytest.raises(RangeError, match="^window = -1.0: must be a finite number of seconds > 0"):
        converge(dsfem.load(PAPER).config, duration=1.0, window=-1.0)
    with pytest.raises(RangeError, match="^window_s = -1.0"):
        stick_slip_metrics(np.arange(4.0), np.ones(4), 1.0, np.zeros(4), window_s=-1.0)
    with pytest.raises(RangeError, match="^window_s = 10: must not exceed duration_s = 5 s"):
        SweepSettings(duration_s=5.0, window_s=10.0)


@pytest.mark.parametrize("command, args, message", [
    ("converge", ["--duration", "0"], "--duration 0: must be > 0 s"),
    ("converge", ["--window=-2"], "--window -2: must be > 0 s"),
    ("transient", ["--case", "initial-velocity", "--duration", "0.001", "--out", "unused"],
     "--duration 0.001: must be at least 0.005 s (one output step of the time series)"),
    ("run", ["--duration", "0.001", "--out", "unused"],
     "--duration 0.001: must be at least 0.01 s (one output step of the time series)"),
    ("stability", ["--wob", "1e5", "--rpm", "0:100:3"], "--rpm 0:100:3: values must be > 0 rev/min"),
    ("stability", ["--wob=-1", "--rpm", "60"], "--wob -1: values must be >= 0 N"),
    ("stability", ["--wob", "1e5", "--rpm", "1e308"], "--rpm 1e308: values must be < 100000 rev/min"),
])
def test_cli_words_the_analysis_checks_for_its_options(capsys, command, args, message):
    assert cli.main([command, str(PAPER), *args]) == 2
    assert one_error_line(capsys) == f"dsfem: error: {message}"
    assert not Path("unused").exists()


def test_paper_case_checks_its_arguments_before_the_work(tmp_path):
    from dsfem.analysis.paper import run_paper_case
    from dsfem.model.options import RangeError

    with pytest.raises(TypeError, match="^model: expected a dsfem Model"):
        run_paper_case(str(PAPER), tmp_path / "out")
    with pytest.raises(RangeError, match="^duration = 0.001: must be at least dt_out = 0.01 s"):
        run_paper_case(dsfem.load(PAPER), tmp_path / "out", duration=0.001)
    assert not (tmp_path / "out").exists()
