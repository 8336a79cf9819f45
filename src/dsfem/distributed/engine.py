"""Durable, resumable parameter sweeps on Dask distributed (physics-agnostic).

A sweep maps a picklable top-level ``task(point) -> dict`` over a list of points (dicts of JSON
scalars). Every finished point is written at once, atomically, to ``out_dir/points/<key>.json``,
so an interrupted sweep (Ctrl-C, crash, lost cluster) resumes where it stopped: points whose
record exists are not computed again. ``out_dir/sweep.json`` holds the caller's ``meta`` (config
hash, grid, ...) and guards a folder against being resumed with different settings.

Workers only compute; the calling process writes all files, in the order the points complete. A
point whose task raises becomes a record with ``status == "error"`` and the sweep goes on.

``scheduler=None`` starts (and stops) a private :class:`distributed.LocalCluster` on loopback,
``scheduler="tcp://host:port"`` uses an existing cluster, and ``scheduler="serial"`` runs the
points one by one in this process without Dask (a throughput baseline and a debugging aid).
The worker processes of a LocalCluster are spawned and import the caller's main module, so a
script that calls ``run_sweep`` must do so under ``if __name__ == "__main__":``. A folder is
locked (``out_dir/.lock``) while a sweep runs on it.
"""

from __future__ import annotations

import contextlib
import csv
import datetime as _dt
import io
import json
import logging
import math
import os
import signal
import socket
import sys
import time
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dsfem.errors import RESERVED_STATUSES, InputError, PointStatus, _valid_status
from dsfem.io.results import json_default

try:  # POSIX advisory lock against two sweeps writing the same folder at once
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None

__all__ = [
    "SERIAL",
    "PointStatus",
    "SweepOutcome",
    "dask_setup",
    "load_records",
    "point_key",
    "run_sweep",
    "write_records_csv",
]

#: Special ``scheduler`` value: no Dask, run the points one by one in the calling process.
SERIAL = "serial"

#: Name of the manifest file and of the records folder inside ``out_dir``.
MANIFEST = "sweep.json"
POINTS_DIR = "points"

_MANIFEST_FORMAT = 1
_STATUSES = RESERVED_STATUSES  # plus the statuses tasks give through PointStatus
_SAFE_CHARS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789.-+")
#: keys longer than this are cut and completed with a hash, to stay well below NAME_MAX (255)
_MAX_KEY_LEN = 180
_TMP_SUFFIX = ".tmp"

ProgressFn = Callable[[int, int, "dict | None"], Any]


# --------------------------------------------------------------------------------------------
# keys and records


def _format_value(value: Any) -> str:
    if isinstance(value, float):
        text = float.__repr__(value)  # shortest string that round-trips (also for np.float64)
        return text[:-2] if text.endswith(".0") else text
    return str(value)


def _escape(text: str, keep: str = "") -> str:
    """Percent-encode all but ASCII letters, digits, ``.-+`` and ``keep`` (``%``, ``=`` always)."""
    return "".join(
        c if c in _SAFE_CHARS or c in keep else "".join(f"%{b:02X}" for b in c.encode("utf-8"))
        for c in text
    )


def point_key(point: dict) -> str:
    """Stable, filesystem-safe key of a point: ``name=value`` items sorted by name, joined by ``_``.

    Floats use repr precision with a trailing ``.0`` dropped, so
    ``{"wob": 100000.0, "rpm": 110.0, "controller": "stiff"}`` gives
    ``"controller=stiff_rpm=110_wob=100000"``. Other characters than ASCII letters, digits and
    ``.-+`` are percent-encoded, except ``_`` in names: a value never contains ``_`` or ``=``, so
    the key still decodes uniquely and distinct points get distinct keys (but ``1``, ``1.0`` and
    ``"1"`` share one). Keys longer than 180 characters end in ``~`` and a hash of the full key.
    """
    key = "_".join(
        f"{_escape(str(name), keep='_')}={_escape(_format_value(point[name]))}"
        for name in sorted(point, key=str)
    )
    if len(key) > _MAX_KEY_LEN:
        import hashlib

        digest = hashlib.sha256(key.encode("utf-8")).hexdigest()[:16]
        key = f"{key[: _MAX_KEY_LEN - 17]}~{digest}"
    return key


