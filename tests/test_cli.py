"""Command-line interface (src/dsfem/cli.py): output formats, files written, one-line errors."""

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dsfem import __version__
from dsfem.cli import COMMANDS, CLIError, Command, _modes_arguments, main, parse_list, parse_range
from conftest import EXAMPLES, PAPER

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FAMILIES = {"axial", "lateral", "torsional"}

SECTION_DEFAULTS = {"length": "100", "outer_diameter": "0.127", "inner_diameter": "0.095",
                    "elements": "4"}


def small_config(tmp_path, extra_section_line="", **section):
    """A one-section config file; ``section`` overrides the TOML text of a section key."""
    values = SECTION_DEFAULTS | section
    lines = [
        "[material]", "density = 7850", "youngs_modulus = 210e9", "shear_modulus = 76.923e9",
        "[[sections]]", 'name = "pipe"', *(f"{k} = {v}" for k, v in values.items()),
        extra_section_line,
    ]
    path = tmp_path / "case.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def error_line(capsys):
    """The single stderr line of a failed run (asserting there is exactly one, no traceback)."""
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("dsfem: error: ")
    return lines[0]


# ----------------------------------------------------------------------------- modes


def check_modes_json(data, dof, rpm):
    assert set(data) == {"dof", "rpm", "modes"}
    assert data["dof"] == dof
    assert data["rpm"] == rpm
    assert data["modes"]
    for i, mode in enumerate(data["modes"]):
        assert set(mode) == {"index", "frequency_hz", "family", "whirl"}
        assert mode["index"] == i + 1
        assert isinstance(mode["frequency_hz"], float) and mode["frequency_hz"] > 0
        assert mode["family"] in FAMILIES
        assert mode["whirl"] in {"forward", "backward", None}
        if mode["family"] != "lateral":
            assert mode["whirl"] is None
    freqs = [m["frequency_hz"] for m in data["modes"]]
    assert freqs == sorted(freqs)


