"""Command-line interface: ``dsfem <subcommand> CONFIG ...``.

    dsfem modes examples/khulief2007.toml --rpm 0 --json
    dsfem campbell examples/khulief2007.toml --rpm 0:200:21 --out out/ --orders 1,3

Adding a subcommand: write a function that adds its arguments to a parser and a runner
``run(args) -> int | None``, and register them with the ``@command`` decorator:

    def _transient_arguments(parser):
        add_config_argument(parser)
        parser.add_argument("--out", required=True, metavar="DIR")

    @command("transient", "time integration of the model", _transient_arguments)
    def run_transient(args):
        model = load_model(args.config)
        ...

Bad user input raises ``CLIError`` (or another dsfem.model.config.InputError such as ConfigError, a
ValueError raised on purpose by dsfem's API, or an OSError); ``main`` turns it into one line
``dsfem: error: <message>`` on stderr and exit code 2, with no traceback. Anything else is a
bug: one line ``dsfem: internal error: ...`` with a hint to report it, exit code 1. Ctrl-C
exits with 130 (a simulation first writes what it computed).
Validate everything before writing anything: ``check_output_dir`` early, ``make_output_dir``
just before writing. Building the parser imports only numba-free modules (dsfem.model.config and
the option tables of dsfem.model.options); each runner imports its analysis when it runs, so
``dsfem --version`` and ``dsfem CMD --help`` never load numba, scipy, matplotlib or dask. The CLI
only parses: the checks of ranges, grids and times are the analyses' own (options.check_grid,
options.check_times), whose RangeError becomes the ``--option`` message here.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dsfem import __version__
from dsfem.errors import CLIError, InputError, Interrupted  # noqa: F401  (CLIError: public here)
from dsfem.model.config import LATERAL_MODELS, MAX_RPM
from dsfem.model.options import (ALL_CONTROLLERS, FRICTION_LAWS, START_MODES, TRANSIENT_CASES,
                                 RangeError, check_grid, check_times)

__all__ = ["main", "build_parser", "command", "COMMANDS", "CLIError", "parse_range",
           "parse_number", "parse_list", "load_model", "check_output_dir", "make_output_dir"]

EXIT_USAGE = 2  # bad input: same code as argparse's own usage errors
EXIT_INTERNAL = 1  # a bug: short message and a hint to report it
EXIT_INTERRUPTED = 130  # Ctrl-C (128 + SIGINT), as a shell reports it


# ----------------------------------------------------------------------------- registry


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int | None]


COMMANDS: dict[str, Command] = {}


def command(name: str, help: str, add_arguments: Callable[[argparse.ArgumentParser], None]):
    """Decorator registering ``run(args) -> int | None`` as subcommand ``name``."""

    def register(run):
        if name in COMMANDS:
            raise RuntimeError(f"dsfem subcommand {name!r} is registered twice")
        COMMANDS[name] = Command(name, help, add_arguments, run)
        return run

    return register


# ----------------------------------------------------------------------------- shared parsing


def _fmt(x: float) -> str:
    return f"{x:g}"


def _finite(part: str, what: str, name: str, text: str) -> float:
    try:
        value = float(part)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise CLIError(f"{name} {text}: {what} must be a finite number")
    return value


def parse_number(text: str, name: str, minimum: float = 0.0, maximum: float = math.inf,
                 positive: bool = False, unit: str = "") -> float:
    """One finite number >= ``minimum`` (> 0 with ``positive``) and < ``maximum``; errors read
    ``--rpm -5: must be >= 0`` or ``--duration -1: must be > 0 s``."""
    value = _finite(text.strip(), "value", name, text)
    unit = f" {unit}" if unit else ""
    if positive and not value > 0:
        raise CLIError(f"{name} {text}: must be > 0{unit}")
    if value < minimum:
        raise CLIError(f"{name} {text}: must be >= {_fmt(minimum)}{unit}")
    if value >= maximum:
        raise CLIError(f"{name} {text}: must be < {_fmt(maximum)}{unit}")
    return value


def parse_rpm(text: str, name: str = "--rpm") -> float:
    return parse_number(text, name, maximum=MAX_RPM)


def parse_range(text: str, name: str, minimum: float = 0.0,
                maximum: float = math.inf) -> np.ndarray:
    """``A:B:N`` -> N values from A to B inclusive (``np.linspace``), or ``A`` -> [A].

    Errors are one line naming the option, e.g. ``--rpm 200:0:5: A must not exceed B``.
    A range starting with '-' must be attached to its option (``--wob=-5:10:3``), or argparse
    takes it for an option.
    """
    parts = [p.strip() for p in text.split(":")]
    if len(parts) == 1:
        values = np.array([_finite(parts[0], "value", name, text)])
    elif len(parts) == 3:
        start = _finite(parts[0], "A", name, text)
        stop = _finite(parts[1], "B", name, text)
        try:
            count = int(parts[2])
        except ValueError:
            count = 0
        if count < 1:
            raise CLIError(f"{name} {text}: N must be an integer >= 1")
        if start > stop:
            raise CLIError(f"{name} {text}: A must not exceed B")
        values = np.linspace(start, stop, count)
    else:
        raise CLIError(f"{name} {text}: expected A:B:N (N values from A to B) or a single value A")
    if values.min() < minimum:
        raise CLIError(f"{name} {text}: values must be >= {_fmt(minimum)}")
    if values.max() >= maximum:
        raise CLIError(f"{name} {text}: values must be < {_fmt(maximum)}")
    return values


def parse_rpm_range(text: str, name: str = "--rpm") -> np.ndarray:
    return parse_range(text, name, maximum=MAX_RPM)


def parse_list(text: str, name: str, minimum: float = 0.0, strict: bool = True) -> tuple[float, ...]:
    """Comma-separated finite numbers, each > ``minimum`` (``strict``) or >= it."""
    parts = [p.strip() for p in text.split(",")]
    values = []
    for p in parts:
        try:
            v = float(p)
        except ValueError:
            v = math.nan
        if not math.isfinite(v) or (v <= minimum if strict else v < minimum):
            raise CLIError(f"{name} {text}: each value must be a number {'>' if strict else '>='} "
                           f"{_fmt(minimum)} (comma-separated, e.g. 1,3)")
        values.append(v)
    return tuple(values)


def check_count(value: int, name: str = "--count") -> int:
    if value < 1:
        raise CLIError(f"{name} {value}: must be an integer >= 1")
    return value


def parse_times(duration: str, window: str | None = None, *, dt_out: float | None = None,
                window_within_duration: bool = False) -> tuple[float, float | None]:
    """--duration and --window (texts; window optional) in seconds, checked by the analyses'
    options.check_times against the output step ``dt_out``; its RangeError becomes one line
    naming the option, e.g. ``--duration 0: must be > 0 s``."""
    options = {"duration": ("--duration", duration), "window_s": ("--window", window)}
    values = [None if text is None else _finite(text.strip(), "value", flag, text)
              for flag, text in options.values()]
    try:
        seconds, window_s, _ = check_times(*values, dt_out,
                                           window_within_duration=window_within_duration)
    except RangeError as err:
        flag, text = options[err.field]
        if err.rule == "at least":  # the output step: not an option of the CLI
            rule = f"must be at least {err.bound:g} s (one output step of the time series)"
        elif err.rule == "at most":
            rule = f"must not exceed --duration {duration}"
        else:
            rule = "must be > 0 s"
        raise CLIError(f"{flag} {text}: {rule}") from None
    return seconds, window_s


def add_config_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", metavar="CONFIG", help="TOML model configuration (see examples/)")


#: models above this many DOF are announced before they are built (BUILD_SECONDS_PER_DOF:
#: measured 5.2 us per DOF at 200 000 elements on the project's 2-core machine)
LARGE_MODEL_DOF = 100_000
BUILD_SECONDS_PER_DOF = 5.2e-6


def add_lateral_argument(parser: argparse.ArgumentParser) -> None:
    """--lateral full|held|none (default: the config's [dynamics] lateral, else full)."""
    from dsfem.model.config import LATERAL_MODES

    parser.add_argument("--lateral", choices=tuple(LATERAL_MODES), default=None,
                        help="the lateral DOFs: " + "; ".join(f"{k}: {v}" for k, v in
                                                             LATERAL_MODES.items())
                        + ' (default: the config\'s [dynamics] lateral, else "full")')


def with_lateral(config, lateral: str | None, option: str = "--lateral"):
    """The config with [dynamics] lateral = ``lateral`` (None: unchanged); a held model without
    a wall is refused in one line naming the option."""
    import dataclasses

    from dsfem.errors import ConfigError
    from dsfem.model.config import check_held

    if lateral is None or lateral == config.dynamics.lateral:
        return config
    if lateral == "held":
        try:
            check_held(config.wellbore, config.sections, f"{option} held")
        except ConfigError as err:
            raise CLIError(str(err)) from None
    return dataclasses.replace(config, dynamics=dataclasses.replace(config.dynamics,
                                                                    lateral=lateral))


def load_model(path: str, *, outputs: int | None = None, what: str = "", instead: str = "",
               per_dof: float = 0.0, lateral: str | None = None, full_in_well: bool = False):
    """Validated Model from a config file; unreadable/invalid files raise ConfigError. Before
    the model is built (seconds to minutes for a large mesh) its memory is estimated from the
    config and refused in one line if it cannot fit: the model with ``per_dof`` bytes per DOF
    of work, and a time history of ``outputs`` rows of every state (``what`` names the run,
    ``instead`` what to do). ``lateral``: a --lateral option (None: the config's [dynamics]
    lateral). A real well (survey or hole intervals) is refused unless the lateral model can
    follow the path: "held" (the lateral DOFs held at the string's static state in the hole), or
    "full" where the command passes ``full_in_well`` (the full lateral model along the path,
    dsfem.model.curved: `dsfem simulate`); ``dsfem well`` and ``dsfem torque-drag`` follow the
    path too."""
    from dsfem.model.config import load_config
    from dsfem.model.drillstring import (Model, check_history_memory, check_model_memory,
                                         estimated_dof)

    config = with_lateral(load_config(path), lateral)
    wb = config.wellbore
    real_well = bool(wb.stations or wb.intervals)
    if real_well and config.dynamics.lateral == "full" and full_in_well:
        if not (wb.stations and wb.intervals):
            raise CLIError(f"{path}: the full lateral model in a real well needs both the survey "
                           "(wellbore.stations or survey) and the hole ([[wellbore.intervals]])")
    elif real_well and config.dynamics.lateral != "held":
        raise CLIError(f"{path}: has a survey or [[wellbore.intervals]]: `dsfem well` and "
                       "`dsfem torque-drag` use them, `simulate` and `converge` with "
                       "--lateral held, and `simulate` with --lateral full; this command's "
                       "lateral model is a straight hole "
                       "(wellbore.inclination_deg, the sections' hole_diameter)")
    if outputs is not None:
        check_history_memory(outputs, 2 * estimated_dof(config), what, instead)
    check_model_memory(config, per_dof, instead=instead or "use fewer elements")
    n = estimated_dof(config)
    if n > LARGE_MODEL_DOF:  # seconds to minutes before any other output: say so at once
        print(f"dsfem: {n - 6} DOF: building the model takes about "
              f"{max(1.0, n * BUILD_SECONDS_PER_DOF):.0f} s", file=sys.stderr, flush=True)
    return Model(config)


def check_output_dir(path: str, name: str = "--out") -> Path:
    """Fail early (before any computation) if ``path`` cannot become a writable directory: it
    exists and is not a directory, or it (or, if missing, its nearest existing parent) does
    not accept new entries. Probed by creating and removing a temporary directory, so nothing
    is left behind and permissions are not guessed."""
    import tempfile

    out = Path(path)
    if out.exists() and not out.is_dir():
        raise CLIError(f"{name} {path}: exists and is not a directory")
    parent = out
    while not parent.exists():
        if parent.parent == parent:
            break
        parent = parent.parent
    if not parent.is_dir():
        raise CLIError(f"{name} {path}: {parent} is not a directory")
    try:
        tempfile.TemporaryDirectory(dir=parent, prefix=".dsfem-probe-").cleanup()
    except OSError as err:
        raise CLIError(f"{name} {path}: cannot write there ({err.strerror or err})") from None
    return out


def make_output_dir(out: Path, name: str = "--out") -> Path:
    """Create the output directory; call only once every input has been validated."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise CLIError(f"{name} {out}: cannot create directory ({err.strerror or err})") from err
    return out


# ----------------------------------------------------------------------------- modes


def _modes_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--rpm", metavar="R", help="table speed, rev/min (default: the config's top.rpm)")
    parser.add_argument("--count", type=int, default=12, metavar="N",
                        help="number of modes, lowest first (default: 12)")
    parser.add_argument("--json", action="store_true",
                        help='print one JSON object {"dof", "rpm", "modes": [...]} instead of a table')


@command("modes", "natural frequencies and mode labels (family, whirl)", _modes_arguments)
def run_modes(args: argparse.Namespace) -> int:
    rpm = None if args.rpm is None else parse_rpm(args.rpm)
    count = check_count(args.count)
    from dsfem.analysis.modes import SPARSE_MODES_BYTES_PER_DOF, modes

    model = load_model(args.config, per_dof=SPARSE_MODES_BYTES_PER_DOF,
                       instead="use fewer elements")

    result = modes(model, rpm=rpm, count=count)
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(f"{model!r}, {result.rpm:g} rpm")
        print(result.table())
    return 0


# ----------------------------------------------------------------------------- campbell


def _campbell_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--rpm", required=True, metavar="A:B:N",
                        help="speeds, rev/min: N values from A to B inclusive (or one value A)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="output directory for campbell.csv, campbell.png, critical_speeds.csv "
                             "and campbell.json (created if missing)")
    parser.add_argument("--count", type=int, default=None, metavar="N",
                        help="keep only the N lowest modes (default: every mode in the window)")
    parser.add_argument("--orders", default="1", metavar="LIST",
                        help="excitation orders drawn as f = order·rpm/60, e.g. 1,3 (default: 1)")
    parser.add_argument("--fmax", default=None, metavar="HZ",
                        help="top of the frequency window (default: the highest order at the top "
                             "speed + 10 %%)")
    parser.add_argument("--json", action="store_true",
                        help='print {"rpm", "orders", "fmax_hz", "modes", "critical_speeds"} as JSON')


@command("campbell", "Campbell diagram and critical speeds over a speed range (CSV + PNG + JSON)",
         _campbell_arguments)
def run_campbell(args: argparse.Namespace) -> int:
    rpm = parse_rpm_range(args.rpm)
    count = None if args.count is None else check_count(args.count)
    orders = parse_list(args.orders, "--orders")
    fmax = None if args.fmax is None else parse_number(args.fmax, "--fmax", positive=True, unit="Hz")
    if args.out is None and not args.json:
        raise CLIError("give --out DIR (files) or --json (stdout), or both")
    out = None if args.out is None else check_output_dir(args.out)
    model = load_model(args.config)
    from dsfem.analysis.modes import campbell

    result = campbell(model, rpm, count=count, orders=orders, fmax_hz=fmax)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
    if out is not None:
        make_output_dir(out)
        for p in _result_files(result.write(out)):
            print(p, file=sys.stderr if args.json else sys.stdout)
    return 0


# ----------------------------------------------------------------------------- integrator

#: --integrator name -> Dynamics.run method (the registry's names, and the alias "implicit")
INTEGRATORS = {name: name for name in ("implicit", "generalized_alpha", "exponential", "dopri5",
                                       "dop853", "scipy")}


def add_integrator_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--integrator", choices=tuple(INTEGRATORS), default="implicit",
                        help="implicit (default): generalized_alpha on the full model, on a "
                             "reduced one exponential or, where that does not apply, dop853; "
                             "generalized_alpha: generalized-alpha with banded Newton (full "
                             "models only); "
                             "exponential: the reduced stick-slip model's exponential "
                             "integrator; dopri5: the explicit Dormand-Prince reference; dop853: "
                             "its 8th-order sibling in numba; scipy: solve_ivp DOP853")


def integrator_method(args: argparse.Namespace) -> str:
    return INTEGRATORS[args.integrator]


def add_start_argument(parser: argparse.ArgumentParser, help: str) -> None:
    parser.add_argument("--start", choices=tuple(START_MODES), default="rest", help=help)


# ----------------------------------------------------------------------------- transient


def _transient_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--case", required=True, choices=TRANSIENT_CASES,
                        help="lateral excitation at node 10 (the paper's §4.1-4.2)")
    parser.add_argument("--modes", nargs="+", default=["5", "8"], metavar="N",
                        help="retained complex modes of each reduced model (default: 5 8), or "
                             "'auto': the fewest whose RMS error at node 3 is within --tolerance")
    _reduction_arguments(parser)
    parser.add_argument("--duration", default="10", metavar="S", help="simulated time, s (default 10)")
    parser.add_argument("--amplitude", default=None, metavar="X",
                        help="force (N) for initial-displacement/constant-force, velocity (m/s) for "
                             "initial-velocity (defaults: 100 N, 0.1 m/s)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    add_integrator_argument(parser)


def _reduction_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--tolerance", default="0.02", metavar="X",
                        help="with --modes auto: the largest relative error accepted "
                             "(default 0.02)")
    parser.add_argument("--no-static-correction", action="store_true",
                        help="reduced models without the residual static modes (the plain modal "
                             "truncation)")


def parse_modes(values, allow_many: bool):
    """'auto' or mode counts >= 1 from --modes."""
    values = [values] if isinstance(values, (str, int)) else list(values)
    if any(str(v) == "auto" for v in values):
        if len(values) != 1:
            raise CLIError("--modes auto: give it alone, not with counts")
        return "auto"
    counts = []
    for v in values:
        try:
            counts.append(check_count(int(v), "--modes"))
        except ValueError:
            raise CLIError(f"--modes {v}: must be an integer >= 1 or 'auto'") from None
    if not allow_many and len(counts) != 1:
        raise CLIError("--modes: one count")
    return counts if allow_many else counts[0]


def parse_tolerance(text) -> float:
    return parse_number(text, "--tolerance", positive=True)


@command("transient", "transient response to lateral excitation, full vs reduced (Figs 3-11)",
         _transient_arguments)
def run_transient_command(args: argparse.Namespace) -> int:
    from dsfem.analysis.transient import DT_OUT

    duration, _ = parse_times(args.duration, dt_out=DT_OUT)
    modes = parse_modes(args.modes, allow_many=True)
    tolerance = parse_tolerance(args.tolerance)
    amplitude = None if args.amplitude is None else parse_number(args.amplitude, "--amplitude")
    out = check_output_dir(args.out)
    model = load_model(args.config, outputs=int(round(duration / DT_OUT)) + 1,
                       what=f"transient --duration {args.duration}",
                       instead="ask for a shorter --duration, or use fewer elements")
    _check_reducible(model, "transient",
                     "the transient compares reduced models against the full one, so it "
                     "needs a config without them (use simulate for the full model)")
    from dsfem.analysis.transient import run_transient
    from dsfem.io.results import run_progress

    _say_large(model, "transient", duration)
    result = run_transient(model, args.case, modes=modes, duration=duration, amplitude=amplitude,
                           method=integrator_method(args),
                           static_correction=not args.no_static_correction, tolerance=tolerance,
                           on_interrupt="stop", progress=run_progress("dsfem transient (full)"))
    stopped = result.summary()["solver_status"] == "interrupted"
    make_output_dir(out)
    paths = result.write(out, figures=not stopped)
    print(json.dumps(result.summary(), indent=2))
    if stopped:
        sys.stderr.write("\n" if sys.stderr.isatty() else "")
        print(f"dsfem: interrupted (the full model reached t = "
              f"{result.summary()['t_reached_s']:.3g} s of {duration:g} s); the computed part "
              f"is in {out}/ (timeseries.csv, summary.json with solver_status = "
              "\"interrupted\"; no figures)", file=sys.stderr)
        return EXIT_INTERRUPTED
    for p in _result_files(paths):
        print(p, file=sys.stderr)
    return 0


# ----------------------------------------------------------------------------- simulate


def _simulate_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--duration", default="60", metavar="S", help="simulated time, s (default 60)")
    parser.add_argument("--model", choices=("full", "reduced"), default="full",
                        help="full order, or reduced to --modes torsional+axial modes (default full)")
    parser.add_argument("--modes", default="12", metavar="N",
                        help="retained modes of the reduced model (default 12), or 'auto': the "
                             "fewest whose stick-slip metrics are within --tolerance of the full "
                             "model's on a check run of min(duration, 40 s), metrics over its "
                             "last min(window, half of it) (implies --model reduced)")
    _reduction_arguments(parser)
    parser.add_argument("--window", default="20", metavar="S",
                        help="metrics over the last S seconds (default 20)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="write figures, timeseries.csv and summary.json here")
    parser.add_argument("--json", action="store_true", help="print summary.json to stdout")
    add_start_argument(parser, "; ".join(f"{k}: {v}" for k, v in START_MODES.items())
                       + " (default rest)")
    parser.add_argument("--no-lateral", action="store_true",
                        help="hold the lateral DOFs (full model only): exact for stick-slip, whose "
                             "lateral motion is identically zero, and about 2x faster")
    add_lateral_argument(parser)
    add_integrator_argument(parser)


def _sweep_interrupted(where: str) -> int:
    """Ctrl-C in a sweep or a recommendation: say where the finished points are kept (the
    engine's records, which the same command resumes from) and return the exit code 130."""
    print(f"dsfem: interrupted; finished points are kept in {where}, run the same command again "
          "to resume", file=sys.stderr)
    return EXIT_INTERRUPTED


def _lateral_option(args) -> str | None:
    """--lateral, with --no-lateral as "none" (both given: refused unless they agree)."""
    lateral = getattr(args, "lateral", None)
    if getattr(args, "no_lateral", False):
        if lateral not in (None, "none"):
            raise CLIError(f"--no-lateral: not with --lateral {lateral} (--no-lateral is "
                           "--lateral none)")
        return "none"
    return lateral


def _simulate(model, out: Path | None, *, duration: float, window: float, modes, start: str,
              tolerance: float, static_correction: bool, method: str):
    """Run (and with ``out`` write) one stick-slip simulation; ``modes``: None (full model), a
    count, or "auto" (select_modes on a check run). Ctrl-C: writes the computed part, prints
    the message and raises Interrupted."""
    from dsfem.analysis.stickslip import select_modes, simulate
    from dsfem.io.results import run_progress

    selection = None
    if modes == "auto":
        check = min(duration, 40.0)  # start-up ringing is over by ~15 s (tests/test_stickslip.py)
        try:
            selection = select_modes(model, tolerance=tolerance, check_s=check,
                                     window_s=min(window, check / 2), start=start,
                                     static_correction=static_correction)
        except ValueError as exc:
            raise CLIError(str(exc)) from None
        modes = selection["modes"]
    _say_large(model, "simulate", duration)
    result = simulate(model, duration=duration, modes=modes, window_s=window,
                      progress=run_progress(
                          f"stick-slip ({'full' if modes is None else 'reduced'})"),
                      start=start, on_interrupt="stop", method=method,
                      static_correction=static_correction)
    result.reduction = selection
    stopped = result.response.message == "interrupted"
    if out is not None:
        make_output_dir(out)
        result.write(out, figures=not stopped)
    if stopped:
        _say_interrupted(result, duration, out)
        raise Interrupted(result)
    return result


def _result_files(paths):
    """The files a result wrote, without the folder's manifest (bookkeeping, not a result)."""
    return [p for p in paths if Path(p).name != "manifest.json"]


def _say_large(model, command: str, duration: float) -> None:
    """Before a large model's run: what comes, so that minutes of set-up are not silent (its
    run time is predicted from the rate of the integration's first second, run_progress)."""
    n = model.n_dof
    if n > LARGE_MODEL_DOF:
        print(f"dsfem {command}: {n} DOF over {duration:g} s: the static state, then the "
              "integration, whose time is predicted a second after it starts",
              file=sys.stderr, flush=True)


def _check_reducible(model, option: str, instead: str) -> None:
    """Refuse (one line naming the option) a reduced model of a config it cannot represent."""
    from dsfem.dynamics.system import needs_borehole

    if needs_borehole(model.config):
        raise CLIError(f"{option}: the reduced models carry no wall contact, inclined-hole "
                       f"gravity or mass imbalance ({model.config.source or 'the config'} has a "
                       f"borehole); {instead}")
    if model.has_top_drive:
        raise CLIError(f'{option}: a reduced model needs the top twist held (top.model = '
                       f'"constant_speed"; {model.config.source or "the config"} has a top '
                       f"drive); {instead}")


def _say_interrupted(result, duration: float, out: Path | None) -> None:
    sys.stderr.write("\n" if sys.stderr.isatty() else "")
    reached = result.response.stats["t_reached"]
    print(f"dsfem: interrupted at t = {reached:.3g} s of {duration:g} s"
          + (f"; the computed part is in {out}/ (timeseries.csv, summary.json with "
             "solver_status = \"interrupted\"; no figures)"
             if out is not None else ""), file=sys.stderr)


@command("simulate", "self-excited stick-slip at the bit (Figs 12-16) and its metrics",
         _simulate_arguments)
def run_simulate(args: argparse.Namespace) -> int:
    from dsfem.analysis.stickslip import DT_OUT

    out = None if args.out is None else check_output_dir(args.out)
    duration, window = parse_times(args.duration, args.window, dt_out=DT_OUT)
    modes = parse_modes(args.modes, allow_many=False)
    if modes != "auto" and args.model != "reduced":
        modes = None
    tolerance = parse_tolerance(args.tolerance)
    if args.no_lateral and modes is not None:
        raise CLIError("--no-lateral: only with --model full (the reduced model keeps "
                       "torsional and axial modes already)")
    lateral = _lateral_option(args)
    model = load_model(args.config, outputs=int(round(duration / DT_OUT)) + 1,
                       what=f"simulate --duration {args.duration}",
                       instead="simulate a shorter --duration (the metrics need only the last "
                               "--window), or use fewer elements", lateral=lateral,
                       full_in_well=True)
    if model.curve is not None and args.no_lateral:
        raise CLIError("--no-lateral: not in a curved well (the string lies on the wall); use "
                       "--lateral full")
    if modes is not None and model.held:
        raise CLIError("--lateral held: only with --model full (the reduced models carry no wall)")
    if modes is not None:
        _check_reducible(model, "--model reduced", "use --model full")
    if args.no_lateral or model.config.dynamics.lateral == "none":
        from dsfem.model.drillstring import Model

        model = Model(model.config, lateral=False)
    try:
        result = _simulate(model, out, duration=duration, window=window, modes=modes,
                           start=args.start, tolerance=tolerance,
                           static_correction=not args.no_static_correction,
                           method=integrator_method(args))
    except Interrupted as stop:
        if args.json:
            print(json.dumps(stop.result.summary(), indent=2))
        return EXIT_INTERRUPTED
    from dsfem.analysis.stickslip import summary_text

    summary = result.summary()
    print(json.dumps(summary, indent=2) if args.json else summary_text(summary))
    if result.response.status != 0:
        print(f"dsfem: warning: {result.response.message}; metrics cover the computed part",
              file=sys.stderr)
        return 1
    return 0


# ----------------------------------------------------------------------------- stability


def _stability_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--wob", default=None, metavar="A:B:N",
                        help="weights on bit, N (required, except with a [bit.rock] bit fed at a rate)")
    parser.add_argument("--rpm", required=True, metavar="A:B:N", help="table speeds, rev/min")
    parser.add_argument("--out", default=None, metavar="DIR", help="write stability.csv and .png")
    _controller_argument(parser)
    _regenerative_stability_arguments(parser)


def _controller_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--controller", choices=ALL_CONTROLLERS, default=None,
                        help="turn the string with this top-drive controller (gains tuned, "
                             "see dsfem.laws.control) instead of the config's top (default: the config's)")


