"""Every analysis result follows one protocol (dsfem.io.results.Result): a docstring saying
what it holds, to_dict() and summary() JSON-ready, plot(ax=None) -> Figure, figures() ->
{name: Figure}, write(dir) -> the paths it wrote, and columns {name: (unit, meaning)} that are
the columns (or keys) of what it writes. On a coarse paper string, so the whole module takes
seconds."""

from __future__ import annotations

import csv
import inspect
import json

import numpy as np
import pytest

import dsfem
from conftest import EXAMPLES, PAPER
from dsfem.analysis import (converge, modes, severity, stability, stickslip, torque_drag,
                            transient, wellpath)
from dsfem.dynamics.integrate import Response
from dsfem.io import results as io_results
from dsfem.io.plots import _pyplot
from dsfem.io.results import Result
from dsfem.model import statics
from dsfem.model.config import load_config

ANALYSES = (modes, stability, stickslip, transient, statics, severity, converge, torque_drag,
            wellpath)


def _coarse(src, dst):
    text = src.read_text()
    dst.write_text(text.replace("elements = 6", "elements = 3").replace("elements = 18", "elements = 12"))
    return dst


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """One result of every class, each with the CSV (or JSON) whose columns it documents:
    {class name: (result, file name or None, how to read its column names)}."""
    root = tmp_path_factory.mktemp("results")
    cfg_path = _coarse(PAPER, root / "coarse.toml")
    model = dsfem.load(cfg_path)
    config = model.config
    settings = severity.SweepSettings(duration_s=0.5, window_s=0.25)
    sweep = severity.severity_sweep(config, [50e3], [60.0, 120.0], "constant_speed",
                                    root / "sweep", settings, scheduler="serial")
    rec = severity.recommend(config, ["constant_speed"], [50e3], [60.0, 120.0], root / "rec",
                             settings, scheduler="serial")
    out = {
        "ModalResult": modes.modes(model, count=6),
        "CampbellResult": modes.campbell(model, [0.0, 60.0, 120.0], count=4),
        "StabilityMap": stability.stability_map(model, [50e3, 100e3], [60.0, 120.0]),
        "StickSlipResult": stickslip.simulate(dsfem.load(_coarse(EXAMPLES / "soft_speed.toml",
                                                                 root / "soft.toml")),
                                              duration=0.5, window_s=0.25),
        "TransientResult": transient.run_transient(model, "initial-velocity", modes=(3,),
                                                   duration=0.05),
        "StaticState": statics.static_state(model),
        "ConvergenceResult": converge.converge(config, levels=2, duration=0.3, window=0.2,
                                               lateral=False),
        "SeverityMap": sweep,
        "Recommendation": rec,
    }
    well = load_config(EXAMPLES / "j_well.toml")
    td = torque_drag.torque_drag(well)
    td.broomstick = torque_drag.broomstick(well, [0.2, 0.3], [1000.0, 3000.0])
    out |= {"TorqueDrag": td, "Broomstick": td.broomstick, "WellSurvey": wellpath.well_survey(well)}
    return out


def _result_classes():
    found = {}
    for module in ANALYSES:
        for obj in vars(module).values():
            if (inspect.isclass(obj) and issubclass(obj, Result) and obj is not Result
                    and obj.__module__ == module.__name__):
                found[obj.__name__] = obj
    return found


def test_every_result_class_is_covered(made):
    assert set(_result_classes()) == set(made)


@pytest.mark.parametrize("cls", [*_result_classes().values(), Response], ids=lambda c: c.__name__)
def test_docstring_says_what_it_holds(cls):
    doc = inspect.getdoc(cls) or ""
    # not the dataclass's generated signature: a text of its own
    assert doc and not doc.startswith(f"{cls.__name__}("), cls
    assert len(doc.split()) >= 20, f"{cls.__name__}: a short docstring: {doc!r}"


