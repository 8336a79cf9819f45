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

Bad user input raises ``CLIError`` (or any ValueError/ConfigError, or an OSError); ``main``
turns it into one line ``dsfem: error: <message>`` on stderr and exit code 2, with no traceback.
Validate everything before writing anything: ``check_output_dir`` early, ``make_output_dir``
just before writing. Heavy modules are imported inside the runners so ``dsfem --version`` and
config errors stay fast.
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

from . import __version__

__all__ = ["main", "build_parser", "command", "COMMANDS", "CLIError", "parse_range",
           "parse_number", "parse_list", "load_model", "check_output_dir", "make_output_dir"]

EXIT_USAGE = 2  # bad input: same code as argparse's own usage errors


class CLIError(ValueError):
    """Bad command-line input. The message is a single line."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split("\n")))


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


def parse_number(text: str, name: str, minimum: float = 0.0) -> float:
    """One finite number >= ``minimum``; errors read ``--rpm -5: must be >= 0``."""
    value = _finite(text.strip(), "value", name, text)
    if value < minimum:
        raise CLIError(f"{name} {text}: must be >= {_fmt(minimum)}")
    return value


def parse_range(text: str, name: str, minimum: float = 0.0) -> np.ndarray:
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
    return values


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


def add_config_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", metavar="CONFIG", help="TOML model configuration (see examples/)")


def load_model(path: str):
    """Validated Model from a config file; unreadable/invalid files raise ConfigError."""
    from .model import load

    return load(path)


def check_output_dir(path: str, name: str = "--out") -> Path:
    """Fail early (before any computation) if ``path`` exists but is not a directory."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise CLIError(f"{name} {path}: exists and is not a directory")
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
    rpm = None if args.rpm is None else parse_number(args.rpm, "--rpm")
    count = check_count(args.count)
    model = load_model(args.config)
    result = model.modes(rpm=rpm, count=count)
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
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="output directory for campbell.csv and campbell.png (created if missing)")
    parser.add_argument("--count", type=int, default=12, metavar="N",
                        help="number of modes per speed (default: 12)")
    parser.add_argument("--orders", default="1", metavar="LIST",
                        help="excitation orders drawn as f = order·rpm/60, e.g. 1,3 (default: 1)")


@command("campbell", "Campbell diagram: frequencies over a speed range (CSV + PNG)",
         _campbell_arguments)
def run_campbell(args: argparse.Namespace) -> int:
    rpm = parse_range(args.rpm, "--rpm")
    count = check_count(args.count)
    orders = parse_list(args.orders, "--orders")
    out = check_output_dir(args.out)
    model = load_model(args.config)
    result = model.campbell(rpm, count=count, orders=orders)

    from . import plots

    fig = result.plot()
    make_output_dir(out)
    csv_path, png_path = out / "campbell.csv", out / "campbell.png"
    result.to_csv(csv_path)
    plots.save(fig, png_path)
    print(csv_path)
    print(png_path)
    return 0


# ----------------------------------------------------------------------------- entry point


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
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


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 2 bad input or usage)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help, --version, usage errors (already printed)
        if exit_.code is None:
            return 0
        return exit_.code if isinstance(exit_.code, int) else EXIT_USAGE
    try:
        code = args.run(args)
    except (ValueError, OSError) as err:  # ConfigError and CLIError are ValueErrors
        if args.traceback:
            raise
        print(f"dsfem: error: {_one_line(err)}", file=sys.stderr)
        return EXIT_USAGE
    return 0 if code is None else int(code)


if __name__ == "__main__":
    sys.exit(main())