def test_modes_json_paper_case(capsys):
    assert main(["modes", str(PAPER), "--rpm", "0", "--count", "8", "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out)  # exactly one JSON document on stdout
    check_modes_json(data, dof=140, rpm=0.0)
    assert len(data["modes"]) == 8
    assert all(m["whirl"] is None for m in data["modes"])  # no whirl without spin


def test_modes_json_console_script_default_rpm():
    """The installed `dsfem` script; the default speed is the config's top.rpm (110)."""
    exe = shutil.which("dsfem") or str(Path(sys.executable).with_name("dsfem"))
    run = subprocess.run([exe, "modes", str(PAPER), "--count", "6", "--json"],
                         capture_output=True, text=True, timeout=300, check=False)
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)
    check_modes_json(data, dof=140, rpm=110.0)
    assert len(data["modes"]) == 6
    whirls = {m["whirl"] for m in data["modes"] if m["family"] == "lateral"}
    assert whirls == {"forward", "backward"}


def test_modes_text(capsys):
    assert main(["modes", str(PAPER), "--rpm", "0", "--count", "5"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("Model(") and "140 free DOF" in lines[0] and "0 rpm" in lines[0]
    assert lines[1].split()[:2] == ["#", "f"]
    assert len(lines) == 2 + 5
    assert [line.split()[0] for line in lines[2:]] == ["1", "2", "3", "4", "5"]
    assert {line.split()[2] for line in lines[2:]} <= {"axial", "lateral", "torsional"}


# ----------------------------------------------------------------------------- campbell


def test_campbell_writes_csv_and_png(tmp_path, capsys):
    out = tmp_path / "new" / "dir"
    code = main(["campbell", str(PAPER), "--rpm", "0:120:3", "--out", str(out), "--count", "6",
                 "--orders", "1,3"])
    assert code == 0
    printed = capsys.readouterr().out.split()
    csv_path, png_path = out / "campbell.csv", out / "campbell.png"
    assert printed == [str(csv_path), str(out / "critical_speeds.csv"), str(out / "campbell.json"),
                       str(png_path)]
    with csv_path.open() as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    assert header[0] == "rpm" and len(header) == 1 + 6  # one column per mode branch
    assert all(h.endswith("_hz") and h.split("_")[0] in FAMILIES for h in header[1:])
    assert len(body) == 3
    assert [float(r[0]) for r in body] == [0.0, 60.0, 120.0]
    data = png_path.read_bytes()
    assert len(data) > 1000 and data.startswith(PNG_SIGNATURE)


# ----------------------------------------------------------------------------- errors


BAD_SECTIONS = [
    ({"inner_diameter": "0.2"}, "", "sections[0].inner_diameter"),  # ID >= OD
    ({"inner_diameter": "0.127"}, "", "sections[0].inner_diameter"),  # ID = OD
    ({"length": "-5"}, "", "sections[0].length"),
    ({"length": "0"}, "", "sections[0].length"),
    ({"elements": "0"}, "", "sections[0].elements"),
    ({}, 'colour = "red"', "sections[0].colour"),  # unknown key
    ({"length": '"100"'}, "", "sections[0].length"),  # a string for a number
]


@pytest.mark.parametrize("section, extra, field", BAD_SECTIONS,
                         ids=["id>od", "id=od", "negative-length", "zero-length", "zero-elements",
                              "unknown-key", "string-number"])
def test_bad_config_is_one_line_exit_2(tmp_path, capsys, section, extra, field):
    path = small_config(tmp_path, extra, **section)
    assert main(["modes", str(path)]) == 2
    line = error_line(capsys)
    assert field in line and str(path) in line
    assert capsys.readouterr().out == ""


def test_bad_config_campbell_writes_nothing(tmp_path, capsys):
    path = small_config(tmp_path, length="-5")
    out = tmp_path / "out"
    assert main(["campbell", str(path), "--rpm", "0:100:3", "--out", str(out)]) == 2
    assert "sections[0].length" in error_line(capsys)
    assert not out.exists()


def test_good_small_config_runs(tmp_path, capsys):
    assert main(["modes", str(small_config(tmp_path)), "--rpm", "0", "--json"]) == 0
    check_modes_json(json.loads(capsys.readouterr().out), dof=5 * 6 - 10, rpm=0.0)  # table: u, φ + 4 lateral; bit: 4 lateral


def test_missing_config_file(tmp_path, capsys):
    missing = tmp_path / "nope.toml"
    assert main(["modes", str(missing)]) == 2
    line = error_line(capsys)
    assert str(missing) in line and "cannot read" in line


def test_model_value_error_is_one_line(capsys):
    assert main(["modes", str(PAPER), "--count", "0"]) == 2
    assert error_line(capsys) == "dsfem: error: --count 0: must be an integer >= 1"
    assert main(["modes", str(PAPER), "--rpm=-5"]) == 2
    assert error_line(capsys) == "dsfem: error: --rpm -5: must be >= 0"


@pytest.mark.parametrize("rpm, message", [
    ("0:200:0", "--rpm 0:200:0: N must be an integer >= 1"),
    ("200:0:5", "--rpm 200:0:5: A must not exceed B"),
    ("-5:10:3", "--rpm -5:10:3: values must be >= 0"),
    ("0:200:2.5", "--rpm 0:200:2.5: N must be an integer >= 1"),
    ("x:200:5", "--rpm x:200:5: A must be a finite number"),
    ("0:nan:5", "--rpm 0:nan:5: B must be a finite number"),
    ("0:200", "--rpm 0:200: expected A:B:N (N values from A to B) or a single value A"),
])
def test_bad_rpm_range_writes_nothing(tmp_path, capsys, rpm, message):
    out = tmp_path / "out"
    assert main(["campbell", str(PAPER), f"--rpm={rpm}", "--out", str(out)]) == 2
    assert error_line(capsys) == f"dsfem: error: {message}"
    assert not out.exists()


def test_bad_orders_and_out_path(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["campbell", str(PAPER), "--rpm", "0", "--out", str(out), "--orders", "1,0"]) == 2
    assert "--orders 1,0" in error_line(capsys)
    assert not out.exists()
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["campbell", str(PAPER), "--rpm", "0", "--out", str(blocker)]) == 2
    assert "is not a directory" in error_line(capsys)


@pytest.mark.parametrize("bug", [
    lambda: {}["bug"],  # KeyError
    lambda: np.zeros(3) + np.zeros(2),  # a ValueError from numpy, not a refusal by dsfem
    lambda: int("x"),  # a ValueError from Python itself
])
def test_internal_error_is_short_exit_1_with_a_report_hint(monkeypatch, capsys, bug):
    """A bug is not bad input: one line, exit 1, a hint to report it; --traceback shows it."""

    def broken(args):
        bug()

    monkeypatch.setitem(COMMANDS, "modes", Command("modes", "broken", _modes_arguments, broken))
    assert main(["modes", str(PAPER)]) == 1
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dsfem: internal error: ")
    assert "please report it" in lines[0]
    with pytest.raises(Exception):
        main(["--traceback", "modes", str(PAPER)])


def test_value_error_raised_by_dsfem_is_input(monkeypatch, capsys):
    """dsfem's API refuses bad arguments with InputError (a ValueError): that is input (exit 2)."""
    from dsfem.analysis.metrics import stick_slip_metrics

    def refused(args):
        stick_slip_metrics([0.0, 1.0], [1.0, 1.0], 1.0, [0.0, 0.0], window_s=1.0)

    monkeypatch.setitem(COMMANDS, "modes", Command("modes", "refused", _modes_arguments, refused))
    assert main(["modes", str(PAPER)]) == 2
    assert "at least 3 samples" in error_line(capsys)


def test_every_deliberate_refusal_is_an_input_error():
    """The CLI tells bad input from a bug by type (InputError), so no runtime module may refuse
    with a plain ValueError, except inside numba-compiled functions (which can raise only
    built-in exceptions there, and do so only for an impossible law id: a bug)."""
    import ast

    src = Path(__file__).resolve().parents[1] / "src" / "dsfem"
    plain = []
    for path in sorted(src.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        compiled = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef) and any(
                    "jit" in ast.unparse(d) for d in node.decorator_list):
                compiled.update(range(node.lineno, node.end_lineno + 1))
        for node in ast.walk(tree):
            if (isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call)
                    and ast.unparse(node.exc.func) == "ValueError" and node.lineno not in compiled):
                plain.append(f"{path.relative_to(src)}:{node.lineno}")
    assert not plain, plain
    assert len(list(src.rglob("*.py"))) > 30  # the scan saw the package


def test_keyboard_interrupt_is_exit_130_without_traceback(monkeypatch, capsys):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setitem(COMMANDS, "modes", Command("modes", "x", _modes_arguments, interrupted))
    assert main(["modes", str(PAPER)]) == 130
    assert capsys.readouterr().err.strip() == "dsfem: interrupted"

# ----------------------------------------------------------------------------- parsers, misc


def test_parse_range_values():
    np.testing.assert_array_equal(parse_range("0:200:5", "--rpm"), [0, 50, 100, 150, 200])
    np.testing.assert_array_equal(parse_range("60", "--rpm"), [60.0])
    np.testing.assert_array_equal(parse_range(" 5 : 5 : 1 ", "--rpm"), [5.0])
    np.testing.assert_array_equal(parse_range("-5:5:3", "--x", minimum=-10), [-5, 0, 5])


@pytest.mark.parametrize("text, message", [
    ("0:200:0", "--rpm 0:200:0: N must be an integer >= 1"),
    ("200:0:5", "--rpm 200:0:5: A must not exceed B"),
    ("-3", "--rpm -3: values must be >= 0"),
    ("1:2:3:4", "--rpm 1:2:3:4: expected A:B:N (N values from A to B) or a single value A"),
    ("", "--rpm : value must be a finite number"),
])
def test_parse_range_errors(text, message):
    with pytest.raises(CLIError) as err:
        parse_range(text, "--rpm")
    assert str(err.value) == message


def test_parse_range_wob_message():
    with pytest.raises(CLIError, match=r"^--wob -5:10:3: values must be >= 0$"):
        parse_range("-5:10:3", "--wob")


def test_parse_list():
    assert parse_list("1,3", "--orders") == (1.0, 3.0)
    assert parse_list("0.5", "--orders") == (0.5,)
    with pytest.raises(CLIError, match="--orders 1,x"):
        parse_list("1,x", "--orders")


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"dsfem {__version__}"


def test_registry_lists_subcommands():
    assert {"modes", "campbell"} <= set(COMMANDS)


def test_usage_error_exit_2_in_one_line(capsys):
    """argparse's usage errors are one line each, as every other error, naming the command and
    where its help is."""
    assert main([]) == 2
    assert capsys.readouterr().err == ("dsfem: error: the following arguments are required: "
                                       "COMMAND (dsfem --help)\n")
    assert main(["modes"]) == 2
    assert capsys.readouterr().err == ("dsfem: error: modes: the following arguments are "
                                       "required: CONFIG (dsfem modes --help)\n")
    assert main(["simulate", str(PAPER), "--integrator", "euler"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "invalid choice: 'euler'" in err, err


@pytest.mark.parametrize("name, ran, extra", [("dop853", "dop853", []), ("dopri5", "dopri5", []),
                                             ("generalized_alpha", "generalized-alpha", []),
                                             ("exponential", "exponential",
                                              ["--model", "reduced"])])
def test_integrator_choice_is_the_one_that_runs(name, ran, extra, capsys):
    """--integrator names the integrator that runs (summary's integrator says so)."""
    assert main(["simulate", str(PAPER), "--duration", "4", "--integrator", name, "--json"]
                + (extra or ["--no-lateral"])) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["integrator"].startswith(ran)
    assert 1.5 < data["peak_ratio"] < 3.5