def _grid(args) -> tuple[np.ndarray, np.ndarray]:
    """--wob and --rpm ranges, checked by the analyses' options.check_grid."""
    texts = {"wob": ("--wob", args.wob), "rpm": ("--rpm", args.rpm)}
    wob, rpm = (parse_range(text, flag, minimum=-math.inf) for flag, text in texts.values())
    try:
        return check_grid(wob, rpm)
    except RangeError as err:
        flag, text = texts[err.field]
        raise CLIError(f"{flag} {text}: {str(err).partition(': ')[2]}") from None


def _controller_of(config) -> str:
    return config.top.controller.type if config.top.model == "drive" else "constant_speed"


@command("stability", "linear stability map of steady drilling over WOB x rpm (table or top drive)",
         _stability_arguments)
def run_stability(args: argparse.Namespace) -> int:
    from dsfem.model.config import load_config

    if load_config(args.config).bit.rock is not None:
        return _run_regenerative_stability(args)
    if args.rop is not None:
        raise CLIError("--rop: only for a [bit.rock] config (the regenerative bit); map this law over --wob")
    if args.wob is None:
        raise CLIError("--wob: required (weights on bit, N, as A:B:N)")
    wob, rpm = _grid(args)
    out = None if args.out is None else check_output_dir(args.out)
    model = load_model(args.config)
    from dsfem.analysis.stability import stability_map

    if args.controller is not None:
        from dsfem.laws.control import with_controller
        from dsfem.model.drillstring import Model

        model = Model(with_controller(model.config, args.controller))
    result = stability_map(model, wob, rpm)
    if result.buckled.all():  # nothing to map: refuse as simulate does
        from dsfem.model.drillstring import Model

        Model(model.config.with_bit(wob=float(wob[0]))).check_buckling()
    n_buckled = int(result.buckled.sum())
    n_unstable = int((~result.stable).sum()) - n_buckled
    if model.has_top_drive:
        from dsfem.laws.control import tune

        print(tune(model).describe())
    print(f"{model!r}: {result.growth_rate.size} points, {n_unstable} unstable "
          f"(steady drilling self-excites), "
          f"{result.growth_rate.size - n_unstable - n_buckled} stable"
          + (f", {n_buckled} buckled (W0 >= {result.buckling_wob / 1e3:.1f} kN, outside the model)"
             if n_buckled else ""))
    if out is not None:
        make_output_dir(out)
        for p in _result_files(result.write(out)):
            print(p)
    return 0


