"""Long runs that show progress and stop on Ctrl-C.

The compiled integration returns to Python after a step budget per chunk (CHUNK_WORK //
state size, a fraction of a second), continues from the state it reached, shows a progress line on a terminal, and on Ctrl-C stops, keeps what it computed and
reports solver_status = "interrupted" (exit 130 from the CLI, no traceback).
"""

import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import dsfem
from dsfem.dynamics import integrate
from dsfem.model.config import config_from_dict
from dsfem.dynamics.integrate import STATUS_INTERRUPTED, Dynamics, DynamicsOptions
from dsfem.model.drillstring import Model
from conftest import PAPER



def refined_paper_text(factor: int) -> str:
    """The paper case with `factor` times the elements: the explicit step falls as 1/l², so
    factor 4 runs about 1 simulated second per wall second (slow enough to interrupt)."""
    text = PAPER.read_text()
    return (text.replace("elements = 18", f"elements = {18 * factor}")
                .replace("elements = 6", f"elements = {6 * factor}"))


@pytest.fixture(scope="module")
def small_model():
    data = dsfem.load(PAPER).config.to_dict()
    data["sections"][0]["elements"] = 6
    data["sections"][1]["elements"] = 2
    return Model(config_from_dict(data), lateral=False)


def test_chunks_stopped_by_their_step_budget_continue_exactly(small_model, monkeypatch):
    """DOPRI5: a budget of 50 steps per chunk stops between output times; continuing from the
    state and step size reached gives the answer of a run in long chunks (each restart only
    forgets the step-size controller's memory of the last error, so the step count differs a
    little)."""
    dyn = Dynamics(small_model, DynamicsOptions())
    t = np.linspace(0.0, 3.0, 301)
    ref = dyn.run(t, method="fast", rtol=1e-9, atol=1e-12)
    calls = []
    monkeypatch.setattr(integrate, "CHUNK_WORK", 0)  # every chunk gets the minimum budget
    monkeypatch.setattr(integrate, "MIN_CHUNK_STEPS", 50)
    short = dyn.run(t, method="fast", rtol=1e-9, atol=1e-12,
                    progress=lambda a, b: calls.append(a))
    assert ref.ok and short.ok
    assert len(calls) >= short.stats["steps"] / 50 > 50  # many chunks, most ended mid-interval
    assert short.stats["steps"] == pytest.approx(ref.stats["steps"], rel=0.05)
    scale = np.abs(ref.y).max()
    assert np.abs(short.y - ref.y).max() < 1e-6 * scale


def test_implicit_chunks_continue_within_the_schemes_own_error(small_model, monkeypatch):
    """Generalized-α: its history (previous step, α-acceleration) carries over between chunks,
    but each chunk starts a fresh Newton matrix, so the iterates differ within the Newton
    tolerance. Continuing in 50-step chunks must stay well inside the scheme's own error against
    a tight DOPRI5 reference (it adds nothing the integrator's accuracy does not already allow)."""
    dyn = Dynamics(small_model, DynamicsOptions())
    t = np.linspace(0.0, 3.0, 301)
    exact = dyn.run(t, method="fast", rtol=1e-11, atol=1e-13)
    ref = dyn.run(t, method="implicit", rtol=1e-7, atol=1e-9)
    monkeypatch.setattr(integrate, "CHUNK_WORK", 0)
    monkeypatch.setattr(integrate, "MIN_CHUNK_STEPS", 50)
    short = dyn.run(t, method="implicit", rtol=1e-7, atol=1e-9)
    assert exact.ok and ref.ok and short.ok
    own_error = np.abs(ref.y - exact.y).max()
    assert np.abs(short.y - ref.y).max() < 0.1 * own_error


@pytest.mark.parametrize("method", ["implicit", "fast"])
def test_chunked_runs_are_reproducible(small_model, method):
    """The chunks end where the problem's step budget says, never where the wall clock does: the
    same run twice, with and without a progress callback, gives the same numbers bit for bit."""
    dyn = Dynamics(small_model, DynamicsOptions())
    t = np.linspace(0.0, 3.0, 301)
    a = dyn.run(t, method=method, rtol=1e-7, atol=1e-9)
    b = dyn.run(t, method=method, rtol=1e-7, atol=1e-9, progress=lambda *_: time.sleep(0.001))
    assert a.ok and b.ok and a.stats["steps"] == b.stats["steps"]
    assert np.array_equal(a.y, b.y)


def test_compiled_run_returns_to_python_about_every_half_second():
    """A run of several wall seconds calls progress every fraction of a second, well under one."""
    model = Model(config_from_dict(_toml_dict(refined_paper_text(4))), lateral=False)
    dyn = Dynamics(model, DynamicsOptions())
    stamps = []
    t = np.linspace(0.0, 4.0, 401)
    r = dyn.run(t, rtol=1e-7, atol=1e-9, progress=lambda a, b: stamps.append(time.perf_counter()))
    assert r.ok
    gaps = np.diff(stamps)
    assert r.wall_time_s > 1.0 and len(gaps) > 4
    assert np.median(gaps) < 0.5 and gaps.max() < 1.0, gaps