def _now_iso() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="microseconds")


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    if len(text) > 2000:
        text = text[:1997] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _worker_address() -> str:
    if "distributed" in sys.modules:  # never import Dask just to find out we are not on a worker
        from distributed import get_worker

        try:
            return get_worker().address
        except ValueError:
            pass
    return "local"


def _run_point(task: Callable[[dict], dict], point: dict) -> dict:
    """Run ``task(point)`` (on a worker) and return the point's record; never raises Exception."""
    start = time.perf_counter()
    try:
        metrics = task(dict(point))
        if not isinstance(metrics, dict):
            raise TypeError(f"task returned {type(metrics).__name__}, expected a dict of metrics")
        metrics = json.loads(json.dumps(metrics, default=json_default))
        status, error = "ok", ""
    except PointStatus as exc:
        metrics, status, error = {}, exc.status, " ".join(exc.message.split())
    except Exception as exc:  # noqa: BLE001 - a failing point is a result, not a crash
        if isinstance(exc.__cause__, KeyboardInterrupt):  # Ctrl-C inside compiled code
            raise KeyboardInterrupt from None
        metrics, status, error = {}, "error", _one_line(exc)
    return {
        "key": point_key(point),
        "point": dict(point),
        "status": status,
        "error": error,
        "metrics": metrics,
        "wall_time_s": time.perf_counter() - start,
        "worker": _worker_address(),
        "finished_at": _now_iso(),
    }


def _lost_record(point: dict, exc: BaseException) -> dict:
    """Record for a point whose computation died with its worker (e.g. KilledWorker)."""
    return {
        "key": point_key(point),
        "point": dict(point),
        "status": "error",
        "error": _one_line(exc),
        "metrics": {},
        "wall_time_s": 0.0,
        "worker": "unknown",
        "finished_at": _now_iso(),
    }


# --------------------------------------------------------------------------------------------
# files


def _fsync_dir(path: Path) -> None:
    if os.name != "posix":  # pragma: no cover
        return
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _atomic_write_text(path: Path, text: str, *, newline: str | None = None) -> None:
    """Write ``text`` to ``path`` via a temp file in the same folder, fsync and os.replace."""
    path = Path(path)
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex[:12]}{_TMP_SUFFIX}"
    try:  # from the open on: a Ctrl-C arriving just after it must not leave the temp file
        # os.open rather than mkstemp: the file gets the usual umask permissions, not 0600
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


def _write_record(points_dir: Path, record: dict) -> None:
    text = json.dumps(record, indent=1, sort_keys=True, default=json_default) + "\n"
    _atomic_write_text(points_dir / f"{record['key']}.json", text)


def _read_record(path: Path) -> dict | None:
    """The record in ``path``, or None if it is missing, unreadable or malformed."""
    try:
        with open(path, encoding="utf-8") as fh:
            record = json.load(fh)
    except (OSError, ValueError):
        return None
    if (
        not isinstance(record, dict)
        or record.get("key") != path.name[: -len(".json")]
        or not _valid_status(record.get("status"))
        or not isinstance(record.get("point"), dict)
        or not isinstance(record.get("metrics"), dict)
    ):
        return None
    return record


def load_records(out_dir: str | os.PathLike) -> list[dict]:
    """All readable records in ``out_dir/points/``, sorted by key."""
    points_dir = Path(out_dir) / POINTS_DIR
    if not points_dir.is_dir():
        raise FileNotFoundError(f"out_dir: {points_dir} not found; not a sweep folder")
    records = []
    for path in sorted(points_dir.glob("*.json")):
        if path.name.startswith("."):
            continue
        record = _read_record(path)
        if record is not None:
            records.append(record)
    records.sort(key=lambda r: r["key"])
    return records