@pytest.mark.parametrize("name", sorted(_result_classes()))
def test_protocol(made, name, tmp_path):
    from matplotlib.figure import Figure

    res = made[name]
    assert isinstance(res, Result)
    # JSON-ready: strict JSON, no NaN or infinity
    json.dumps(res.to_dict(), allow_nan=False)
    summary = res.summary()
    assert isinstance(summary, dict) and summary
    json.dumps(summary, allow_nan=False)
    # columns: the same kind of member everywhere
    cols = res.columns
    assert isinstance(cols, dict) and cols
    for key, value in cols.items():
        assert isinstance(key, str) and len(value) == 2 and all(isinstance(v, str) for v in value), (key, value)
        assert value[1], key  # a meaning for every column
    plt = _pyplot()
    fig = res.plot()
    assert isinstance(fig, Figure)
    figs = res.figures()
    assert figs and all(isinstance(f, Figure) for f in figs.values())
    # the main figure is one of them (same title on its first axes)
    titles = [f.axes[0].get_title() for f in figs.values()]
    assert fig.axes[0].get_title() in titles
    plt.close("all")
    paths = res.write(tmp_path / "out")
    assert paths and all(p.exists() and p.parent == tmp_path / "out" for p in paths), paths
    assert len(set(paths)) == len(paths)
    written = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert sorted(p.name for p in paths) == written  # every file written is returned
    if res.writes_figures:
        assert {f"{n}.png" for n in figs} <= set(written)


def _csv_header(path):
    with open(path, newline="") as fh:
        return next(csv.reader(fh))


#: which file of write() each result's columns describe, and how to read its names
DOCUMENTED = {
    "CampbellResult": lambda d, r: _csv_header(d / "campbell.csv"),
    "StabilityMap": lambda d, r: _csv_header(d / "stability.csv"),
    "StickSlipResult": lambda d, r: _csv_header(d / "timeseries.csv"),
    "TransientResult": lambda d, r: _csv_header(d / "timeseries.csv"),
    "StaticState": lambda d, r: _csv_header(d / "static.csv"),
    "SeverityMap": lambda d, r: _csv_header(d / "severity.csv"),
    "ModalResult": lambda d, r: list(json.loads((d / "modes.json").read_text())["modes"][0]),
    "ConvergenceResult": lambda d, r: list(json.loads((d / "convergence.json").read_text())["levels"][0]),
    "Recommendation": lambda d, r: list(next(iter(json.loads(
        (d / "recommendation.json").read_text())["controllers"].values()))),
    "TorqueDrag": lambda d, r: _csv_header(d / "torque_drag_profile.csv"),
    "Broomstick": lambda d, r: _csv_header(d / "broomstick.csv"),
    "WellSurvey": lambda d, r: _csv_header(d / "well.csv"),
}


@pytest.mark.parametrize("name", sorted(DOCUMENTED))
def test_columns_are_what_is_written(made, name, tmp_path):
    res = made[name]
    res.write(tmp_path)
    _pyplot().close("all")
    assert DOCUMENTED[name](tmp_path, res) == list(res.columns)


@pytest.mark.parametrize("name", ["ModalResult", "CampbellResult", "StabilityMap", "StickSlipResult",
                                  "TransientResult", "ConvergenceResult", "SeverityMap",
                                  "Recommendation"])
def test_plot_into_given_axes(made, name):
    fig, ax = _pyplot().subplots()
    assert made[name].plot(ax=ax) is fig
    assert ax.has_data()
    _pyplot().close("all")


def test_static_state_draws_its_panels_into_three_axes(made):
    fig, axes = _pyplot().subplots(1, 3)
    assert made["StaticState"].plot(ax=axes) is fig
    assert all(a.has_data() for a in axes)
    with pytest.raises(ValueError, match="three axes"):
        made["StaticState"].plot(ax=axes[:2])
    _pyplot().close("all")


class _Clock:
    """A wall clock the test moves, in place of dsfem.io.results' time module."""

    def __init__(self):
        self.now = 1000.0

    def perf_counter(self):
        return self.now