def test_interrupt_stops_and_keeps_the_computed_rows(small_model):
    """on_interrupt="stop": a SIGINT during the run returns the rows computed so far with
    status interrupted; the default raises KeyboardInterrupt."""
    dyn = Dynamics(small_model, DynamicsOptions())
    t = np.linspace(0.0, 20.0, 2001)
    calls = []

    def sigint_after_three_chunks(a, b):
        calls.append(a)
        if len(calls) == 3:
            os.kill(os.getpid(), signal.SIGINT)

    r = dyn.run(t, progress=sigint_after_three_chunks, on_interrupt="stop")
    assert r.status == STATUS_INTERRUPTED and r.message == "interrupted" and not r.ok
    assert len(calls) == 3
    done = np.isfinite(r.y[:, 0])
    assert 2 <= done.sum() < t.size and np.all(np.isnan(r.y[~done]))
    assert t[done][-1] <= r.stats["t_reached"] < t[~done][0]
    calls.clear()
    with pytest.raises(KeyboardInterrupt):
        dyn.run(t, progress=sigint_after_three_chunks)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handler restored


def _toml_dict(text):
    import tomllib

    return tomllib.loads(text)


def _read_until(fd, marker: bytes, timeout: float) -> bytes:
    buf, end = b"", time.monotonic() + timeout
    while marker not in buf and time.monotonic() < end:
        ready, _, _ = select.select([fd], [], [], 0.1)
        if ready:
            try:
                buf += os.read(fd, 4096)
            except OSError:
                break
    return buf


def test_sigint_stress_simulate_at_a_terminal_stops_within_2_s(tmp_path):
    """The stress test: `dsfem simulate` of a deliberately slow case at a terminal
    (stderr a pseudo-terminal, so the progress line shows), SIGINT a second into the
    integration: it stops within 2 s, exit 130, no traceback, and writes the rows it computed
    with solver_status = "interrupted"."""
    cfg = tmp_path / "slow.toml"
    cfg.write_text(refined_paper_text(4))
    out = tmp_path / "out"
    master, slave = os.openpty()
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.Popen([sys.executable, "-m", "dsfem.cli", "simulate", str(cfg),
                             "--duration", "30", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=slave, env=env)
    os.close(slave)
    try:
        seen = _read_until(master, b"ETA", 120.0)  # the progress line: the integration runs
        assert b"ETA" in seen and b"s/s" in seen, seen[-500:]
        time.sleep(1.0)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        stopped = time.monotonic() - sent
        err = seen + _read_until(master, b"\x00never", 1.0)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    text = err.decode(errors="replace")
    assert proc.returncode == 130, text[-800:]
    assert stopped < 2.0, stopped
    assert "Traceback" not in text and "interrupted at t =" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["solver_status"] == "interrupted"
    assert 0.1 < summary["t_reached_s"] < 30.0
    rows = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    assert rows.shape[0] >= 10 and np.all(np.isfinite(rows))
    assert rows[-1, 0] == pytest.approx(summary["duration_s"])
    assert rows[-1, 0] <= summary["t_reached_s"] + 1e-9


def test_transient_interrupted_writes_the_computed_part(tmp_path, monkeypatch, capsys):
    """dsfem transient: Ctrl-C during the full run writes timeseries.csv and summary.json with
    solver_status = "interrupted" (no figures, no reduced runs) and exits 130 in one line."""
    from dsfem.cli import main

    original = Dynamics.run
    chunks = []

    def run_with_sigint(self, t, *args, **kwargs):
        def progress(reached, end):
            chunks.append(reached)
            if len(chunks) == 3:
                os.kill(os.getpid(), signal.SIGINT)

        kwargs["progress"] = progress
        return original(self, t, *args, **kwargs)

    monkeypatch.setattr(Dynamics, "run", run_with_sigint)
    out = tmp_path / "tr"
    rc = main(["transient", str(PAPER), "--case", "initial-velocity", "--duration", "20",
               "--out", str(out)])
    assert rc == 130
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and "interrupted" in err[0] and "Traceback" not in err[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["solver_status"] == "interrupted" and summary["modes"] == []
    assert 0.0 < summary["t_reached_s"] < 20.0
    assert not list(out.glob("*.png"))
    rows = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1, ndmin=2)
    # only the computed rows, as simulate writes them: no NaN padding up to 20 s
    assert 2 <= rows.shape[0] < 20.0 / 0.005 and np.all(np.isfinite(rows))
    assert rows[-1, 0] <= summary["t_reached_s"] + 1e-9