# stability of the regenerative bit ([bit.rock]): the delay system (dsfem.analysis.delay_stability)


def _regenerative_stability_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--rop", default=None, metavar="A:B:N",
                        help="[bit.rock] with bit.axial = fixed or top.feed = rate: rates of "
                             "penetration, m/h (with top.feed = weight: --wob instead)")
    parser.add_argument("--nodes", default=None, metavar="N",
                        help="[bit.rock]: Chebyshev intervals over the delay (default 16)")
    parser.add_argument("--f-max", default=None, metavar="HZ",
                        help="[bit.rock]: keep the string's modes up to this frequency, the rest "
                             "as static compliance (default 25)")


def _run_regenerative_stability(args: argparse.Namespace) -> int:
    from dsfem.analysis import delay_stability as ds
    from dsfem.model.config import load_config

    config = load_config(args.config)
    by_weight = config.top.feed == "weight"
    if by_weight and args.rop is not None:
        raise CLIError('--rop: not with top.feed = "weight" (map over --wob, N)')
    if not by_weight and args.wob is not None:
        raise CLIError('--wob: only with top.feed = "weight"; this [bit.rock] bit is fed at a '
                       "rate: map over --rop (m/h)")
    flag, text = ("--wob", args.wob) if by_weight else ("--rop", args.rop)
    if text is None:
        raise CLIError(f"{flag}: required for this [bit.rock] config "
                       f"({'weights on bit, N' if by_weight else 'rates of penetration, m/h'}, as A:B:N)")
    values = parse_range(text, flag, minimum=0.0)
    if not by_weight and np.any(values <= 0):
        raise CLIError(f"--rop {text}: values must be > 0 m/h")
    rpm = parse_range(args.rpm, "--rpm", minimum=-math.inf)
    if np.any(rpm <= 0) or np.any(rpm >= MAX_RPM):
        raise CLIError(f"--rpm {args.rpm}: values must be > 0 and < {MAX_RPM:g} rev/min")
    nodes = ds.DEFAULT_NODES if args.nodes is None else parse_number(args.nodes, "--nodes", minimum=2)
    if nodes != int(nodes):
        raise CLIError(f"--nodes {args.nodes}: must be an integer >= 2")
    f_max = ds.DEFAULT_F_MAX_HZ if args.f_max is None else parse_number(args.f_max, "--f-max", positive=True, unit="Hz")
    out = None if args.out is None else check_output_dir(args.out)
    from dsfem.model.drillstring import Model

    if args.controller is not None:
        from dsfem.laws.control import with_controller

        config = with_controller(config, args.controller)
    model = Model(config, lateral=False)  # lateral motion does not enter at linear order
    kw = {"wob": values} if by_weight else {"rop_m_per_h": values}
    result = ds.delay_stability_map(model, rpm, nodes=int(nodes), f_max_hz=f_max, **kw)
    s = result.summary()
    print(f"{model!r}, regenerative bit ({s['case']}): {s['points']} points, {s['unstable_points']} "
          f"unstable, {s['stable_points']} stable"
          + (f", {s['no_cutting_points']} not cutting (W0 <= sigma a l)" if s["no_cutting_points"] else "")
          + f"; {s['modes']} modes up to {f_max:g} Hz, {int(nodes)} Chebyshev intervals")
    if out is not None:
        make_output_dir(out)
        for p in result.write(out):
            print(p)
    return 0


