"""Sweep engine (dsfem.distributed.engine): Dask and serial runs, failure records, interrupt and resume."""

import csv
import json
import logging
import multiprocessing
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

distributed = pytest.importorskip("distributed")

from conftest import ROOT, demo_task  # noqa: E402
from dsfem.distributed.engine import (  # noqa: E402
    SERIAL,
    SweepOutcome,
    load_records,
    point_key,
    run_sweep,
    write_records_csv,
)


@pytest.fixture(scope="module")
def cluster_address():
    """One 2-worker loopback LocalCluster shared by the tests that pass ``scheduler=``."""
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},  # not port 8787: see sweep.py
        silence_logs=logging.ERROR,
    ) as cluster:
        yield cluster.scheduler_address


def _files(out_dir):
    return sorted(p.name for p in (out_dir / "points").glob("*.json"))


def _snapshot(out_dir):
    """{file name: (mtime_ns, bytes)} of the point records."""
    return {
        p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in (out_dir / "points").glob("*.json")
    }


def _grid(n, **extra):
    return [{"x": float(i), "y": 0.5, **extra} for i in range(n)]


def _children():
    return {p.pid for p in multiprocessing.active_children()}


# ---------------------------------------------------------------------------------------------


def test_point_key_is_stable_sorted_and_safe():
    assert point_key({"wob": 100000.0, "rpm": 110.0, "controller": "stiff"}) == (
        "controller=stiff_rpm=110_wob=100000"
    )
    assert point_key({"b": 0.1, "a": 2}) == point_key({"a": 2, "b": 0.1}) == "a=2_b=0.1"
    assert point_key({"x": 1 / 3}) == f"x={1 / 3!r}"
    # separators and unsafe characters are escaped, so different points keep different keys
    tricky = [{"a": "x_b=y", "b": "z"}, {"a": "x", "b": "y_b=z"}, {"a": "p/q r", "b": "é"}]
    keys = [point_key(p) for p in tricky]
    assert len(set(keys)) == 3
    for k in keys:
        assert all(c.isascii() and (c.isalnum() or c in "._-+=%") for c in k), k
    assert point_key({"wob_n": 4e4, "rpm_table": 60.0}) == "rpm_table=60_wob_n=40000"
    assert point_key({"c": "stiff_pi"}) == "c=stiff%5Fpi"
    # exhaustive over a nasty alphabet: same parameter names -> distinct points, distinct keys
    alphabet = ["a", "_", "=", "%", " "]
    words = [a + b for a in alphabet for b in alphabet] + alphabet
    names = [("a_", "_b"), ("a", "a_"), ("_", "__"), ("a=", "a")]
    for n1, n2 in names:
        keys = {point_key({n1: v1, n2: v2}) for v1 in words for v2 in words}
        assert len(keys) == len(words) ** 2, (n1, n2)
    long_key = point_key({"name": "v" * 500})
    assert len(long_key) <= 180 and "~" in long_key
    assert long_key != point_key({"name": "v" * 499})


def test_dask_sweep_every_point_once(cluster_address, tmp_path):
    out = tmp_path / "run"
    points = _grid(6)
    calls = []

    def progress(done, total, record):
        calls.append((done, total, record))
        if record is not None:  # written before progress is told
            assert (out / "points" / f"{record['key']}.json").exists()

    res = run_sweep(
        demo_task, points, out, meta={"grid": "x6"}, scheduler=cluster_address, progress=progress
    )
    assert isinstance(res, SweepOutcome)
    assert (res.computed, res.skipped, res.failed) == (6, 0, 0)
    assert [r["point"] for r in res.records] == points
    assert [r["key"] for r in res.records] == [point_key(p) for p in points]
    assert _files(out) == sorted(f"{point_key(p)}.json" for p in points)
    for p, r in zip(points, res.records):
        assert r["status"] == "ok" and r["error"] == ""
        assert r["metrics"] == {"value": 2.0 * p["x"] + 0.5}
        assert r["wall_time_s"] >= 0.0 and r["finished_at"]
        assert json.loads((out / "points" / f"{r['key']}.json").read_text()) == r
    workers = {r["worker"] for r in res.records}
    assert workers and all(w.startswith("tcp://127.0.0.1:") for w in workers)
    assert calls[0] == (0, 6, None)
    assert [c[0] for c in calls] == list(range(7)) and all(c[1] == 6 for c in calls)
    assert json.loads((out / "sweep.json").read_text())["meta"] == {"grid": "x6"}
    assert load_records(out) == sorted(res.records, key=lambda r: r["key"])


def test_default_local_cluster_is_started_and_closed(tmp_path):
    before = _children()
    points = _grid(4, sleep=0.2)
    res = run_sweep(demo_task, points, tmp_path / "run", n_workers=2)
    assert (res.computed, res.failed) == (4, 0)
    assert [r["metrics"]["value"] for r in res.records] == [2.0 * p["x"] + 0.5 for p in points]
    assert all(r["worker"].startswith("tcp://127.0.0.1:") for r in res.records)
    assert _children() == before  # the private cluster's worker processes are gone


