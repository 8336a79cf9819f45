"""The shape every analysis result has, and the helpers that write results: JSON, CSV, progress.

Every analysis (dsfem.analysis.*) returns an object following the ``Result`` contract:

    result.to_dict()        # everything worth keeping, JSON-ready (NaN and ±inf become None)
    result.summary()        # the short part: scalars and small dicts (what summary.json holds)
    result.plot(ax=None)    # -> matplotlib Figure; ax=None draws a new figure
    result.figures()        # -> {name: Figure}: every figure the result draws (the main one first)
    result.write(dir)       # -> [Path]: its CSV / JSON / PNG files, written into dir
    result.columns          # {name: (unit, meaning)} of its table (CSV columns or row keys)

A result with several figures (stick-slip, transients) draws its main one with ``plot`` and
all of them with ``figures``; a result that draws several panels in one figure (the statics
profile) makes its own figure when ``ax`` is None. ``write`` writes the files the CLI writes, and
nothing else, so a results folder is the same whichever way it was made.

Each result also declares how the report page shows it (``report_spec()``, a ReportSpec: the
section, its title, the JSON file its numbers are quoted from, the rows quoted and the figures
with their captions). ``write`` records what it wrote, with that declaration, in the folder's
manifest (``manifest.json``, one entry per kind of result): the report page reads only the
files a manifest lists, so figures left in a folder by an earlier run are never shown beside a
new run's numbers, and the files an earlier write of the same kind made there that the new one
did not rewrite (the figures of an interrupted run) are removed. A new analysis declares its
ReportSpec and needs no edit in dsfem.io.report.

This module is the bottom of the package (stdlib, numpy, dsfem.errors, dsfem.io.plots): the
analyses use it, it knows none of them.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import functools
import json
import math
import os
import sys
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dsfem import __version__
from dsfem.errors import NoResultsError
from dsfem.io import plots

__all__ = ["Result", "ReportSpec", "Row", "Part", "Paragraph", "Table", "MANIFEST", "read_manifest", "record_files",
           "json_default", "json_number", "json_ready", "dumps", "write_json",
           "write_csv", "output_dir", "terminal_progress", "tenths_progress", "count_progress",
           "run_progress"]


# ----------------------------------------------------------------------------- JSON


def json_default(obj: Any) -> Any:
    """``json.dumps(..., default=json_default)``: NumPy scalars and arrays (anything with
    ``tolist`` or ``item``) become Python values, paths become strings. Values are kept as they
    are (a NaN stays NaN); use json_ready for documents that must be strict JSON."""
    for attr in ("tolist", "item"):
        method = getattr(obj, attr, None)
        if callable(method):
            return method()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def json_number(v: Any) -> Any:
    """A number as a JSON value: bools stay bools, other numbers become floats, NaN and ±inf
    become None (JSON has no such numbers); anything else is returned unchanged."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, float, np.floating, np.integer)):
        v = float(v)
        return v if math.isfinite(v) else None
    return v