# ----------------------------------------------------------------------------- sweep, recommend


def _sweep_common_arguments(parser: argparse.ArgumentParser, wob: str | None, rpm: str | None) -> None:
    add_config_argument(parser)
    # --wob: required, except for a [bit.rock] bit fed at a rate (--rop); its default applies in
    # the command (_sweep_wob), so that a rate-fed [bit.rock] config can refuse it
    parser.add_argument("--wob", metavar="A:B:N", default=None, help="weights on bit W0, N"
                        + (" (required, except with a [bit.rock] bit fed at a rate: --rop)"
                           if wob is None else f" (default {wob})")
                        + "; not with an off-bottom bit in a curved well (--lateral held): "
                          "--rpm alone")
    parser.set_defaults(wob_default=wob)
    _rock_sweep_arguments(parser)
    kw = {"required": True} if rpm is None else {"default": rpm}
    parser.add_argument("--rpm", metavar="A:B:N", help="rotary speeds, rev/min"
                        + ("" if rpm is None else f" (default {rpm})"), **kw)
    parser.add_argument("--duration", default="60", metavar="S",
                        help="simulated time per point, s (default 60)")
    parser.add_argument("--window", default="20", metavar="S",
                        help="metrics over the last S seconds of each point (default 20)")
    parser.add_argument("--start", choices=tuple(START_MODES), default=None,
                        help="start of each simulation (see simulate; default rest, and "
                             "standstill for the rpm sweep of an off-bottom string in a curved "
                             "well with the held-lateral model: the field's start-up)")
    add_lateral_argument(parser)
    parser.add_argument("--ssi-max", default="0.5", metavar="X",
                        help="SSI below which a point without sticking counts as free of stick-slip (default 0.5)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="Dask scheduler address (tcp://host:port) of a running cluster; "
                             "default: a LocalCluster on this machine; 'serial': no Dask")
    parser.add_argument("--workers", type=int, default=2, metavar="N",
                        help="workers of the LocalCluster (default 2)")


# --- sweep and recommend with the regenerative bit ([bit.rock]: dsfem.analysis.rock_severity) ---


def _rock_sweep_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--rop", default=None, metavar="A:B:N",
                        help="[bit.rock] with bit.axial = fixed or top.feed = rate: rates of "
                             "penetration, m/h (with top.feed = weight: --wob instead)")