def test_run_progress_predicts_a_long_run_and_reports_off_a_terminal(monkeypatch, capsys):
    """A run of 600 simulated s at 0.5 simulated s per wall s: about 20 min, said a wall second
    after its first chunk; then a line per tenth and at least every PROGRESS_EVERY_S."""
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr("sys.stderr.isatty", lambda: False)
    clock = _Clock()
    monkeypatch.setattr(io_results, "time", clock)
    report = io_results.run_progress("stick-slip (full)")
    clock.now += 50.0  # set-up (static state) before the first chunk: not in the rate
    report(0.1, 600.0)  # more than PROGRESS_EVERY_S since the start: the run has begun
    assert capsys.readouterr().err == "stick-slip (full): 0 % (t = 0.1 s of 600 s, 50.0 s wall)\n"
    clock.now += 2.0
    report(1.1, 600.0)  # 1 simulated s in 2 wall s
    lines = capsys.readouterr().err.splitlines()
    # 52 s so far + 598.9 s / 0.5 s/s left = 1250 s
    assert lines == ["stick-slip (full): about 21 min in all at 0.5 simulated s per wall s "
                     "(t = 1.1 s of 600 s after 52.0 s)"]
    clock.now += io_results.PROGRESS_EVERY_S
    report(16.1, 600.0)  # no new tenth, but PROGRESS_EVERY_S passed
    line = capsys.readouterr().err
    assert line.startswith("stick-slip (full): 3 % (t = 16.1 s of 600 s, 82.0 s wall, about ")
    assert line.endswith(" min to go)\n")
    clock.now += 1.0
    report(60.0, 600.0)  # a tenth
    assert capsys.readouterr().err.startswith("stick-slip (full): 10 % (t = 60 s of 600 s")
    clock.now += 1.0
    report(61.0, 600.0)
    assert capsys.readouterr().err == ""
    clock.now += 1.0
    report(600.0, 600.0)
    assert capsys.readouterr().err.startswith("stick-slip (full): 100 % (t = 600 s of 600 s, ")


@pytest.mark.parametrize("tty", [True, False])
def test_run_progress_says_nothing_of_a_short_run(monkeypatch, capsys, tty):
    """A 5 s run: the bar alone on a terminal, nothing off one (a log)."""
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr("sys.stderr.isatty", lambda: tty)
    clock = _Clock()
    monkeypatch.setattr(io_results, "time", clock)
    report = io_results.run_progress("stick-slip (full)")
    for k in range(1, 11):
        clock.now += 0.5
        report(6.0 * k, 60.0)  # 12 simulated s per wall s: 5 s in all
    err = capsys.readouterr().err
    assert "in all" not in err
    assert err.count("\r") == 10 if tty else err == ""


def test_json_helpers():
    from pathlib import Path

    doc = {"a": np.float64(1.5), "b": [np.nan, np.inf, 2], "c": np.arange(3), "d": (np.bool_(True),),
           "e": Path("x/y")}
    assert io_results.json_ready(doc) == {"a": 1.5, "b": [None, None, 2], "c": [0, 1, 2],
                                          "d": [True], "e": "x/y"}
    # the encoder keeps values as they are (a NaN stays NaN, as the sweep records had it)
    loaded = json.loads(json.dumps(doc, default=io_results.json_default))
    assert loaded["a"] == 1.5 and loaded["c"] == [0, 1, 2] and loaded["d"] == [True]
    assert loaded["e"] == "x/y" and np.isnan(loaded["b"][0]) and loaded["b"][1:] == [np.inf, 2]
    assert io_results.json_number(np.float32(np.nan)) is None
    assert io_results.json_number(np.bool_(False)) is False
    assert io_results.json_number(3) == 3.0 and io_results.json_number("x") == "x"
    with pytest.raises(TypeError):
        io_results.json_default(object())


def test_progress_bars(monkeypatch, capsys):
    """One bar for simulations and sweeps: silent (simulations) or a line per tenth (sweeps)
    off a terminal, the redrawn bar on one."""
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr("sys.stderr.isatty", lambda: False)
    assert io_results.terminal_progress("x") is None
    report = io_results.count_progress("sweep (soft)")
    for done in range(21):
        report(done, 20)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 11 and lines[0].startswith("sweep (soft): 0/20 points (")
    assert lines[-1].startswith("sweep (soft): 20/20 points (")
    monkeypatch.setattr("sys.stderr.isatty", lambda: True)
    sim = io_results.terminal_progress("stick-slip (full)")
    sim(5.0, 10.0)
    sim(10.0, 10.0)
    err = capsys.readouterr().err
    assert err.startswith("\rstick-slip (full) [" + "#" * 15 + " " * 15 + "]  50.0%  t =    5.000 s")
    assert err.endswith(" s wall) \n") and err.count("\r") == 2
    bar = io_results.count_progress("sweep")
    bar(3, 4)
    assert capsys.readouterr().err.startswith("\rsweep [" + "#" * 22 + " " * 8 + "] 3/4 points  (")
    monkeypatch.setenv("CI", "1")
    assert io_results.terminal_progress() is None