def _csv_cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return value


def write_records_csv(
    records: list[dict], path: str | os.PathLike, metric_columns: list[str]
) -> None:
    """Write one CSV row per record: point keys (sorted), ``status``, ``error``, metric_columns.

    A metric that is missing or None gives an empty cell. The file is written atomically.
    """
    if isinstance(metric_columns, str) or not all(isinstance(c, str) for c in metric_columns):
        raise InputError("metric_columns: expected a list of column names (str)")
    names = sorted({name for r in records for name in r["point"]}, key=str)
    header = [*names, "status", "error", *metric_columns]
    if len(set(header)) != len(header):
        raise InputError(
            f"metric_columns: names must be unique and differ from the point keys and "
            f"'status'/'error', got {metric_columns} with point keys {names}"
        )
    buf = io.StringIO(newline="")
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for r in records:
        metrics = r.get("metrics") or {}
        writer.writerow(
            [_csv_cell(r["point"].get(n)) for n in names]
            + [r.get("status", ""), r.get("error", "")]
            + [_csv_cell(metrics.get(c)) for c in metric_columns]
        )
    _atomic_write_text(Path(path), buf.getvalue(), newline="")


# --------------------------------------------------------------------------------------------
# validation


def _normalise_value(where: str, value: Any) -> Any:
    if value is not None and not isinstance(value, (str, int, float)):
        item = getattr(value, "item", None)  # NumPy scalars -> Python scalars
        if callable(item) and getattr(value, "ndim", None) == 0:
            value = item()
    if value is None:
        return None
    for kind in (str, bool, int):  # bool before int; plain types also for subclasses
        if isinstance(value, kind):
            return kind(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError(f"{where}: expected a finite float, got {value!r}")
        return float(value)
    raise InputError(
        f"{where}: expected a JSON scalar (str, int, finite float, bool or None), "
        f"got {type(value).__name__}"
    )


def _validate_points(points: Any) -> tuple[list[dict], list[str]]:
    """Normalised copies of the points and their keys; ValueError on any problem."""
    if not isinstance(points, (list, tuple)) or not points:
        got = "an empty list" if isinstance(points, (list, tuple)) else type(points).__name__
        raise InputError(f"points: expected a non-empty list of dicts, got {got}")
    clean: list[dict] = []
    keys: list[str] = []
    seen: dict[str, int] = {}
    names0: list[str] | None = None
    for i, point in enumerate(points):
        if not isinstance(point, dict):
            raise InputError(f"points[{i}]: expected a dict, got {type(point).__name__}")
        if not point:
            raise InputError(f"points[{i}]: expected at least one parameter, got an empty dict")
        for name in point:
            if not isinstance(name, str) or not name:
                raise InputError(
                    f"points[{i}]: parameter names must be non-empty str, got {name!r}"
                )
        names = sorted(point)
        if names0 is None:
            names0 = names
        elif names != names0:
            raise InputError(
                f"points[{i}]: parameters {names} differ from points[0] parameters {names0}; "
                f"all points need the same names"
            )
        norm = {n: _normalise_value(f"points[{i}][{n!r}]", point[n]) for n in point}
        key = point_key(norm)
        if key in seen:
            raise InputError(f"points[{i}]: duplicates points[{seen[key]}] (key {key!r})")
        seen[key] = i
        clean.append(norm)
        keys.append(key)
    return clean, keys


def _normalise_meta(meta: Any) -> dict:
    if meta is None:
        return {}
    if not isinstance(meta, dict):
        raise InputError(
            f"meta: expected a JSON-serialisable dict or None, got {type(meta).__name__}"
        )
    try:
        return json.loads(json.dumps(meta, sort_keys=True, default=json_default))
    except (TypeError, ValueError) as exc:
        raise InputError(f"meta: expected a JSON-serialisable dict ({_one_line(exc)})") from None


def _meta_differences(old: Any, new: Any, prefix: str = "") -> str:
    """The fields that differ, by their dotted path, with both values: nested dicts are compared
    field by field so a long value never hides where the difference is."""
    parts = []
    for name in sorted(set(old) | set(new), key=str):
        path = f"{prefix}{name}"
        if name not in new:
            parts.append(f"{path}: missing now")
        elif name not in old:
            parts.append(f"{path}: new")
        elif isinstance(old[name], dict) and isinstance(new[name], dict):
            inner = _meta_differences(old[name], new[name], prefix=f"{path}.")
            if inner:
                parts.append(inner)
        elif old[name] != new[name]:
            parts.append(f"{path}: {_short(old[name])} -> {_short(new[name])}")
    return "; ".join(parts)


def _short(value: Any, limit: int = 60) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= limit else text[: limit - 3] + "..."


# --------------------------------------------------------------------------------------------
# the sweep


@dataclass
class SweepOutcome:
    """What :func:`run_sweep` found and did."""

    records: list[dict]  #: every record of ``points`` in out_dir (now or earlier), points' order
    computed: int  #: points computed in this call
    skipped: int  #: points found already finished in out_dir
    failed: int  #: records with status "error" among ``records``
    wall_time_s: float


@contextlib.contextmanager
def _folder_lock(out_dir: Path) -> Iterator[None]:
    """Hold an exclusive advisory lock on ``out_dir/.lock`` (no-op where fcntl is missing)."""
    if fcntl is None:  # pragma: no cover
        yield
        return
    with open(out_dir / ".lock", "a+") as fh:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(
                f"out_dir: {out_dir} is in use by another running sweep; wait or use another folder"
            ) from None
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def _check_manifest(out_dir: Path, meta: dict) -> bool:
    """Compare ``meta`` with out_dir's manifest; True if the manifest must still be written."""
    manifest = out_dir / MANIFEST
    if not manifest.exists():
        points_dir = out_dir / POINTS_DIR
        if points_dir.is_dir() and any(points_dir.glob("*.json")):
            raise InputError(
                f"out_dir: {out_dir} holds point records but no {MANIFEST}; use another folder"
            )
        return True
    try:
        with open(manifest, encoding="utf-8") as fh:
            old = json.load(fh)["meta"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(
            f"out_dir: {manifest} is unreadable ({_one_line(exc)}); use another folder"
        ) from None
    if old != meta:
        raise InputError(
            f"out_dir: holds a sweep with different settings ({_meta_differences(old, meta)}); "
            f"use another folder"
        )
    return False


def _scan_finished(points_dir: Path, keys: list[str], retry_failed: bool) -> dict[str, dict]:
    """Records already on disk that count as finished; removes stray temp and broken files."""
    for tmp in points_dir.glob(f".*{_TMP_SUFFIX}"):
        with contextlib.suppress(OSError):
            tmp.unlink()
    finished = {}
    for key in keys:
        path = points_dir / f"{key}.json"
        if not path.exists():
            continue
        record = _read_record(path)
        if record is None:
            with contextlib.suppress(OSError):
                path.unlink()
        elif record["status"] != "error" or not retry_failed:
            finished[key] = record
    return finished


def run_sweep(
    task: Callable[[dict], dict],
    points: list[dict],
    out_dir: str | os.PathLike,
    *,
    meta: dict | None = None,
    scheduler: str | None = None,
    n_workers: int = 2,
    progress: ProgressFn | None = None,
    retry_failed: bool = False,
) -> SweepOutcome:
    """Compute ``task(point)`` for every point not yet finished in ``out_dir``; see the module doc.

    ``scheduler``: None (private LocalCluster with ``n_workers`` single-threaded worker
    processes), a scheduler address such as ``"tcp://host:port"``, or ``"serial"``.
    ``progress(done, total, record)`` is called once at the start with ``record=None`` and after
    each point is written; ``done`` includes the skipped points. With ``retry_failed`` the points
    recorded as errors are computed again. On KeyboardInterrupt the outstanding work is cancelled,
    the cluster is closed and the interrupt re-raised; finished points stay on disk.
    """
    t0 = time.perf_counter()
    if not callable(task):
        raise InputError(
            f"task: expected a callable task(point) -> dict, got {type(task).__name__}"
        )
    clean, keys = _validate_points(points)
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise InputError(f"n_workers: expected an integer >= 1, got {n_workers!r}")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler):
        raise InputError(
            f"scheduler: expected None, {SERIAL!r} or an address like 'tcp://host:port', "
            f"got {scheduler!r}"
        )
    if progress is not None and not callable(progress):
        raise InputError(f"progress: expected a callable or None, got {type(progress).__name__}")
    if not isinstance(retry_failed, bool):
        raise InputError(f"retry_failed: expected True or False, got {retry_failed!r}")
    meta_n = _normalise_meta(meta)
    _check_scheduler(scheduler)

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"out_dir: {out} exists and is not a folder")
    if out.is_dir():
        _check_manifest(out, meta_n)  # refuse a mismatch before creating anything
    out.mkdir(parents=True, exist_ok=True)
    with _folder_lock(out):
        if _check_manifest(out, meta_n):
            manifest = {"format": _MANIFEST_FORMAT, "created_at": _now_iso(), "meta": meta_n}
            text = json.dumps(manifest, indent=1, sort_keys=True) + "\n"
            _atomic_write_text(out / MANIFEST, text)
        points_dir = out / POINTS_DIR
        points_dir.mkdir(exist_ok=True)

        done_records = _scan_finished(points_dir, keys, retry_failed)
        todo = [(k, p) for k, p in zip(keys, clean) if k not in done_records]
        skipped = len(done_records)
        total = len(keys)
        done = skipped
        if progress is not None:
            progress(done, total, None)

        def finish(record: dict) -> None:
            nonlocal done
            _write_record(points_dir, record)
            done_records[record["key"]] = record
            done += 1
            if progress is not None:
                progress(done, total, record)

        if todo:
            if scheduler == SERIAL:
                for _, point in todo:
                    finish(_run_point(task, point))
            else:
                _run_dask(task, todo, finish, scheduler, n_workers)

    records = [done_records[k] for k in keys]
    return SweepOutcome(
        records=records,
        computed=len(todo),
        skipped=skipped,
        failed=sum(r["status"] == "error" for r in records),
        wall_time_s=time.perf_counter() - t0,
    )