def test_failing_point_becomes_error_record(cluster_address, tmp_path):
    points = [{"x": float(i), "fail": i == 3} for i in range(5)]
    res = run_sweep(demo_task, points, tmp_path / "run", scheduler=cluster_address)
    assert (res.computed, res.failed) == (5, 1)
    bad = res.records[3]
    assert bad["status"] == "error"
    assert bad["error"] == "RuntimeError: demo failure at x=3.0"
    assert bad["metrics"] == {}
    assert all(r["status"] == "ok" for i, r in enumerate(res.records) if i != 3)
    assert len(_files(tmp_path / "run")) == 5


def test_keyboard_interrupt_keeps_finished_points_and_resume_skips_them(tmp_path):
    out = tmp_path / "run"
    points = _grid(6, sleep=0.3)
    before = _children()

    def stop_after_two(done, total, record):
        if done >= 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(demo_task, points, out, meta={"m": 1}, n_workers=2, progress=stop_after_two)
    assert _children() == before
    first = _snapshot(out)
    assert 2 <= len(first) < 6
    finished_at = {r["key"]: r["finished_at"] for r in load_records(out)}

    res = run_sweep(demo_task, points, out, meta={"m": 1}, scheduler="serial")
    assert (res.skipped, res.computed) == (len(first), 6 - len(first))
    assert _files(out) == sorted(f"{point_key(p)}.json" for p in points)
    assert [r["point"] for r in res.records] == points
    after = _snapshot(out)
    assert {name: after[name] for name in first} == first  # earlier files untouched
    for r in res.records:
        if r["key"] in finished_at:
            assert r["finished_at"] == finished_at[r["key"]]