def _compare_law_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--compare-law", default=None, choices=tuple(FRICTION_LAWS),
                        help="[bit.rock]: also sweep the same points (same speed and WOB) with "
                             "this velocity-weakening law, in OUT/compare_LAW/, and draw both "
                             "maps side by side (law_comparison.png)")


def _rock_grid(args, config) -> tuple[np.ndarray, np.ndarray]:
    """The [bit.rock] sweep's grid: --rop (m/h) for a bit fed at a rate, --wob (N) under a
    constant hook load, and --rpm; one-line errors naming the option."""
    from dsfem.analysis.rock_severity import check_rock_grid, rock_axis

    by_weight = rock_axis(config) == "wob_n"
    if by_weight and args.rop is not None:
        raise CLIError('--rop: not with top.feed = "weight" (map over --wob, N)')
    if not by_weight and args.wob is not None:
        raise CLIError('--wob: only with top.feed = "weight"; this [bit.rock] bit is fed at a '
                       "rate: map over --rop (m/h)")
    flag, text = ("--wob", args.wob or args.wob_default) if by_weight else ("--rop", args.rop)
    if text is None:
        raise CLIError(f"{flag}: required for this [bit.rock] config "
                       f"({'weights on bit, N' if by_weight else 'rates of penetration, m/h'}, as A:B:N)")
    values = parse_range(text, flag, minimum=-math.inf)
    rpm = parse_range(args.rpm, "--rpm", minimum=-math.inf)
    try:
        return check_rock_grid(config, values, rpm)
    except RangeError as err:
        shown = {"rpm": ("--rpm", args.rpm)}.get(err.field, (flag, text))
        raise CLIError(f"{shown[0]} {shown[1]}: {str(err).partition(': ')[2]}") from None


def _run_rock_sweep(args: argparse.Namespace, config) -> int:
    from dsfem.analysis.rock_severity import rock_sweep

    values, rpm = _rock_grid(args, config)
    settings, ssi_max = _sweep_settings(args)
    out = check_output_dir(args.out)
    controller = args.controller or _controller_of(config)
    try:
        res = rock_sweep(config, values, rpm, controller, out, settings,
                         compare_law=args.compare_law, scheduler=args.scheduler,
                         n_workers=args.workers, progress=sweep_progress(f"sweep ({controller})"),
                         retry_failed=args.retry_failed, ssi_max=ssi_max, notice=_notice,
                         compare_progress=sweep_progress(f"sweep ({controller}, {args.compare_law} law)"))
    except KeyboardInterrupt:
        return _sweep_interrupted(f"{out}/points/ (and compare_*/points/)")
    s = res.summary()
    print(f"{controller}, regenerative bit over {res.axis} x rpm: {s['points']} points "
          f"({res.computed} computed, {res.skipped} already done, {res.failed} failed) in "
          f"{res.wall_time_s:.1f} s")
    print(f"stick-slip at {s['stick_slip_points']}, bit bounce at {s['bounce_points']}, free of "
          f"both at {s['free_points']}; linearly unstable (delay system) at "
          f"{s['linearly_unstable_points']}")
    failed = res.failed
    if res.compare is not None:
        c = res.compare
        failed += c.failed
        print(f"{c.law} law at the same points: stick-slip at {int(np.nansum(c.stick_fraction > 0))}, "
              f"free at {int(c.free.sum())}, {c.failed} failed")
    names = ["severity.csv", "ssi_map.png", "delay_stability.csv", "summary.json"]
    names += ["law_comparison.png", f"compare_{res.compare.law}/severity.csv"] if res.compare else []
    for name in names:
        print(out / name)
    return 1 if failed else 0


def _refuse_rock_options(args: argparse.Namespace) -> None:
    """--rop and --compare-law are for a [bit.rock] config: one-line errors otherwise."""
    if args.rop is not None:
        raise CLIError("--rop: only for a [bit.rock] config (the regenerative bit); map this law over --wob")
    if getattr(args, "compare_law", None) is not None:
        raise CLIError("--compare-law: only for a [bit.rock] config (the regenerative bit beside "
                       "a velocity-weakening law)")


def _run_rock_recommend(args: argparse.Namespace, config, controllers, progress) -> int:
    from dsfem.analysis.rock_severity import rock_recommend

    values, rpm = _rock_grid(args, config)
    settings, ssi_max = _sweep_settings(args)
    out = check_output_dir(args.out)
    try:
        rec = rock_recommend(config, controllers, values, rpm, out, settings, ssi_max=ssi_max,
                             scheduler=args.scheduler, n_workers=args.workers, progress=progress,
                             notice=_notice)
    except KeyboardInterrupt:
        return _sweep_interrupted(f"{out}/")
    d = rec.to_dict()
    axis, unit = d["axis"], d["axis_unit"]
    print(f"criterion: {d['criterion']['free']}; recommended: {d['criterion']['recommended']}")
    for name, c in d["controllers"].items():
        b = c["recommended"]
        best = (f"recommended {axis} = {b[axis]:.4g} {unit} at {b['rpm']:.0f} rpm (steady ROP "
                f"{b['steady_rop_m_per_h']:.3g} m/h, WOB {b['steady_wob_n'] / 1e3:.1f} kN, SSI "
                f"{b['ssi']:.2f})" if b else "no point free of stick-slip and bit bounce on this grid")
        print(f"{name:16s} free at {c['free_points']}/{c['points']} points; {best}")
    print(f"best: {d['best_controller']}")
    print(out / "recommendation.json")
    print(out / "envelopes.png")
    return 0
# --- end of the regenerative bit's sweep and recommend ----------------------------------------