def json_ready(value: Any) -> Any:
    """``value`` with every nested dict, list, tuple and NumPy array made of JSON values: NumPy
    scalars become Python ones and a non-finite float becomes None. Python ints stay ints."""
    if isinstance(value, Mapping):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_ready(value.tolist())
    if isinstance(value, (np.generic,)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value


def dumps(data: Any) -> str:
    """The JSON text dsfem writes: two-space indents and a final newline."""
    return json.dumps(data, indent=2, default=json_default) + "\n"


def write_json(path: str | os.PathLike, data: Any) -> Path:
    """Write ``data`` as dumps() does; returns the path."""
    path = Path(path)
    path.write_text(dumps(data))
    return path


# ----------------------------------------------------------------------------- CSV


def _columns_dict(columns) -> dict[str, tuple[str, str]]:
    """{name: (unit, meaning)} from (name, unit, meaning) triples or such a dict."""
    if isinstance(columns, Mapping):
        return {n: (u, m) for n, (u, m) in columns.items()}
    return {n: (u, m) for n, u, m in columns}


def write_csv(path: str | os.PathLike, series: Mapping[str, np.ndarray], columns) -> list[Path]:
    """A time-series CSV: one column per entry of ``columns`` ({name: (unit, meaning)} or
    (name, unit, meaning) triples) taken from ``series``, and beside it ``<stem>.columns.txt``
    with one line ``name [unit]: meaning`` per column. Returns both paths."""
    path = Path(path)
    cols = _columns_dict(columns)
    names = list(cols)
    data = np.column_stack([series[n] for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.9g")
    doc = path.with_suffix(".columns.txt")
    doc.write_text("".join(f"{n} [{u}]: {m}\n" for n, (u, m) in cols.items()))
    return [path, doc]


# ----------------------------------------------------------------------------- progress


def _interactive() -> bool:
    return sys.stderr.isatty() and not os.environ.get("CI")


def _bar(label: str, frac: float, text: str) -> None:
    """Redraw the one-line bar ``label [####    ] text`` on stderr (a newline once complete)."""
    sys.stderr.write(f"\r{label} [{'#' * int(30 * frac):<30}] {text}")
    if frac >= 1.0:
        sys.stderr.write("\n")
    sys.stderr.flush()


def terminal_progress(label: str = "simulating"):
    """``progress(t_reached, t_end)`` for a time integration: a one-line bar with the simulated
    time, its rate (simulated s per wall s) and the time left, on an interactive terminal;
    None (silent) otherwise or in CI."""
    if not _interactive():
        return None
    start = time.perf_counter()

    def report(t_reached: float, t_end: float) -> None:
        frac = min(1.0, t_reached / t_end) if t_end > 0 else 1.0
        wall = time.perf_counter() - start
        rate = t_reached / wall if wall > 0 else 0.0  # simulated s per wall s
        eta = f"{(t_end - t_reached) / rate:7.0f} s" if rate > 0 else "      ? s"
        _bar(label, frac, f"{100 * frac:5.1f}%  t = {t_reached:8.3f} s  {rate:9.3g} s/s  "
                          f"ETA {eta}  ({wall:6.1f} s wall) ")

    return report


def tenths_progress(label: str):
    """``progress(t_reached, t_end)`` for a time integration off a terminal: one line on stderr
    per tenth of the simulated time reached, ``label: 30 % (t = 18 s of 60 s, 4.2 s wall)``."""
    start = time.perf_counter()
    last = [0]

    def report(t_reached: float, t_end: float) -> None:
        tenth = int(10 * min(1.0, t_reached / t_end)) if t_end > 0 else 10
        if tenth > last[0]:
            last[0] = tenth
            sys.stderr.write(f"{label}: {10 * tenth} % (t = {t_reached:.3g} s of {t_end:.3g} s, "
                             f"{time.perf_counter() - start:.1f} s wall)\n")
            sys.stderr.flush()

    return report


#: a run predicted to take longer than this (wall s) says so as soon as its rate is known
LONG_RUN_S = 30.0
#: off a terminal, a long run prints a line at least this often (wall s)
PROGRESS_EVERY_S = 30.0


def _duration_text(seconds: float) -> str:
    """``42 s``, ``12 min``, ``3.4 h``: a wall time as a person reads it."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def run_progress(label: str, *, long_run_s: float | None = None,
                 every_s: float | None = None):
    """``progress(t_reached, t_end)`` for a time integration, for the CLI: the bar of
    terminal_progress on an interactive terminal; off one, for a long run (predicted longer
    than LONG_RUN_S, or running for PROGRESS_EVERY_S already) a line per tenth of the simulated
    time and at least every PROGRESS_EVERY_S wall seconds, each with the time left at the rate
    so far, and nothing for a short one. In both, once the rate is known (a wall second after the first call, which comes
    after the first chunk of steps, a fraction of a second), a run predicted to take longer than LONG_RUN_S says so on a line of its own:
    ``label: about 12 min in all at 0.083 simulated s per wall s (t = 1.2 s of 600 s after
    14 s)``."""
    long_run_s = LONG_RUN_S if long_run_s is None else long_run_s
    every_s = PROGRESS_EVERY_S if every_s is None else every_s
    bar = terminal_progress(label)
    start = time.perf_counter()
    state = {"predicted": False, "long": False, "tenth": 0, "last": start, "first": None}

    def report(t_reached: float, t_end: float) -> None:
        now = time.perf_counter()
        wall = now - start
        frac = min(1.0, t_reached / t_end) if t_end > 0 else 1.0
        if state["first"] is None:  # the rate is measured from here: set-up is not integration
            state["first"] = (t_reached, now)
        t0, w0 = state["first"]
        rate = (t_reached - t0) / (now - w0) if now - w0 > 0 else 0.0
        left = (t_end - t_reached) / rate if rate > 0 else math.inf
        if wall >= every_s:  # a run that has taken this long is a long one, whatever comes
            state["long"] = True
        if not state["predicted"] and frac < 1.0 and rate > 0 and now - w0 >= 1.0:
            state["predicted"] = True
            if wall + left > long_run_s:
                state["long"] = True
                if bar is not None:
                    sys.stderr.write("\n")
                sys.stderr.write(f"{label}: about {_duration_text(wall + left)} in all at "
                                 f"{rate:.3g} simulated s per wall s (t = {t_reached:.3g} s of "
                                 f"{t_end:.3g} s after {wall:.1f} s)\n")
                sys.stderr.flush()
        if bar is not None:
            bar(t_reached, t_end)
            return
        if not state["long"]:  # a short run off a terminal stays silent, as a log should
            return
        tenth = int(10 * frac)
        if tenth > state["tenth"] or (now - state["last"] >= every_s and frac < 1.0):
            state["tenth"] = max(tenth, state["tenth"])
            state["last"] = now
            rest = "" if frac >= 1.0 or not math.isfinite(left) else \
                f", about {_duration_text(left)} to go"
            sys.stderr.write(f"{label}: {100 * frac:.0f} % (t = {t_reached:.3g} s of "
                             f"{t_end:.3g} s, {wall:.1f} s wall{rest})\n")
            sys.stderr.flush()

    return report


def count_progress(label: str, unit: str = "points"):
    """``progress(done, total, record=None)`` for work counted in items (a sweep's points): the
    bar on an interactive terminal, otherwise a line per tenth of the items."""
    tty = _interactive()
    start = time.perf_counter()
    last = [-1]

    def report(done: int, total: int, record=None) -> None:
        frac = done / total if total else 1.0
        wall = time.perf_counter() - start
        if tty:
            _bar(label, frac, f"{done}/{total} {unit}  ({wall:6.1f} s)")
        elif int(10 * frac) > last[0]:
            last[0] = int(10 * frac)
            sys.stderr.write(f"{label}: {done}/{total} {unit} ({wall:.1f} s)\n")
            sys.stderr.flush()

    return report


def output_dir(out_dir) -> Path:
    """``out_dir`` as a Path, created if missing."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return out


# ----------------------------------------------------------------------------- the manifest

#: the file in each results folder that lists what each result wrote there
MANIFEST = "manifest.json"
MANIFEST_FORMAT = 1


@dataclass(frozen=True)
class Row:
    """One quoted number (or text) of a report section: ``label``, the ``key`` in the section's
    summary file (dots into dicts and lists), its format (None: text), a scale applied before
    formatting and the unit shown after it."""

    label: str
    key: str
    fmt: str | None = ".4g"
    scale: float = 1.0
    unit: str = ""


@dataclass(frozen=True)
class Part:
    """A piece of a declared sentence or table cell: a quote of ``key`` in the summary file
    (``fmt`` None: as text; else a number times ``scale``, then ``unit``), or, without a key,
    the ``text`` itself (``fixed``: the page's own wording, e.g. a threshold with digits).
    ``unless``: left out when the value at that key is true. A table's cells may name the row
    as ``{item}`` in their key."""

    text: str = ""
    key: str = ""
    fmt: str | None = ".4g"
    scale: float = 1.0
    unit: str = ""
    fixed: bool = False
    unless: str = ""


@dataclass(frozen=True)
class Paragraph:
    """A declared sentence of Parts; ``when``: shown only if the value at that key is a
    non-empty table (dict) or true."""

    parts: tuple[Part, ...]
    when: str = ""


@dataclass(frozen=True)
class Table:
    """A declared table: one row per key of the dict at ``each`` in the summary (the first cell
    is the key, "_" read as a space), then one cell per Part of ``cells``; ``header`` names the
    columns."""

    header: tuple[str, ...]
    each: str
    cells: tuple[Part, ...]


def _part_dict(p: Part) -> dict:
    return asdict(p)


def _block_dict(b) -> dict:
    if isinstance(b, Table):
        return {"table": {"header": list(b.header), "each": b.each,
                          "cells": [_part_dict(c) for c in b.cells]}}
    return {"paragraph": {"parts": [_part_dict(p) for p in b.parts], "when": b.when}}


def _block_from(d: Mapping):
    if "table" in d:
        t = d["table"]
        return Table(tuple(str(h) for h in t["header"]), str(t["each"]),
                     tuple(Part(**c) for c in t["cells"]))
    p = d["paragraph"]
    return Paragraph(tuple(Part(**x) for x in p["parts"]), str(p.get("when", "")))


@dataclass(frozen=True)
class ReportSpec:
    """How the report page shows a result: ``section`` (the id results of one kind share, e.g.
    "stickslip"), ``title``, ``summary`` (the file, in the result's folder, the numbers are
    quoted from: JSON, or a stability map's CSV, quoted by its counts "points" and
    "unstable_points"), ``intro`` (a sentence above them; ``intro_parts``: one with quotes or
    fixed wording), ``rows`` (Row: the numbers quoted, one column per folder), ``heading``
    (a key quoted as each result's subheading; ``folder_heading``: the folder's name instead),
    ``blocks`` (Paragraph and Table, in order, under each result's heading), ``figures``
    ((file, caption) embedded in order; "{folder}" in a caption is the folder's name) and
    ``details`` (figures folded away). The page draws a section of its own for a section id
    it has no layout for, from this declaration alone."""

    section: str
    title: str
    summary: str = "summary.json"
    intro: str = ""
    rows: tuple[Row, ...] = ()
    figures: tuple[tuple[str, str], ...] = ()
    details: tuple[tuple[str, str], ...] = ()
    intro_parts: tuple[Part, ...] = ()
    heading: str = ""
    folder_heading: bool = False
    blocks: tuple = ()

    def to_dict(self) -> dict:
        d = {f: getattr(self, f) for f in ("section", "title", "summary", "intro")}
        d["rows"] = [asdict(r) for r in self.rows]
        d["figures"] = [list(f) for f in self.figures]
        d["details"] = [list(f) for f in self.details]
        if self.intro_parts:
            d["intro_parts"] = [_part_dict(p) for p in self.intro_parts]
        if self.heading:
            d["heading"] = self.heading
        if self.folder_heading:
            d["folder_heading"] = True
        if self.blocks:
            d["blocks"] = [_block_dict(b) for b in self.blocks]
        return d

    @classmethod
    def from_dict(cls, d: Mapping) -> "ReportSpec":
        return cls(section=str(d["section"]), title=str(d["title"]),
                   summary=str(d.get("summary", "summary.json")), intro=str(d.get("intro", "")),
                   rows=tuple(Row(**r) for r in d.get("rows", ())),
                   figures=tuple((str(a), str(b)) for a, b in d.get("figures", ())),
                   details=tuple((str(a), str(b)) for a, b in d.get("details", ())),
                   intro_parts=tuple(Part(**p) for p in d.get("intro_parts", ())),
                   heading=str(d.get("heading", "")),
                   folder_heading=bool(d.get("folder_heading", False)),
                   blocks=tuple(_block_from(b) for b in d.get("blocks", ())))


def read_manifest(folder) -> dict | None:
    """The manifest of ``folder`` ({"format", "results": {kind: entry}}), None if it has none.
    A manifest that is not valid JSON raises NoResultsError naming the file."""
    path = Path(folder) / MANIFEST
    try:
        text = path.read_text()
    except FileNotFoundError:
        return None
    try:
        data = json.loads(text)
    except ValueError as err:
        raise NoResultsError(f"{path}: not valid JSON ({err})") from None
    if not isinstance(data, dict) or not isinstance(data.get("results"), dict):
        raise NoResultsError(f"{path}: not a dsfem manifest (no \"results\" table)")
    return data


def record_files(folder, kind: str, paths, spec: ReportSpec | None = None,
                 status: str = "ok") -> Path:
    """Record in ``folder``'s manifest that a result of ``kind`` wrote ``paths`` (those inside
    the folder are kept, relative), with its report declaration and status ("ok" or e.g.
    "interrupted"). The files an earlier entry of the same kind listed that these paths do not
    rewrite are removed (they belong to an older run). Returns the manifest's path."""
    folder = Path(folder)
    try:
        data = read_manifest(folder) or {}
    except ValueError:  # a broken manifest is rewritten
        data = {}
    results = data.get("results", {}) if isinstance(data.get("results"), dict) else {}
    names = []
    for p in paths:
        p = Path(p)
        with contextlib.suppress(ValueError):
            rel = p.resolve().relative_to(folder.resolve()).as_posix()
            if rel not in names and rel != MANIFEST:
                names.append(rel)
    old = results.get(kind, {}).get("files", []) if isinstance(results.get(kind), dict) else []
    kept = {f for k, e in results.items() if k != kind and isinstance(e, dict)
            for f in e.get("files", [])}
    for stale in set(old) - set(names) - kept:
        if "/" not in stale and not stale.startswith("."):
            with contextlib.suppress(OSError):
                (folder / stale).unlink()
    results[kind] = {"files": names, "status": status,
                     "written": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
                     **({"report": spec.to_dict()} if spec is not None else {})}
    path = folder / MANIFEST
    tmp = path.with_name(f".{MANIFEST}.tmp")
    tmp.write_text(dumps({"format": MANIFEST_FORMAT, "written_by": f"dsfem {__version__}",
                          "results": results}))
    tmp.replace(path)
    return path


def _recording(write):
    """Wrap a Result subclass's write(out_dir, ...) so that it records its files (record_files)
    in out_dir's manifest under the result's kind, with its report declaration."""

    @functools.wraps(write)
    def wrapper(self, out_dir, *args, **kwargs):
        paths = write(self, out_dir, *args, **kwargs)
        if self.kind:
            manifest = record_files(out_dir, self.kind, paths, self.report_spec(),
                                    self.write_status())
            paths = [*paths, manifest] if manifest not in paths else paths
        return paths

    wrapper.__wrapped_write__ = True
    return wrapper


# ----------------------------------------------------------------------------- the contract


class Result:
    """Base of the analysis results: the contract of this module's docstring.

    A subclass provides ``columns``, ``to_dict``, ``plot``, ``figures`` and ``write`` (each
    result names its own files); ``summary`` defaults to ``to_dict`` (override it when the full
    document is large). The helpers below write the files most results share."""

    #: whether write() saves figures() as <name>.png (a result whose files predate its figure
    #: keeps its file set)
    writes_figures: bool = True
    #: the manifest entry write() records ("" records none), one per kind of result in a folder
    kind: str = ""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        write = cls.__dict__.get("write")
        if write is not None and not getattr(write, "__wrapped_write__", False):
            cls.write = _recording(write)

    def report_spec(self) -> ReportSpec | None:
        """How the report page shows this result (None: it does not)."""
        return None

    def write_status(self) -> str:
        """What the manifest records of the write: "ok", or "interrupted" for a run stopped by
        Ctrl-C whose computed part was written."""
        return "ok"

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of the result's table (a CSV's columns, or a row's keys)."""
        raise NotImplementedError

    def to_dict(self) -> dict:
        """Everything worth keeping as a JSON-ready dict."""
        raise NotImplementedError

    def summary(self) -> dict:
        """The short JSON-ready dict: scalars and small lists."""
        return self.to_dict()

    def plot(self, ax=None):
        """The main figure (a matplotlib Figure); ``ax``: draw into this axes instead."""
        raise NotImplementedError

    def figures(self) -> dict:
        """{name: Figure} of every figure the result draws, the main one first; write() saves
        each as <name>.png."""
        raise NotImplementedError

    def write(self, out_dir) -> list[Path]:
        """Write the result's files into ``out_dir`` (created if missing); returns their paths."""
        raise NotImplementedError

    def _write_time_series(self, out_dir, series: Mapping, figures: bool) -> list[Path]:
        """The files of a time-domain result: timeseries.csv (``series`` by ``columns``) with
        timeseries.columns.txt, summary.json (``summary()``) and, with ``figures``, every
        figure as <name>.png."""
        out = output_dir(out_dir)
        paths = write_csv(out / "timeseries.csv", series, self.columns)
        paths.append(write_json(out / "summary.json", self.summary()))
        return paths + (self._save_figures(out) if figures else [])

    def _save_figures(self, out: Path) -> list[Path]:
        """Save every figure as ``out/<name>.png``; returns the paths."""
        return [plots.save(fig, out / f"{name}.png") for name, fig in self.figures().items()]