def _check_scheduler(scheduler: str | None) -> None:
    """Refuse a malformed or unreachable scheduler address before anything is written (a
    Client that fails to connect also hangs for a minute on garbage collection)."""
    if scheduler is None or scheduler == SERIAL:
        return
    from distributed.comm.addressing import get_address_host_port

    try:
        host, port = get_address_host_port(scheduler)
    except ValueError as exc:
        raise InputError(f"scheduler: {exc} (expected {SERIAL!r} or an address like "
                         "'tcp://host:port')") from None
    try:
        socket.create_connection((host, port), timeout=5.0).close()
    except OSError as exc:
        raise InputError(f"scheduler: cannot reach {scheduler} ({exc.strerror or exc})") from None


def dask_setup(worker: Any) -> None:
    """Preload of the LocalCluster's workers (run in each worker process's main thread): ignore
    SIGINT, which a terminal's Ctrl-C sends to the whole process group; the parent handles it.
    Backs up _workers_ignore_sigint for a worker process spawned by a thread that did not
    inherit the blocked signal."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _workers_ignore_sigint(start: Callable[[], Any]) -> Iterator[Any]:
    """Enter the context manager that ``start()`` returns (a LocalCluster) with SIGINT blocked
    while its worker processes are spawned: they inherit the blocked signal, so a Ctrl-C at a
    terminal (sent to the whole process group) reaches only this process, which cancels the
    work and closes the cluster, instead of killing every worker with a traceback. In this
    process the signal stays pending and takes effect once the cluster is up."""
    import signal
    import threading

    if (threading.current_thread() is not threading.main_thread()
            or not hasattr(signal, "pthread_sigmask")):
        with start() as cluster:
            yield cluster
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        cluster = start()
    except BaseException:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
        raise
    with cluster:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)  # a pending Ctrl-C raises here
        yield cluster


def _run_dask(
    task: Callable[[dict], dict],
    todo: list[tuple[str, dict]],
    finish: Callable[[dict], None],
    scheduler: str | None,
    n_workers: int,
) -> None:
    """Submit the points to Dask and ``finish`` each record as its future completes."""
    from distributed import Client, LocalCluster, as_completed

    with contextlib.ExitStack() as stack:
        quiet = stack.enter_context(_QuietOnInterrupt())
        if scheduler is None:
            cluster = stack.enter_context(_workers_ignore_sigint(lambda: LocalCluster(
                    n_workers=n_workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    # the scheduler's HTTP server (/health, /metrics) runs even without a
                    # dashboard and defaults to port 8787, warning if that is taken (e.g. by a
                    # second cluster); a free loopback port keeps it quiet and off the network
                    scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                    silence_logs=logging.ERROR,
                    preload=[__name__],  # dask_setup below: workers ignore Ctrl-C
                )
            ))
            client = stack.enter_context(Client(cluster, set_as_default=False))
        else:
            client = stack.enter_context(Client(scheduler, set_as_default=False))
        futures: dict[Any, dict] = {}

        def cancel_outstanding() -> None:
            if futures:  # interrupted or failed: do not leave work behind on a shared cluster
                with contextlib.suppress(Exception):  # must not mask the original exception
                    client.cancel(list(futures), force=True)

        stack.callback(cancel_outstanding)  # registered last, so it runs before client.close()
        token = uuid.uuid4().hex[:8]
        for key, point in todo:
            fut = client.submit(_run_point, task, point, key=f"sweep-{token}-{key}", pure=False)
            futures[fut] = point
        try:
            for fut in as_completed(list(futures), loop=client.loop):
                point = futures.pop(fut)
                try:
                    record = fut.result()
                except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker: the worker died on it
                    record = _lost_record(point, exc)
                fut.release()
                finish(record)
        except KeyboardInterrupt:
            if scheduler is None:
                quiet.arm()
                _stop_workers_now(cluster)
            raise


class _QuietOnInterrupt:
    """Entered first in _run_dask's ExitStack (so left last): once armed (Ctrl-C, the workers
    killed), Dask's loggers are silent while the cluster is torn down, since its comms report
    the killed workers' broken connections as tracebacks; their levels are restored on exit."""

    NAMES = ("distributed", "tornado", "asyncio")

    def __enter__(self):
        self.levels = None
        return self

    def arm(self) -> None:
        loggers = [logging.getLogger(name) for name in self.NAMES]
        self.levels = [lg.level for lg in loggers]
        for lg in loggers:
            lg.setLevel(logging.CRITICAL + 1)

    def __exit__(self, *exc):
        if self.levels is not None:
            for name, level in zip(self.NAMES, self.levels):
                logging.getLogger(name).setLevel(level)
        return False


def _stop_workers_now(cluster) -> None:
    """Kill the private LocalCluster's worker processes (SIGKILL), so that closing it after
    Ctrl-C does not wait for each busy worker to finish its point or for the nannies' grace
    periods (3-4.6 s measured with two workers; the finished points are already on disk, the
    points running are lost either way). Their nannies are told first not to restart them."""
    for nanny in list(getattr(cluster, "workers", {}).values()):
        with contextlib.suppress(Exception):
            nanny.auto_restart = False
            process = getattr(nanny, "process", None)
            pid = getattr(process, "pid", None)
            if pid:
                os.kill(pid, getattr(signal, "SIGKILL", signal.SIGTERM))