def _sweep_arguments(parser: argparse.ArgumentParser) -> None:
    _sweep_common_arguments(parser, None, None)
    _compare_law_argument(parser)
    _controller_argument(parser)
    parser.add_argument("--retry-failed", action="store_true",
                        help="recompute points recorded as failed (finished points are always kept)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="output folder; a sweep started again on it resumes")


def _sweep_settings(args, default_start: str = "rest"):
    from dsfem.analysis.severity import SweepSettings

    duration, window = parse_times(args.duration, args.window, dt_out=SweepSettings.dt_out_s,
                                   window_within_duration=True)
    ssi_max = parse_number(args.ssi_max, "--ssi-max", positive=True)
    check_count(args.workers, "--workers")
    return SweepSettings(duration_s=duration, window_s=window,
                         start=args.start or default_start), ssi_max


# --- sweep and recommend of an off-bottom string in a curved well (the held-lateral model:
# dsfem.analysis.held_severity) ---


def _held_rpm(args, config) -> np.ndarray:
    """The held model's sweep: --rpm alone, the bit off bottom; one-line errors naming the
    option (--wob with an off-bottom bit, an on-bottom bit)."""
    from dsfem.analysis.held_severity import check_rpm

    _refuse_rock_options(args)
    if config.bit.on_bottom:
        raise CLIError(f"{args.config}: with the held-lateral model (a curved well) sweep and "
                       "recommend map an off-bottom string over --rpm (bit.on_bottom = false); "
                       "on bottom they do not run yet")
    if args.wob is not None:
        raise CLIError(f"--wob {args.wob}: the bit is off bottom (bit.on_bottom = false), there "
                       "is no weight on bit to sweep; sweep --rpm alone")
    rpm = parse_range(args.rpm, "--rpm", minimum=-math.inf)
    try:
        return check_rpm(rpm)
    except RangeError as err:
        raise CLIError(f"--rpm {args.rpm}: {str(err).partition(': ')[2]}") from None


def _print_held_map(res) -> None:
    s = res.summary()
    free = s["stick_free_rpm"]
    print(f"{res.controller}, off bottom, held-lateral model, from {s['settings']['start']}: "
          f"{s['points']} points ({res.computed} computed, {res.skipped} already done, "
          f"{res.failed} failed) in {res.wall_time_s:.1f} s")
    print(f"stick-slip at {s['stick_slip_points']}, free of stick-slip at {s['free_points']}; "
          + (f"stick-free from {free:.0f} rpm" if free is not None
             else f"still sticking at {s['rpm_max']:.0f} rpm (no stick-free rpm in the range)"))


def _run_held_sweep(args: argparse.Namespace, config) -> int:
    from dsfem.analysis.held_severity import DEFAULT_START, held_sweep

    rpm = _held_rpm(args, config)
    settings, ssi_max = _sweep_settings(args, DEFAULT_START)
    out = check_output_dir(args.out)
    config = load_model(args.config, lateral=args.lateral).config
    controller = args.controller or _controller_of(config)
    try:
        res = held_sweep(config, rpm, controller, out, settings, scheduler=args.scheduler,
                         n_workers=args.workers, progress=sweep_progress(f"sweep ({controller})"),
                         retry_failed=args.retry_failed, ssi_max=ssi_max, notice=_notice)
    except KeyboardInterrupt:
        return _sweep_interrupted(f"{out}/points/")
    _print_held_map(res)
    for name in ("severity.csv", "rpm_map.png", "summary.json"):
        print(out / name)
    return 1 if res.failed else 0


def _run_held_recommend(args: argparse.Namespace, config, progress) -> int:
    from dsfem.analysis.held_severity import DEFAULT_START, held_recommend

    rpm = _held_rpm(args, config)
    settings, ssi_max = _sweep_settings(args, DEFAULT_START)
    out = check_output_dir(args.out)
    config = load_model(args.config, lateral=args.lateral).config
    controllers = _controller_list(args.controllers or _controller_of(config))
    try:
        rec = held_recommend(config, controllers, rpm, out, settings, ssi_max=ssi_max,
                             scheduler=args.scheduler, n_workers=args.workers, progress=progress,
                             notice=_notice)
    except KeyboardInterrupt:
        return _sweep_interrupted(f"{out}/")
    d = rec.to_dict()
    print(f"criterion: {d['criterion']['free']}; stick-free rpm: {d['criterion']['stick_free_rpm']}")
    for name, c in d["controllers"].items():
        r = c["stick_free_rpm"]
        if r is None:
            best = f"still sticking at {c['rpm_max']:.0f} rpm: no stick-free rpm in the range"
        elif c["free_below_range"]:
            best = f"free at every rpm from {r:.0f} (the lowest swept): stick-free rpm at or below it"
        else:
            best = (f"stick-free rpm {r:.0f} (not free at {c['highest_not_free_rpm']:.0f} rpm, "
                    "the next lower swept speed)")
        print(f"{name:16s} free at {c['free_points']}/{c['points']} points; {best}")
    print(f"best: {d['best_controller']}")
    print(out / "recommendation.json")
    print(out / "stick_free.png")
    return 0
# --- end of the held model's sweep and recommend ---------------------------------------------


def _notice(text: str) -> None:
    """A line on stderr that says what the command is doing while nothing else moves."""
    print(f"dsfem: {text}", file=sys.stderr, flush=True)


def sweep_progress(label: str):
    """Progress of a sweep: a bar on a terminal, a line per tenth of the points otherwise."""
    from dsfem.io.results import count_progress

    return count_progress(label, "points")


@command("sweep", "stick-slip severity over WOB x rpm (an off-bottom string in a curved well with "
         "--lateral held: over --rpm alone, each point a start from standstill): one simulation "
         "per point on Dask, resumable",
         _sweep_arguments)
def run_sweep_command(args: argparse.Namespace) -> int:
    from dsfem.model.config import load_config

    config = with_lateral(load_config(args.config), args.lateral)
    if config.dynamics.lateral == "held":  # a curved well: an off-bottom string over rpm
        return _run_held_sweep(args, config)
    if config.bit.rock is not None:  # the regenerative bit: over ROP or WOB x rpm
        return _run_rock_sweep(args, config)
    _refuse_rock_options(args)
    if args.wob is None:
        raise CLIError("--wob: required (weights on bit, N, as A:B:N)")
    wob, rpm = _grid(args)
    settings, ssi_max = _sweep_settings(args)
    out = check_output_dir(args.out)
    model = load_model(args.config, lateral=args.lateral)
    controller = args.controller or _controller_of(model.config)
    from dsfem.analysis.severity import severity_sweep

    try:  # the sweep creates `out` once its inputs and the scheduler have been checked
        res = severity_sweep(model.config, wob, rpm, controller, out, settings,
                             scheduler=args.scheduler, n_workers=args.workers,
                             progress=sweep_progress(f"sweep ({controller})"),
                             retry_failed=args.retry_failed, ssi_max=ssi_max, notice=_notice)
    except KeyboardInterrupt:
        return _sweep_interrupted(f"{out}/points/")
    n = res.ssi.size
    print(f"{controller}: {n} points ({res.computed} computed, {res.skipped} already done, "
          f"{res.failed} failed) in {res.wall_time_s:.1f} s")
    if res.buckled:
        print(f"buckled at {res.buckled} (W0 >= the buckling WOB {res.buckling_wob / 1e3:.1f} kN: "
              "outside the model, not simulated)")
    print(f"stick-slip at {int(np.nansum(res.stick_fraction > 0))}, free of stick-slip at "
          f"{int(res.free.sum())}; linearly unstable at "
          f"{int((~res.stability.stable & ~res.stability.buckled).sum())}")
    for name in ("severity.csv", "ssi_map.png", "stability.csv", "summary.json"):
        print(out / name)
    return 1 if res.failed else 0


#: the controllers `dsfem recommend` compares unless --controllers names others
DEFAULT_CONTROLLERS = "stiff,soft,torque_feedback"


def _controller_list(text: str) -> list[str]:
    """--controllers as a list, each checked; one-line errors naming the option."""
    controllers = [c.strip() for c in text.split(",") if c.strip()]
    for c in controllers:
        if c not in ALL_CONTROLLERS:
            raise CLIError(f"--controllers {text}: {c!r} is not one of {', '.join(ALL_CONTROLLERS)}")
    if not controllers:
        raise CLIError(f"--controllers {text!r}: name at least one controller")
    return controllers


def _recommend_arguments(parser: argparse.ArgumentParser) -> None:
    _sweep_common_arguments(parser, "50e3:200e3:4", "60:180:4")
    parser.add_argument("--controllers", default=None, metavar="LIST",
                        help="comma-separated controllers to compare (default "
                             f"{DEFAULT_CONTROLLERS}; also constant_speed; an off-bottom string "
                             "in a curved well: the config's controller)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="output folder (one resumable sweep per controller inside)")


@command("recommend", "stick-slip envelope per controller and a recommended operating point (an "
         "off-bottom string in a curved well with --lateral held: the rpm above which start-up "
         "stick-slip stops)",
         _recommend_arguments)
def run_recommend(args: argparse.Namespace) -> int:
    from dsfem.analysis.severity import recommend

    from dsfem.model.config import load_config

    reporters: dict = {}

    def progress(controller, *state):
        if controller not in reporters:
            reporters[controller] = sweep_progress(f"sweep ({controller})")
        reporters[controller](*state)

    config = with_lateral(load_config(args.config), args.lateral)
    if config.dynamics.lateral == "held":  # a curved well: the stick-free rpm off bottom
        return _run_held_recommend(args, config, progress)
    controllers = _controller_list(args.controllers or DEFAULT_CONTROLLERS)
    if config.bit.rock is not None:  # the regenerative bit: over ROP or WOB x rpm
        return _run_rock_recommend(args, config, controllers, progress)
    _refuse_rock_options(args)
    args.wob = args.wob or args.wob_default
    wob, rpm = _grid(args)
    settings, ssi_max = _sweep_settings(args)
    out = check_output_dir(args.out)
    model = load_model(args.config, lateral=args.lateral)

    try:
        rec = recommend(model.config, controllers, wob, rpm, out, settings, ssi_max=ssi_max,
                        scheduler=args.scheduler, n_workers=args.workers, progress=progress,
                        notice=_notice)
    except KeyboardInterrupt:
        return _sweep_interrupted(f"{out}/")
    d = rec.to_dict()
    print(f"criterion: {d['criterion']['free_of_stick_slip']}; ROP proxy {d['criterion']['rop_proxy']}")
    for name, c in d["controllers"].items():
        b = c["recommended"]
        best = (f"recommended W0 = {b['wob_n'] / 1e3:.0f} kN at {b['rpm']:.0f} rpm (SSI {b['ssi']:.2f})"
                if b else "no stick-slip-free point on this grid")
        print(f"{name:16s} free at {c['free_points']}/{c['points']} points; {best}")
    if d.get("buckling_wob_n") is not None:
        print(f"buckling WOB {d['buckling_wob_n'] / 1e3:.1f} kN: points at or above it are "
              "recorded as buckled, envelopes stop below it")
    print(f"best: {d['best_controller']}")
    print(out / "recommendation.json")
    print(out / "envelopes.png")
    return 0


# ----------------------------------------------------------------------------- run (make run)


def _run_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--duration", default="60", metavar="S", help="stick-slip time, s (default 60)")
    parser.add_argument("--out", default="results", metavar="DIR", help="output directory (default results)")


@command("run", "the whole paper case: modes, Campbell, transients, stick-slip (full and reduced)",
         _run_arguments)
def run_all(args: argparse.Namespace) -> int:
    from dsfem.analysis.stickslip import DT_OUT

    out = check_output_dir(args.out)
    duration, _ = parse_times(args.duration, dt_out=DT_OUT)
    model = load_model(args.config)
    make_output_dir(out)
    from dsfem.analysis.paper import StickSlipInterrupted, run_paper_case

    try:
        result = run_paper_case(model, out, duration=duration, echo=print)
    except StickSlipInterrupted as stop:
        _say_interrupted(stop.result, stop.duration, stop.out)
        return EXIT_INTERRUPTED
    print(f"\nwrote {out}/ (figures, time series, summary.json) in "
          f"{result.summary()['wall_time_s']:.0f} s")
    print(f"report: {result.report}")
    return 0


# ----------------------------------------------------------------------------- static


def _static_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object (profile arrays under \"profile\") to stdout")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="write static.json, static.csv and static.png here")


@command("static", "static state at rest with or without a borehole: tension, side force, lateral "
         "position, hook load, neutral point, buckling WOB", _static_arguments)
def run_static(args: argparse.Namespace) -> int:
    out = None if args.out is None else check_output_dir(args.out)
    model = load_model(args.config)
    from dsfem.model.statics import write_static

    write_static(model, out=out, json_stdout=args.json)
    return 0


# ----------------------------------------------------------------------------- real wells

UNIT_SYSTEMS = ("si", "field")


def _load_well_config(path: str):
    from dsfem.model.config import load_config

    return load_config(path)


def _units_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--units", choices=UNIT_SYSTEMS, default="si",
                        help="print and plot in SI (m, kN, kN·m) or field units (ft, in, klbf, "
                             "kft·lbf, ppg, °/100 ft); JSON and CSV stay SI (default si)")