_CHILD = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, sys.argv[3])  # tests/, for conftest.demo_task (here and on the workers)
    from conftest import demo_task
    from dsfem.distributed.engine import run_sweep
    scheduler = None if sys.argv[2] == "local" else sys.argv[2]
    points = [{"x": float(i), "sleep": 0.25} for i in range(8)]
    run_sweep(demo_task, points, sys.argv[1], meta={"m": 1}, scheduler=scheduler, n_workers=2)
    """
)


@pytest.mark.parametrize("mode", ["serial", "local"])
def test_sigint_to_a_sweep_process_then_resume(mode, cluster_address, tmp_path):
    out = tmp_path / "run"
    # own session, so SIGINT can go to the whole process group, as Ctrl-C in a terminal does
    proc = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(out), mode, str(ROOT / "tests")],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 30.0
        while not (out / "points").is_dir() or not _files(out):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no point finished within 30 s"
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30.0)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode != 0
    assert b"KeyboardInterrupt" in err
    deadline = time.monotonic() + 10.0
    while True:  # nothing of the interrupted sweep is left running
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            break
        assert time.monotonic() < deadline, "processes of the interrupted sweep are still alive"
        time.sleep(0.05)
    assert not list((out / "points").glob(".*.tmp"))

    first = _snapshot(out)
    assert 1 <= len(first) < 8
    points = [{"x": float(i), "sleep": 0.25} for i in range(8)]
    res = run_sweep(demo_task, points, out, meta={"m": 1}, scheduler=cluster_address)
    assert (res.skipped, res.computed, res.failed) == (len(first), 8 - len(first), 0)
    assert _files(out) == sorted(f"{point_key(p)}.json" for p in points)
    after = _snapshot(out)
    assert {name: after[name] for name in first} == first


def test_meta_mismatch_is_rejected_before_anything_runs(tmp_path):
    out = tmp_path / "run"
    run_sweep(demo_task, _grid(2), out, meta={"hash": "abc", "grid": [1, 2]}, scheduler="serial")
    before = _snapshot(out)
    with pytest.raises(ValueError) as info:
        run_sweep(demo_task, _grid(3), out, meta={"hash": "abd", "grid": [1, 2]}, scheduler=SERIAL)
    msg = str(info.value)
    assert msg.startswith("out_dir: holds a sweep with different settings (")
    assert "hash" in msg and "grid" not in msg and msg.endswith("; use another folder")
    assert "\n" not in msg
    assert _snapshot(out) == before
    # same meta (also as a tuple, which JSON stores as a list) resumes; an extended grid is fine
    same = {"grid": (1, 2), "hash": "abc"}
    res = run_sweep(demo_task, _grid(3), out, meta=same, scheduler=SERIAL)
    assert (res.skipped, res.computed) == (2, 1)


def test_retry_failed_recomputes_only_error_records(cluster_address, tmp_path):
    out = tmp_path / "run"
    points = [{"x": float(i), "fail": i in (1, 4)} for i in range(5)]
    first = run_sweep(demo_task, points, out, scheduler=cluster_address)
    assert first.failed == 2
    again = run_sweep(demo_task, points, out, scheduler=cluster_address)
    assert (again.skipped, again.computed, again.failed) == (5, 0, 2)
    assert again.records == first.records
    retried = run_sweep(demo_task, points, out, scheduler=cluster_address, retry_failed=True)
    assert (retried.skipped, retried.computed, retried.failed) == (3, 2, 2)
    for i, (a, b) in enumerate(zip(first.records, retried.records)):
        if i in (1, 4):
            assert b["status"] == "error" and b["finished_at"] != a["finished_at"]
        else:
            assert b == a


def test_broken_record_and_stray_temp_file_are_recomputed(tmp_path):
    out = tmp_path / "run"
    points = _grid(3)
    run_sweep(demo_task, points, out, scheduler="serial")
    broken = out / "points" / f"{point_key(points[1])}.json"
    broken.write_text('{"key": "x=1_y=0.5", "sta')
    stray = out / "points" / f".{broken.name}.abc123.tmp"
    stray.write_text("{")
    res = run_sweep(demo_task, points, out, scheduler="serial")
    assert (res.skipped, res.computed) == (2, 1)
    assert not stray.exists()
    assert json.loads(broken.read_text())["metrics"] == {"value": 2.5}


def test_serial_and_dask_give_the_same_records(cluster_address, tmp_path):
    points = [{"x": float(i), "y": 0.25 * i, "fail": i == 2} for i in range(5)]
    ser = run_sweep(demo_task, points, tmp_path / "serial", scheduler="serial")
    dsk = run_sweep(demo_task, points, tmp_path / "dask", scheduler=cluster_address)
    fields = ("key", "point", "status", "error", "metrics")
    assert [{f: r[f] for f in fields} for r in ser.records] == [
        {f: r[f] for f in fields} for r in dsk.records
    ]
    assert {r["worker"] for r in ser.records} == {"local"}
    assert all(r["worker"].startswith("tcp://127.0.0.1:") for r in dsk.records)
    assert (ser.failed, dsk.failed) == (1, 1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"points": []}, r"^points: expected a non-empty list"),
        ({"points": "x=1"}, r"^points: expected a non-empty list"),
        ({"points": [{"x": 1.0}, 3]}, r"^points\[1\]: expected a dict"),
        ({"points": [{}]}, r"^points\[0\]: expected at least one parameter"),
        ({"points": [{"x": 1.0}, {"x": 2.0, "y": 1.0}]}, r"^points\[1\]: parameters .* differ"),
        ({"points": [{"x": 1.0}, {"x": 2.0}, {"x": 1.0}]}, r"^points\[2\]: duplicates points\[0\]"),
        ({"points": [{"x": [1, 2]}]}, r"^points\[0\]\['x'\]: expected a JSON scalar"),
        ({"points": [{"x": float("nan")}]}, r"^points\[0\]\['x'\]: expected a finite float"),
        ({"n_workers": 0}, r"^n_workers: expected an integer >= 1, got 0"),
        ({"n_workers": 1.5}, r"^n_workers: expected an integer >= 1"),
        ({"meta": {"f": object()}}, r"^meta: expected a JSON-serialisable dict"),
        ({"scheduler": ""}, r"^scheduler: expected None, 'serial' or an address"),
        ({"progress": 3}, r"^progress: expected a callable"),
    ],
)
def test_invalid_arguments_are_rejected(kwargs, match, tmp_path):
    args = {"points": _grid(2), "scheduler": "serial", **kwargs}
    with pytest.raises(ValueError, match=match) as info:
        run_sweep(demo_task, args.pop("points"), tmp_path / "run", **args)
    assert "\n" not in str(info.value)
    assert not (tmp_path / "run").exists()


def test_numpy_scalars_in_points_and_metrics_are_plain_json(tmp_path):
    np = pytest.importorskip("numpy")
    points = [{"x": np.float64(1.5), "n": np.int64(3)}]
    res = run_sweep(demo_task, points, tmp_path / "run", scheduler="serial")
    r = res.records[0]
    assert r["point"] == {"x": 1.5, "n": 3} and type(r["point"]["n"]) is int
    assert r["key"] == "n=3_x=1.5"


def test_write_records_csv(tmp_path):
    points = [{"x": float(i), "fail": i == 1} for i in range(3)]
    res = run_sweep(demo_task, points, tmp_path / "run", scheduler="serial")
    path = tmp_path / "table.csv"
    write_records_csv(res.records, path, ["value", "absent"])
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["fail", "x", "status", "error", "value", "absent"]
    assert rows[1] == ["False", "0.0", "ok", "", "0.0", ""]
    assert rows[2] == ["True", "1.0", "error", "RuntimeError: demo failure at x=1.0", "", ""]
    assert rows[3] == ["False", "2.0", "ok", "", "4.0", ""]
    assert not list(tmp_path.glob(".*.tmp"))
    with pytest.raises(ValueError, match="^metric_columns:"):
        write_records_csv(res.records, path, ["x"])