def _well_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--json", action="store_true",
                        help='print {"stations": {"md_m": [...], ...}} (SI) instead of the table')
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="write well.json, well.csv, well_path.png (plan view, vertical "
                             "section) and well_3d.png here")
    _units_argument(parser)


@command("well", "the well path from the survey by minimum curvature: TVD, north, east and "
         "dogleg severity at the stations, plan / vertical-section / 3D views", _well_arguments)
def run_well(args: argparse.Namespace) -> int:
    out = None if args.out is None else check_output_dir(args.out)
    config = _load_well_config(args.config)
    from dsfem.analysis.wellpath import well_survey

    survey = well_survey(config)
    if args.json:
        print(json.dumps(survey.to_dict(), indent=2))
    else:
        print(config.title)
        print(survey.table(args.units))
    if out is not None:
        make_output_dir(out)
        survey.write(out, units=args.units)
        print(f"wrote {out}/well.json, well.csv, well_path.png, well_3d.png",
              file=sys.stderr if args.json else sys.stdout)
    return 0


def _torque_drag_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--model", choices=("soft", "stiff"), default="soft",
                        help="soft: the continuous soft-string model (Johancsik, default); stiff: "
                             "the finite-element string at rest in the curved hole, contact at "
                             "its nodes (the broomstick chart stays soft-string)")
    parser.add_argument("--friction", default="0.1:0.4:4", metavar="A:B:N",
                        help="friction factors of the broomstick chart, the same on every "
                             "interval (default 0.1:0.4:4)")
    parser.add_argument("--depths", default=None, metavar="A:B:N",
                        help="bit depths (m MD) of the broomstick chart (default 50 depths from "
                             "1/50 of the string's length to the bit)")
    parser.add_argument("--json", action="store_true",
                        help='print {"operations", "profile", "model", ...} (SI) instead of the table')
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="write torque_drag.json, torque_drag_profile.csv, broomstick.csv and "
                             "the figures here")
    _units_argument(parser)


@command("torque-drag", "torque and drag along a real well: hook load and surface torque of "
         "pick-up, slack-off, rotating off bottom and drilling, profiles, broomstick chart",
         _torque_drag_arguments)
def run_torque_drag(args: argparse.Namespace) -> int:
    frictions = parse_range(args.friction, "--friction")
    depths = None if args.depths is None else parse_range(args.depths, "--depths")
    if depths is not None and not np.all(depths > 0):
        raise CLIError(f"--depths {args.depths}: depths must be > 0 m")
    out = None if args.out is None else check_output_dir(args.out)
    config = _load_well_config(args.config)
    from dsfem.analysis.torque_drag import broomstick, torque_drag
    from dsfem.model.units import display_factor

    length = config.total_length
    if depths is None:
        depths = np.linspace(length / 50.0, length, 50)
    td = torque_drag(config, model=args.model)
    td.broomstick = broomstick(config, frictions, depths)
    if args.json:
        print(json.dumps(td.to_dict(), indent=2))
    else:
        fl, ll = display_factor("length", args.units)
        ff, lf = display_factor("force", args.units)
        fm, lm = display_factor("torque", args.units)
        fn, ln = display_factor("force_per_length", args.units)
        print(f"{config.title}: {td.model}-string torque and drag, bit at {td.bit_depth * fl:.1f} {ll} MD, "
              f"WOB {config.bit.wob * ff:.1f} {lf}, torque on bit {td.bit_torque_nm * fm:.2f} {lm}")
        print(f"{'operation':<22}{'hook load (' + lf + ')':>18}{'surface torque (' + lm + ')':>24}"
              f"{'max side force (' + ln + ')':>26}")
        for op, v in td.operations.items():
            print(f"{op:<22}{v['hook_load_n'] * ff:>18.1f}{v['surface_torque_nm'] * fm:>24.2f}"
                  f"{np.max(td.side_force[op]) * fn:>26.1f}")
        if td.buckling is not None:
            b = td.buckling
            print(f"buckling (stiff string lying in the hole, drilling): WOB {b['wob_n'] * ff:.1f} {lf}, "
                  f"starting at {b['md_m'] * fl:.0f} {ll} MD in {b['section']!r} (inclination "
                  f"{b['inclination_deg']:.1f} deg); compression there {b['compression_n'] * ff:.1f} {lf}, "
                  f"Dawson-Paslay {b['dawson_paslay_n'] * ff:.1f} {lf}, curved-hole criterion "
                  f"{b['curved_hole_n'] * ff:.1f} {lf}")
            if not b["resolved"]:
                print(f"  (not resolved by the mesh: elements of {b['element_length_m']:.3g} m there, "
                      f"longer than the buckle's half-wavelength {b['half_wavelength_m']:.3g} m; "
                      f"give {b['section']!r} more elements)")
        elif td.model == "stiff":
            print("buckling (stiff string lying in the hole, drilling): none found below 1e8 N")
        bs = td.broomstick
        print(f"broomstick at {bs.depths[-1] * fl:.0f} {ll}: " + ", ".join(
            f"mu {f:g}: pick-up {bs.hook_load['pick_up'][j, -1] * ff:.1f} / slack-off "
            f"{bs.hook_load['slack_off'][j, -1] * ff:.1f} {lf}" for j, f in enumerate(bs.frictions)))
    if out is not None:
        make_output_dir(out)
        td.write(out, units=args.units)
        print(f"wrote {out}/torque_drag.json, torque_drag_profile.csv, broomstick.csv, "
              "torque_drag_profiles.png, broomstick.png", file=sys.stderr if args.json else sys.stdout)
    return 0


# ----------------------------------------------------------------------------- report


def _report_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", metavar="DIR", help="a results folder (of dsfem run, simulate, ...)")
    parser.add_argument("--out", default=None, metavar="FILE",
                        help="where to write the page (default DIR/report.html)")


@command("report", "one self-contained HTML page (figures embedded) from a results folder",
         _report_arguments)
def run_report(args: argparse.Namespace) -> int:
    from dsfem.io.report import write_report

    if not Path(args.dir).is_dir():
        raise CLIError(f"{args.dir}: not a directory")
    print(write_report(args.dir, args.out))
    return 0


# ----------------------------------------------------------------------------- converge


def _converge_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_argument(parser)
    parser.add_argument("--levels", type=int, default=4, metavar="N",
                        help="mesh levels: 1x, 2x, 4x, ... the elements of every section "
                             "(default 4, at most 10)")
    parser.add_argument("--all-levels", action="store_true",
                        help="run every level even when the answer already moved by more than "
                             "10x the tolerance (default: stop there, not converged)")
    parser.add_argument("--duration", default="60", metavar="S", help="stick-slip time, s (default 60)")
    parser.add_argument("--window", default="20", metavar="S",
                        help="metrics over the last S seconds (default 20)")
    parser.add_argument("--tighten", default="10", metavar="F",
                        help="integrator tolerance divided by F at each level (default 10)")
    parser.add_argument("--json", action="store_true",
                        help='print {"levels": [...], "verdict": ..., "reason": ...}')
    parser.add_argument("--out", default=None, metavar="DIR", help="write convergence.json here")
    parser.add_argument("--no-lateral", action="store_true",
                        help="hold the lateral DOFs (exact for stick-slip, about 2x faster)")
    add_lateral_argument(parser)
    add_start_argument(parser, "; ".join(f"{k}: {v}" for k, v in START_MODES.items())
                       + " (default rest)")
    add_integrator_argument(parser)


@command("converge", "stick-slip metrics at 1x, 2x, 4x, 8x the elements: converged or not, and why",
         _converge_arguments)
def run_converge(args: argparse.Namespace) -> int:
    levels = check_count(args.levels, "--levels")
    from dsfem.analysis.converge import MAX_LEVELS

    if levels > MAX_LEVELS:
        raise CLIError(f"--levels {levels}: must be at most {MAX_LEVELS} ({2 ** (MAX_LEVELS - 1)}x "
                       "the elements at the finest level)")
    from dsfem.analysis.stickslip import DT_OUT

    duration, window = parse_times(args.duration, args.window, dt_out=DT_OUT)
    tighten = parse_number(args.tighten, "--tighten", minimum=1.0)
    out = None if args.out is None else check_output_dir(args.out)
    lateral = _lateral_option(args)
    model = load_model(args.config, lateral=lateral)
    held_off = lateral == "none" or model.config.dynamics.lateral == "none"
    from dsfem.analysis.converge import check_levels, converge
    from dsfem.io.results import run_progress

    try:
        check_levels(model.config, levels, duration, DT_OUT, lateral=not held_off)
    except InputError as err:
        raise CLIError(f"--levels {levels}: {str(err).partition(': ')[2] or err}") from None

    def before(info):
        cost = ("" if info["predicted_s"] is None else
                f", predicted about {info['predicted_s']:.3g} s from the levels before")
        print(f"dsfem converge: level {info['level']} of {info['levels']}: {info['dof']} DOF, "
              f"rtol {info['rtol']:.0e}{cost}", file=sys.stderr, flush=True)

    def progress(row):
        print(f"dsfem converge: level {row['level']}: {row['dof']} DOF, rtol {row['rtol']:.0e}, "
              f"{row['wall_time_s']:.1f} s", file=sys.stderr, flush=True)

    def level_progress(level):
        return run_progress(f"dsfem converge: level {level}")

    result = converge(model.config, levels=levels, duration=duration, window=window,
                      method=integrator_method(args), tighten=tighten,
                      lateral=not held_off, progress=progress, before_level=before,
                      start=args.start,
                      level_progress=level_progress, stop_early=not args.all_levels,
                      on_interrupt="stop")
    if out is not None and result.levels:
        make_output_dir(out)
        result.write(out)
    print(json.dumps(result.to_dict(), indent=2) if args.json else result.table())
    if result.status == "interrupted":
        print(f"dsfem: interrupted; {len(result.levels)} of {levels} levels finished"
              + (f", written to {out}/convergence.json" if out is not None and result.levels
                 else ""), file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


# ----------------------------------------------------------------------------- entry point


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors on one line, as every other error: ``dsfem: error:
    simulate: the following arguments are required: CONFIG (dsfem simulate --help)``, exit 2."""

    def error(self, message: str):
        command = self.prog.removeprefix("dsfem").strip()
        where = f"{command}: " if command else ""
        self.exit(EXIT_USAGE, f"dsfem: error: {where}{' '.join(message.split())} "
                              f"({self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="dsfem", description="Finite-element drill-string vibration toolkit.")
    parser.add_argument("--version", action="version", version=f"dsfem {__version__}")
    parser.add_argument("--traceback", action="store_true",
                        help="show the full traceback of input errors (for debugging)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for cmd in COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help)
        cmd.add_arguments(p)
        p.set_defaults(run=cmd.run)
    return parser


def _one_line(err: BaseException) -> str:
    if isinstance(err, OSError) and err.strerror:
        text = f"{err.filename}: {err.strerror}" if err.filename else err.strerror
    else:
        text = str(err) or type(err).__name__
    return " ".join(text.split("\n"))


def _is_input_error(err: BaseException) -> bool:
    """Bad input, not a bug: dsfem's input errors (InputError: ConfigError, CLIError,
    BucklingError and every deliberate refusal of the API) and files that cannot be read or
    written. Any other exception, a ValueError from a library or from Python itself included,
    is a bug."""
    from dsfem.errors import InputError

    return isinstance(err, (InputError, OSError))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code: 0 ok, 2 bad input or usage (one line), 1 an internal
    error (a bug: a short message and a hint to report it), 130 interrupted by Ctrl-C."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help, --version, usage errors (already printed)
        if exit_.code is None:
            return 0
        return exit_.code if isinstance(exit_.code, int) else EXIT_USAGE
    except KeyboardInterrupt:  # while the modules load
        print("dsfem: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    try:
        code = args.run(args)
    except Interrupted:  # the computed part is written, the message printed
        return EXIT_INTERRUPTED
    except KeyboardInterrupt:
        if args.traceback:
            raise
        print("dsfem: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as err:  # noqa: BLE001 - every error ends in one line unless --traceback
        if args.traceback:
            raise
        if _is_input_error(err):
            print(f"dsfem: error: {_one_line(err)}", file=sys.stderr)
            return EXIT_USAGE
        print(f"dsfem: internal error: {type(err).__name__}: {_one_line(err)[:300]} (a bug in "
              f"dsfem {__version__}: please report it with the command and the config; "
              "--traceback shows where it happened)", file=sys.stderr)
        return EXIT_INTERNAL
    return 0 if code is None else int(code)


if __name__ == "__main__":
    sys.exit(main())
