"""dsfem benchmarks: `make bench` (or `python bench/run.py`). See bench/README.md.

Prints a table and writes bench/out/results.json. Every speed is reported as a ratio against a
baseline or a target measured in this same run; repeats are interleaved and both the best and
the median are kept (the machine may be loaded by other processes).

    python bench/run.py                 # everything (about 5-8 minutes on 2 cores)
    python bench/run.py --quick         # shorter spans, fewer repeats (a smoke run, ~2 min)
    python bench/run.py --blas-threads default   # leave OpenBLAS/MKL threading alone
"""

from __future__ import annotations

import argparse
import os
import sys

# BLAS threading must be fixed before NumPy loads. Default: one thread (see bench/README.md:
# on a loaded 2-core machine a multi-threaded OpenBLAS spins and slows small dense solves by
# 5-15x, which would flatter dsfem against the NumPy baseline). `--blas-threads default` leaves
# it alone.
_BLAS_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _blas_threads_arg(argv) -> str:
    for i, a in enumerate(argv):
        if a == "--blas-threads" and i + 1 < len(argv):
            return argv[i + 1]
        if a.startswith("--blas-threads="):
            return a.split("=", 1)[1]
    return "1"


_BLAS = _blas_threads_arg(sys.argv[1:])
_BLAS_ENV_BEFORE = {v: os.environ.get(v) for v in _BLAS_VARS}
if _BLAS != "default":
    for _v in _BLAS_VARS:
        os.environ[_v] = _BLAS

import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from dsfem.io.results import json_default  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CASE = ROOT / "examples" / "khulief2007.toml"
sys.path.insert(0, str(HERE))

#: repeats of each implicit run of section 6's levels (best taken)
IMPLICIT_REPEATS = 3
RTOL_T, ATOL_T = 1e-8, 1e-11  # the explicit schemes' transient default (TRANSIENT_TOLERANCES)
T_TRANSIENT, DT_TRANSIENT = 20.0, 0.005
T_STICKSLIP = 60.0


def log(msg: str) -> None:
    print(f"[bench {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def summary(samples) -> dict:
    samples = [float(s) for s in samples]
    return {"best": min(samples), "median": statistics.median(samples), "samples": samples}


def ratio(a, b):
    return float(a) / float(b) if b else float("nan")


# ------------------------------------------------------------------------------------ machine
def machine() -> dict:
    import numba
    import scipy

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = None
    try:
        import sympy

        sympy_version = sympy.__version__
    except ImportError:
        sympy_version = None
    return {
        "cpu_model": cpu,
        "cores": os.cpu_count(),
        "cores_available": affinity,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "sympy": sympy_version,
        "blas_threads": _BLAS,
        "loadavg_start": list(os.getloadavg()),
    }


# ------------------------------------------------------------------------------------ 1. derive
def _compare_generated(tmp: Path) -> str:
    """'identical', 'kernels identical (inputs hash differs)' or 'differs' against generated/."""
    def strip(text: str) -> str:
        return "\n".join(line for line in text.splitlines() if "inputs sha256" not in line
                         and "inputs_sha256" not in line)

    exact, code = True, True
    for path in sorted(p for p in tmp.iterdir() if p.is_file()):
        ref = ROOT / "generated" / path.name
        new = path.read_text()
        old = ref.read_text() if ref.is_file() else ""
        exact &= new == old
        code &= strip(new) == strip(old)
    if exact:
        return "identical"
    return "kernels identical (inputs hash differs: derive/ changed since generated/ was written)" \
        if code else "differs"


def bench_derive(repeats: int) -> dict:
    walls, identical = [], None
    for i in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            proc = subprocess.run([sys.executable, str(ROOT / "derive" / "generate.py"), "--out", tmp],
                                  cwd=ROOT, capture_output=True, text=True)
            walls.append(time.perf_counter() - start)
            if proc.returncode != 0:
                raise RuntimeError(f"derive/generate.py failed:\n{proc.stderr}")
            if identical is None:
                identical = _compare_generated(Path(tmp))
        log(f"derive {i + 1}/{repeats}: {walls[-1]:.1f} s")
    s = summary(walls)
    return {"wall_s": s, "target_s": 120.0, "headroom": ratio(120.0, s["best"]),
            "met": s["best"] < 120.0, "output_identical_to_generated": identical}


# ------------------------------------------------------------------------------------ 2. modes
MODES_SNIPPET = f"import dsfem; dsfem.modes(dsfem.load({str(CASE)!r}), rpm=110)"
WARM_SNIPPET = f"""
import json, time, dsfem
dsfem.modes(dsfem.load({str(CASE)!r}), rpm=110)
w = []
for _ in range({{n}}):
    t0 = time.perf_counter(); dsfem.modes(dsfem.load({str(CASE)!r}), rpm=110); w.append(time.perf_counter() - t0)
print(json.dumps(w))
"""


def _subprocess_wall(code: str, env=None) -> float:
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"subprocess failed:\n{proc.stderr}")
    return wall


def bench_modes(repeats: int, cold_repeats: int) -> dict:
    import dsfem

    _subprocess_wall(MODES_SNIPPET)  # make sure the numba cache is populated (not timed)
    cached = []
    for i in range(repeats):
        cached.append(_subprocess_wall(MODES_SNIPPET))
        log(f"modes cold start, cache present {i + 1}/{repeats}: {cached[-1]:.2f} s")
    empty = []
    for i in range(cold_repeats):
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            empty.append(_subprocess_wall(MODES_SNIPPET, env))
        log(f"modes cold start, empty NUMBA_CACHE_DIR {i + 1}/{cold_repeats}: {empty[-1]:.1f} s")
    dsfem.modes(dsfem.load(CASE), rpm=110)  # warm this process
    warm, warm_modes_only = [], []
    for _ in range(max(5, repeats)):
        t0 = time.perf_counter()
        model = dsfem.load(CASE)
        t1 = time.perf_counter()
        dsfem.modes(model, rpm=110)
        t2 = time.perf_counter()
        warm.append(t2 - t0)
        warm_modes_only.append(t2 - t1)
    log(f"modes warm in-process: best {min(warm):.3f} s")
    out = {"cold_cached_s": summary(cached), "cold_empty_cache_s": summary(empty) if empty else None,
           "warm_s": summary(warm), "warm_modes_only_s": summary(warm_modes_only),
           "target_warm_s": 1.0}
    out["headroom"] = ratio(1.0, out["warm_s"]["best"])
    out["met"] = out["warm_s"]["best"] < 1.0
    if _BLAS != "default":  # the same warm measure with the BLAS threading left alone
        env = dict(os.environ)
        for v, val in _BLAS_ENV_BEFORE.items():
            if val is None:
                env.pop(v, None)
            else:
                env[v] = val
        proc = subprocess.run([sys.executable, "-c", WARM_SNIPPET.format(n=max(3, repeats))], cwd=ROOT,
                              capture_output=True, text=True, env=env)
        if proc.returncode == 0:
            out["warm_default_blas_threads_s"] = summary(json.loads(proc.stdout.strip().splitlines()[-1]))
            log(f"modes warm, default BLAS threads: best {out['warm_default_blas_threads_s']['best']:.3f} s")
    return out


# ------------------------------------------------------------------------------------ 3. transients
def bench_transients(repeats: int, duration: float) -> dict:
    import dsfem
    from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
    from dsfem.analysis.transient import excitation

    model = dsfem.load(CASE)
    e0, ed0, force = excitation(model, "initial-velocity")
    # as dsfem.analysis.transient.run_transient: both couplings on, bit law off, constant force (zero here)
    opts = DynamicsOptions(inertia_coupling=True, axial_bending=True, bit=False, external_force=force)
    t = np.linspace(0.0, duration, int(round(duration / DT_TRANSIENT)) + 1)
    obs = model.dof(3, "v")
    out = {"case": "initial-velocity (0.1 m/s lateral at node 10), bit law off, both couplings on",
           "duration_s": duration, "rtol": RTOL_T, "atol": ATOL_T, "scipy_method": "DOP853"}
    for label, modes, reps in (("full", None, repeats), ("reduced8", 8, max(10, 3 * repeats))):
        dyn = Dynamics(model, opts, modes=modes)
        for method in ("fast", "scipy"):  # warm-up (dispatch, cache load), not timed
            dyn.run(t[:3], e0, ed0, method=method, rtol=RTOL_T, atol=ATOL_T)
        walls = {"fast": [], "scipy": []}
        resp = {}
        for i in range(reps):
            for method in ("fast", "scipy"):
                r = dyn.run(t, e0, ed0, method=method, rtol=RTOL_T, atol=ATOL_T)
                if not r.ok:
                    raise RuntimeError(f"transient {label} {method}: {r.message}")
                walls[method].append(r.wall_time_s)
                resp[method] = r
            log(f"transient {label} {i + 1}/{reps}: fast {walls['fast'][-1]:.3f} s, "
                f"scipy {walls['scipy'][-1]:.3f} s")
        fast, sp = summary(walls["fast"]), summary(walls["scipy"])
        vf, vs = resp["fast"].e[:, obs], resp["scipy"].e[:, obs]
        rtf = duration / fast["best"]
        aim_rtf = 100.0 if modes is None else 10_000.0
        out[label] = {
            "dof": model.n_dof if modes is None else f"{modes} complex modes",
            "fast_s": fast, "scipy_s": sp,
            "fast_stats": resp["fast"].stats, "scipy_stats": resp["scipy"].stats,
            "us_per_rhs_fast": 1e6 * fast["best"] / resp["fast"].stats["rhs_evaluations"],
            "us_per_rhs_scipy": 1e6 * sp["best"] / resp["scipy"].stats["rhs_evaluations"],
            "speedup_scipy_over_fast": ratio(sp["best"], fast["best"]),
            "speedup_scipy_over_fast_median": ratio(sp["median"], fast["median"]),
            "real_time_factor": rtf,
            "real_time_factor_median": duration / fast["median"],
            "aim_speedup": 10.0, "met_speedup": ratio(sp["best"], fast["best"]) >= 10.0,
            "aim_real_time_factor": aim_rtf, "met_real_time_factor": rtf >= aim_rtf,
            "fast_vs_scipy_max_rel_diff_v_node3": float(np.max(np.abs(vf - vs)) / np.max(np.abs(vs))),
        }
    return out


# ------------------------------------------------------------------------------------ 4. stick-slip
def bench_stickslip(repeats: int, duration: float, span: float, baseline_repeats: int,
                    reduced_modes: int = 12) -> dict:
    import dsfem
    from baseline import METHOD, PlainFull, PlainReduced
    from dsfem.dynamics.integrate import Dynamics
    from dsfem.analysis.stickslip import simulate

    model = dsfem.load(CASE)
    out = {"duration_s": duration, "baseline_span_s": span, "baseline_method": METHOD,
           "rtol": 1e-7, "atol": 1e-9, "reduced_modes": reduced_modes}
    # DOPRI5 (method="fast") at its 1e-7 / 1e-9 as before the implicit default, so that this
    # section stays comparable; section 6 measures the implicit path
    simulate(model, 0.05, method="fast")  # warm-up
    simulate(model, 0.05, modes=reduced_modes, method="fast")
    for label, modes in (("full", None), ("reduced12", reduced_modes)):
        integ, total, res = [], [], None
        for i in range(repeats):
            t0 = time.perf_counter()
            res = simulate(model, duration, modes=modes, method="fast")
            total.append(time.perf_counter() - t0)
            integ.append(res.response.wall_time_s)
            if not res.response.ok:
                raise RuntimeError(f"stick-slip {label}: {res.response.message}")
            log(f"stick-slip {label} {duration:g} s {i + 1}/{repeats}: {total[-1]:.2f} s "
                f"(integration {integ[-1]:.2f} s)")
        integ_s, total_s = summary(integ), summary(total)
        out[label] = {
            "dof": model.n_dof if modes is None else f"{modes} complex modes (torsional+axial)",
            "integration_s": integ_s, "simulate_call_s": total_s, "stats": res.response.stats,
            "real_time_factor": duration / total_s["best"],
            "real_time_factor_median": duration / total_s["median"],
            "real_time_factor_integration_only": duration / integ_s["best"],
            "ssi": res.metrics.get("ssi"), "stick_fraction": res.metrics.get("stick_fraction"),
            "aim_real_time_factor": 100.0 if modes is None else None,
        }
        if modes is None:
            out[label]["met_real_time_factor"] = duration / total_s["best"] >= 100.0

    # --- the axial-torsional model (lateral DOFs held; exact for stick-slip), same 60 s
    from dsfem.model.drillstring import Model

    small = Model(model.config, lateral=False)
    simulate(small, 0.05, method="fast")
    walls, res = [], None
    for i in range(repeats):
        t0 = time.perf_counter()
        res = simulate(small, duration, method="fast")
        walls.append(time.perf_counter() - t0)
    s_small = summary(walls)
    out["full_no_lateral"] = {
        "dof": small.n_dof, "simulate_call_s": s_small, "stats": res.response.stats,
        "real_time_factor": duration / s_small["best"],
        "speedup_vs_full": ratio(out["full"]["simulate_call_s"]["best"], s_small["best"]),
        "ssi": res.metrics.get("ssi"), "ssi_full": out["full"]["ssi"],
    }
    log(f"stick-slip axial+torsional {duration:g} s: {s_small['best']:.2f} s")

    # --- baseline on a shorter span, dsfem on the same span, same process
    t = np.linspace(0.0, span, int(round(span / 0.01)) + 1)
    verify = t <= 2.0 + 1e-9
    for label, modes in (("full", None), ("reduced12", reduced_modes)):
        plain = PlainFull(model) if modes is None else PlainReduced(model, modes)
        plain.rhs(0.0, plain.initial_state())  # warm-up
        dsf, dsf_res = [], None
        for i in range(max(3, repeats)):
            dsf_res = simulate(model, span, modes=modes, method="fast")
            dsf.append(dsf_res.response.wall_time_s)
        base, sol = [], None
        for i in range(baseline_repeats):
            sol, wall = plain.solve(t, rtol=1e-7, atol=1e-9)
            base.append(wall)
            log(f"baseline {label} {span:g} s {i + 1}/{baseline_repeats}: {wall:.1f} s "
                f"({sol.nfev} rhs); dsfem same span {min(dsf):.3f} s")
        # same integrator (RK45) on dsfem's compiled right-hand side: isolates the equations
        dyn = Dynamics(model, modes=modes, families=("torsional", "axial") if modes else None)
        dyn.run(t[:3], method="scipy", rtol=1e-7, atol=1e-9, scipy_method=METHOD)
        sp_walls, sp_res = [], None
        for i in range(max(3, repeats)):
            sp_res = dyn.run(t, method="scipy", rtol=1e-7, atol=1e-9, scipy_method=METHOD)
            sp_walls.append(sp_res.wall_time_s)
        bit_plain = plain.bit_speed(sol.y.T)
        bit_fast = dsf_res.series["bit_speed_rad_s"]
        bit_sp = dyn.omega + sp_res.ed[:, model.bit_torsion_dof]
        base_s, dsf_s, sp_s = summary(base), summary(dsf), summary(sp_walls)
        per_s_base = base_s["best"] / span
        per_s_long = out[label]["integration_s"]["best"] / duration
        out[label]["baseline"] = {
            "wall_s": base_s, "rhs_evaluations": int(sol.nfev),
            "us_per_rhs": 1e6 * base_s["best"] / sol.nfev,
            "dsfem_same_span_s": dsf_s, "dsfem_same_span_stats": dsf_res.response.stats,
            "scipy_rk45_compiled_rhs_s": sp_s,
            "speedup_same_span": ratio(base_s["best"], dsf_s["best"]),
            "speedup_same_span_median": ratio(base_s["median"], dsf_s["median"]),
            "speedup_per_simulated_second_vs_long_run": ratio(per_s_base, per_s_long),
            "speedup_compiled_rhs_in_scipy_rk45": ratio(base_s["best"], sp_s["best"]),
            "baseline_real_time_factor": span / base_s["best"],
            "max_bit_speed_diff_2s_plain_vs_dsfem_rk45": float(np.max(np.abs(bit_plain - bit_sp)[verify])),
            "max_bit_speed_diff_2s_plain_vs_dsfem_fast": float(np.max(np.abs(bit_plain - bit_fast)[verify])),
            "max_bit_speed_diff_span_plain_vs_dsfem_fast": float(np.max(np.abs(bit_plain - bit_fast))),
            "aim_speedup": 10.0 if modes is None else None,
        }
        if modes is None:
            out[label]["baseline"]["met_speedup"] = ratio(base_s["best"], dsf_s["best"]) >= 10.0
    return out


# ------------------------------------------------------------------------------------ 6. implicit
DAMPED_CASE = ROOT / "examples" / "khulief2007_damped.toml"


def bench_implicit(duration: float, levels: int, span: float, transient_s: float) -> dict:
    """Issue 11's targets: generalized-α (the default) against DOPRI5 in the same run.

    Damped example at k = 1, 2, 4, 8 times the elements (full model), undamped paper case at
    k = 1, the plain baseline on the damped case, the whole `dsfem simulate` process, and the
    transient. The implicit runs of the levels: best of IMPLICIT_REPEATS (they are short; the
    first run of a process pays the first touch of its output array, ~55 MB at k = 4, which
    moved a single run by up to 1.35x); DOPRI5 one run (the long runs dominate the bench).
    Steps are exact, times noisy.
    """
    import dsfem
    from baseline import PlainFull
    from dsfem.analysis.converge import refined
    from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
    from dsfem.model.drillstring import Model
    from dsfem.analysis.stickslip import simulate
    from dsfem.analysis.transient import excitation

    out = {"duration_s": duration, "damped_case": DAMPED_CASE.name, "levels": []}
    damped = dsfem.load(DAMPED_CASE).config
    for i in range(levels):
        k = 2 ** i
        model = Model(refined(damped, k))
        row = {"k": k, "dof": model.n_dof}
        for method in ("implicit", "fast"):
            simulate(model, 0.05, method=method)  # warm-up
            walls = []
            for _ in range(IMPLICIT_REPEATS if method == "implicit" else 1):
                res = simulate(model, duration, method=method)
                walls.append(res.response.wall_time_s)
            if not res.response.ok:
                raise RuntimeError(f"implicit bench k={k} {method}: {res.response.message}")
            st = res.response.stats
            row[method] = {"integration_s": min(walls), "samples_s": walls, "steps": st["steps"],
                           "rejected": st["rejected"], "force_evaluations": st["rhs_evaluations"],
                           "peak_ratio": res.metrics["peak_ratio"],
                           "period_s": res.metrics["period_s"]}
            log(f"implicit bench damped k={k} ({model.n_dof} DOF) {method}: "
                f"{' '.join(f'{w:.3f}' for w in walls)} s, {st['steps']} steps")
        row["speedup_implicit_vs_dopri5"] = ratio(row["fast"]["integration_s"],
                                                  row["implicit"]["integration_s"])
        row["real_time_factor_implicit"] = duration / row["implicit"]["integration_s"]
        out["levels"].append(row)
    lv = out["levels"]
    growth = [ratio(b["implicit"]["integration_s"], a["implicit"]["integration_s"])
              for a, b in zip(lv[:-1], lv[1:])]
    out["implicit_time_growth_per_doubling"] = growth
    out["met_growth_le_2.3"] = bool(growth) and max(growth) <= 2.3
    out["met_real_time_100x_k1"] = lv[0]["real_time_factor_implicit"] >= 100.0
    if levels >= 4:
        out["met_real_time_20x_k8"] = lv[3]["real_time_factor_implicit"] >= 20.0

    # plain baseline (RK45, dense NumPy) on the damped case, short span, against the implicit
    model = Model(damped)
    t = np.linspace(0.0, span, int(round(span / 0.01)) + 1)
    plain = PlainFull(model)
    plain.rhs(0.0, plain.initial_state())
    sol, base_wall = plain.solve(t, rtol=1e-7, atol=1e-9)
    imp = simulate(model, span)
    out["baseline"] = {"span_s": span, "baseline_s": base_wall, "implicit_s": imp.response.wall_time_s,
                       "speedup": ratio(base_wall, imp.response.wall_time_s)}
    out["baseline"]["met_10x"] = out["baseline"]["speedup"] >= 10.0
    log(f"implicit bench baseline {span:g} s: {base_wall:.1f} s vs implicit "
        f"{imp.response.wall_time_s:.3f} s")

    # undamped paper case, k = 1, both at their default tolerances
    paper = dsfem.load(CASE)
    und = {}
    for method in ("implicit", "fast"):
        simulate(paper, 0.05, method=method)
        r = simulate(paper, duration, method=method)
        und[method] = {"integration_s": r.response.wall_time_s, "steps": r.response.stats["steps"],
                       "peak_ratio": r.metrics["peak_ratio"], "ssi": r.metrics["ssi"],
                       "period_s": r.metrics["period_s"]}
        log(f"implicit bench undamped paper {method}: {r.response.wall_time_s:.2f} s")
    und["ratio_implicit_over_dopri5"] = ratio(und["implicit"]["integration_s"],
                                              und["fast"]["integration_s"])
    und["met_no_slower"] = und["ratio_implicit_over_dopri5"] <= 1.0
    out["undamped_paper_k1"] = und

    # the whole process, numba cache warm (one untimed run first)
    cmd = [str(ROOT / ".venv" / "bin" / "dsfem"), "simulate", str(CASE), "--duration", "60", "--json"]
    if not Path(cmd[0]).exists():
        cmd = [sys.executable, "-m", "dsfem.cli"] + cmd[1:]
    subprocess.run(cmd, capture_output=True, check=True)
    walls = []
    for _ in range(2):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        walls.append(time.perf_counter() - t0)
    out["simulate_process_s"] = summary(walls)
    out["met_process_le_2s"] = min(walls) <= 2.0

    # transient: initial velocity, full 140 DOF, as run_transient: generalized-α at its transient
    # default (TRANSIENT_TOLERANCES) and at DOPRI5's 1e-8 / 1e-11, DOPRI5 at its default; each
    # against DOPRI5 at 1e-11 / 1e-14 (the RMS of v at node 3 over the run, relative)
    from dsfem.analysis.transient import TRANSIENT_TOLERANCES

    e0, ed0, force = excitation(paper, "initial-velocity")
    opts = DynamicsOptions(bit=False, external_force=force)
    dyn = Dynamics(paper, opts)
    tt = np.linspace(0.0, transient_s, int(round(transient_s / DT_TRANSIENT)) + 1)
    v3 = paper.dof(3, "v")
    ref = dyn.run(tt, e0, ed0, method="fast", rtol=1e-11, atol=1e-14).e[:, v3]
    rms_ref = float(np.sqrt(np.mean(ref ** 2)))
    tr = {}
    for label, method, tol in (("implicit", "implicit", TRANSIENT_TOLERANCES["generalized_alpha"]),
                               ("implicit_1e-8", "implicit", (RTOL_T, ATOL_T)),
                               ("fast", "fast", TRANSIENT_TOLERANCES["dopri5"])):
        dyn.run(tt[:3], e0, ed0, method=method)
        walls = []
        for _ in range(3):
            r = dyn.run(tt, e0, ed0, method=method, rtol=tol[0], atol=tol[1])
            walls.append(r.wall_time_s)
        v = r.e[:, v3]
        tr[label] = {"s": min(walls), "steps": r.stats["steps"], "rtol": tol[0], "atol": tol[1],
                     "real_time_factor": transient_s / min(walls),
                     "rms_error_v_node3": float(np.sqrt(np.mean((v - ref) ** 2)) / rms_ref)}
        log(f"implicit bench, transient {label}: {min(walls):.3f} s, {r.stats['steps']} steps, "
            f"error {tr[label]['rms_error_v_node3']:.1e}")
    out["transient"] = {"duration_s": transient_s, "runs": tr,
                        "implicit_s": tr["implicit"]["s"], "implicit_steps": tr["implicit"]["steps"],
                        "fast_s": tr["fast"]["s"], "fast_steps": tr["fast"]["steps"],
                        "real_time_factor_implicit": tr["implicit"]["real_time_factor"]}
    out["transient"]["met_100x"] = out["transient"]["real_time_factor_implicit"] >= 100.0
    return out


# ------------------------------------------------------------------------------------ reduced models
METRIC_KEYS = ("peak_ratio", "ssi", "period_s", "tob_mean_nm")


def _rhs_cost(dyn, y, n_calls: int = 20000) -> float:
    """Microseconds per compiled right-hand-side call, in a compiled loop (no dispatch)."""
    from numba import njit

    from dsfem.dynamics import rhs
    from dsfem.dynamics.system import N_DIAG

    @njit
    def loop(sys, y, out, ws, diag, count):
        for i in range(count):
            rhs.rhs(1e-3 * i, y, sys, out, ws, diag)

    out, diag = np.empty_like(y), np.zeros(N_DIAG)
    loop(dyn.sys, y, out, dyn.ws, diag, 10)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        loop(dyn.sys, y, out, dyn.ws, diag, n_calls)
        best = min(best, (time.perf_counter() - t0) / n_calls * 1e6)
    return best


def bench_reduced(repeats: int, duration_ss: float, duration_tr: float) -> dict:
    """Issue 12: what the reduced models cost and how close they stay to the full model."""
    import dsfem
    from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
    from dsfem.analysis.stickslip import reduction_error, simulate
    from dsfem.analysis.transient import excitation, run_transient

    out = {"stickslip": {}, "rhs_us": {}, "transient": {}, "transient_rms": {}, "integrators": {}}
    # --- stick-slip, damped case (the 1 % target) and the paper's undamped case
    for case_name, path in (("damped", DAMPED_CASE), ("paper", CASE)):
        model = dsfem.load(path)
        runs, full_best = {}, np.nan
        # the reduced model's default integrator is the exponential one (dsfem.dynamics.schemes.exponential);
        # the DOPRI5 rows (method "fast", rtol 1e-7) are the reference it replaced
        for label, modes, sc, method in (
                ("full", None, True, "implicit"),
                ("reduced12_dopri5", 12, True, "fast"),
                ("reduced12_no_static_dopri5", 12, False, "fast"),
                ("reduced12_exponential", 12, True, "implicit"),
                ("reduced12_no_static_exponential", 12, False, "implicit")):
            simulate(model, 0.05, modes=modes, static_correction=sc, method=method)  # warm-up
            integ, total, res = [], [], None
            for _ in range(repeats if method != "implicit" or modes is None else 5 * repeats):
                t0 = time.perf_counter()
                res = simulate(model, duration_ss, modes=modes, static_correction=sc,
                               method=method)
                total.append(time.perf_counter() - t0)
                integ.append(res.response.wall_time_s)
            if not res.response.ok:
                raise RuntimeError(f"reduced bench {case_name} {label}: {res.response.message}")
            runs[label] = res
            s_int = summary(integ)
            entry = {"integration_s": s_int, "simulate_call_s": summary(total),
                     "stats": res.response.stats,
                     "real_time_factor_integration": duration_ss / s_int["best"],
                     "us_per_rhs_in_run": 1e6 * s_int["best"] / res.response.stats["rhs_evaluations"],
                     "metrics": {k: res.metrics.get(k) for k in METRIC_KEYS},
                     "static_modes": res.response.static_modes}
            if modes is not None:
                err, each = reduction_error(runs["full"].metrics, res.metrics)
                entry.update({"reduction_error": err, "metric_errors": each,
                              "met_1_percent": err <= 0.01,
                              "met_10000x": duration_ss / s_int["best"] >= 10_000.0,
                              "speedup_vs_full_integration": ratio(full_best, s_int["best"])})
                ref = label.replace("_exponential", "_dopri5")
                if ref != label and ref in runs:
                    entry["speedup_vs_dopri5"] = ratio(
                        out["stickslip"][case_name][ref]["integration_s"]["best"], s_int["best"])
            else:
                full_best = s_int["best"]
            out["stickslip"].setdefault(case_name, {})[label] = entry
            log(f"reduced bench, stick-slip {case_name} {label}: integration {s_int['best']:.3f} s, "
                f"{res.response.stats['steps']} steps")
    # --- right-hand-side cost, local vs full projection, same state (from the damped run)
    model = dsfem.load(DAMPED_CASE)
    for label, kw, fam, opts in (
            ("stickslip12", {}, ("torsional", "axial"), DynamicsOptions()),
            ("transient8", {"load_patterns": [np.eye(model.n_dof)[model.dof(10, "v")]]}, None,
             DynamicsOptions(bit=False))):
        local = Dynamics(model, opts, modes=12 if fam else 8, families=fam, **kw)
        ref = Dynamics(model, opts, modes=12 if fam else 8, families=fam,
                       reduced_rhs="full_projection", **kw)
        e0, ed0 = (np.zeros(model.n_dof), np.zeros(model.n_dof)) if fam else excitation(model, "initial-velocity")[:2]
        y = local.run(np.linspace(0.0, 2.0, 3), e0, ed0).q[-1]
        a, b = _rhs_cost(local, y), _rhs_cost(ref, y)
        out["rhs_us"][label] = {"local": a, "full_projection": b, "ratio": ratio(b, a)}
        log(f"reduced bench, RHS {label}: local {a:.2f} us, full projection {b:.2f} us")
    # --- transient, 8 modes, 20 s (the section 3 set-up) with and without the static mode
    paper = dsfem.load(CASE)
    e0, ed0, force = excitation(paper, "initial-velocity")
    opts = DynamicsOptions(inertia_coupling=True, axial_bending=True, bit=False, external_force=force)
    t = np.linspace(0.0, duration_tr, int(round(duration_tr / DT_TRANSIENT)) + 1)
    pattern = np.zeros(paper.n_dof)
    pattern[paper.dof(10, "v")] = 1.0
    for label, sc in (("reduced8_static", True), ("reduced8_no_static", False)):
        dyn = Dynamics(paper, opts, modes=8, static_correction=sc, load_patterns=[pattern])
        dyn.run(t[:3], e0, ed0, rtol=RTOL_T, atol=ATOL_T)
        walls, r = [], None
        for _ in range(max(10, 3 * repeats)):
            r = dyn.run(t, e0, ed0, rtol=RTOL_T, atol=ATOL_T)
            walls.append(r.wall_time_s)
        w = summary(walls)
        out["transient"][label] = {"fast_s": w, "stats": r.stats,
                                   "real_time_factor": duration_tr / w["best"],
                                   "us_per_rhs": 1e6 * w["best"] / r.stats["rhs_evaluations"],
                                   "met_10000x": duration_tr / w["best"] >= 10_000.0}
        log(f"reduced bench, transient {label}: {w['best'] * 1e3:.1f} ms, {r.stats['steps']} steps")
    # --- transient RMS error at node 3, 10 s (as `make run`), 5 and 8 modes, with/without
    for case in ("initial-displacement", "initial-velocity", "constant-force"):
        for sc in (False, True):
            s_ = run_transient(paper, case, modes=(5, 8), duration=10.0, static_correction=sc).summary()
            out["transient_rms"][f"{case}/{'static' if sc else 'plain'}"] = s_["rms_error_reduced_vs_full"]
    # --- which integrator: DOPRI5 steps against the tolerance, and SciPy's implicit methods on
    # the same compiled reduced right-hand side (counts; their Python loop is not comparable in time)
    model = dsfem.load(DAMPED_CASE)
    dyn = Dynamics(model, DynamicsOptions(), modes=12, families=("torsional", "axial"))
    tt = np.linspace(0.0, duration_ss, int(round(duration_ss / 0.01)) + 1)
    for rtol in (1e-5, 1e-7, 1e-9):
        r = dyn.run(tt, rtol=rtol, atol=rtol * 1e-2, method="fast")
        out["integrators"][f"dopri5_rtol{rtol:g}"] = {"steps": r.stats["steps"],
                                                      "rhs_evaluations": r.stats["rhs_evaluations"],
                                                      "wall_s": r.wall_time_s}
    from scipy.integrate import solve_ivp

    y0 = np.zeros(dyn.state_size)
    for method in ("Radau", "LSODA"):
        t0 = time.perf_counter()
        sol = solve_ivp(dyn.rhs, (0.0, duration_ss), y0, method=method, t_eval=tt, rtol=1e-7, atol=1e-9)
        out["integrators"][f"scipy_{method}_rtol1e-07"] = {
            "rhs_evaluations": int(sol.nfev), "jacobians": int(sol.njev), "lu": int(sol.nlu),
            "wall_s": time.perf_counter() - t0, "ok": bool(sol.success)}
        log(f"reduced bench, scipy {method}: {sol.nfev} RHS, {sol.njev} Jacobians")
    return out


# ------------------------------------------------------------------------------------ sweeps
SWEEP_CASE = ROOT / "examples" / "torque_feedback.toml"


def _sweep_points(n: int, controller: str = "torque_feedback") -> list[dict]:
    wob = np.linspace(40e3, 200e3, max(1, int(np.ceil(np.sqrt(n)))))
    rpm = np.linspace(40.0, 200.0, max(1, int(np.ceil(n / wob.size))))
    pts = [{"wob_n": float(w), "rpm": float(r), "controller": controller} for w in wob for r in rpm]
    return pts[:n]


def bench_sweep(repeats: int, points: int, duration: float, scaling: tuple[int, ...]) -> dict:
    """Linear maps; sweep throughput, 2 local workers vs one process; cost against points."""
    import functools
    from dataclasses import asdict

    import dsfem
    from distributed import Client, LocalCluster

    from dsfem.distributed import engine
    from dsfem.laws.control import with_controller
    from dsfem.model.drillstring import Model
    from dsfem.analysis.severity import SweepSettings, point_task
    from dsfem.analysis.stability import stability_map

    out = {}
    cfg = dsfem.load(SWEEP_CASE).config
    wob, rpm = np.linspace(0.0, 250e3, 50), np.linspace(20.0, 220.0, 50)
    for label, ctrl in (("constant_speed", "constant_speed"), ("torque_feedback", "torque_feedback")):
        model = Model(with_controller(cfg, ctrl))
        stability_map(model, wob[:2], rpm[:2])  # warm-up
        walls = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            stability_map(model, wob, rpm)
            walls.append(time.perf_counter() - t0)
        s = summary(walls)
        out[f"stability_50x50_{label}_s"] = s
        out[f"stability_50x50_{label}_headroom_vs_10s"] = ratio(10.0, s["best"])
        log(f"stability 50x50 {label}: {s['best']:.2f} s")

    settings = SweepSettings(duration_s=duration, window_s=duration / 3, start="rest")
    task = functools.partial(point_task, config=cfg.to_dict(), settings=asdict(settings))
    pts = _sweep_points(points)
    task(pts[0])  # compile / load the numba cache in this process
    out["settings"] = {"points": points, "duration_s": duration, "case": SWEEP_CASE.name,
                       "controller": "torque_feedback", "start": "rest"}

    def run(scheduler, n, tag):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            res = engine.run_sweep(task, _sweep_points(n), Path(tmp) / "s", meta={"bench": tag},
                                   scheduler=scheduler, n_workers=2)
            wall = time.perf_counter() - t0
        if res.failed:
            raise RuntimeError(f"sweep bench ({tag}): {res.failed} points failed")
        return wall

    serial = [run("serial", points, "serial") for _ in range(repeats)]
    log(f"sweep {points} points serial: {min(serial):.1f} s")
    cold = [run(None, points, "local") for _ in range(max(1, repeats - 1))]
    log(f"sweep {points} points, new LocalCluster(2) each time: {min(cold):.1f} s")
    import logging

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=logging.ERROR,
                      scheduler_kwargs={"dashboard_address": "127.0.0.1:0"}) as cluster, \
            Client(cluster) as client:
        client.run(task, pts[0])  # workers load the numba cache once
        warm = [run(cluster.scheduler_address, points, "warm") for _ in range(repeats)]
        log(f"sweep {points} points on a running 2-worker cluster: {min(warm):.1f} s")
        scale = []
        for n in scaling:
            w = run(cluster.scheduler_address, n, f"scale{n}")
            scale.append({"points": n, "wall_s": w, "s_per_point": w / n})
            log(f"  scaling: {n} points {w:.1f} s")
    ser, cld, wrm = summary(serial), summary(cold), summary(warm)
    ns = np.array([x["points"] for x in scale], float)
    ws = np.array([x["wall_s"] for x in scale])
    slope, intercept = np.polyfit(ns, ws, 1)
    out.update({
        "serial_s": ser, "local_cluster_incl_startup_s": cld, "running_cluster_s": wrm,
        "throughput_serial_pts_per_s": points / ser["best"],
        "throughput_2_workers_pts_per_s": points / wrm["best"],
        "speedup_2_workers_vs_serial": ratio(ser["best"], wrm["best"]),
        "speedup_2_workers_incl_startup_vs_serial": ratio(ser["best"], cld["best"]),
        "scaling": scale, "scaling_fit_s_per_point": float(slope),
        "scaling_fit_fixed_s": float(intercept),
        "scaling_largest_over_smallest_per_point": scale[-1]["s_per_point"] / scale[0]["s_per_point"],
    })
    return out


# ------------------------------------------------------------------------------------ table
def _yes(flag) -> str:
    return "—" if flag is None else ("MET" if flag else "NOT MET")


def _t(s: dict) -> str:
    b, m = s["best"], s["median"]
    if b < 1:
        return f"{b * 1e3:8.1f} ms  (median {m * 1e3:.1f} ms)"
    return f"{b:8.2f} s   (median {m:.2f} s)"


def table(res: dict) -> str:
    L = []
    mc = res["machine"]
    L.append("dsfem benchmarks: best of N repeats (median in brackets); ratios from this one run")
    L.append(f"machine: {mc['cpu_model']}, {mc['cores']} cores ({mc['cores_available']} available), "
             f"load avg at start {mc['loadavg_start'][0]:.2f} / end {mc.get('loadavg_end', [float('nan')])[0]:.2f}")
    L.append(f"python {mc['python']}, numpy {mc['numpy']}, scipy {mc['scipy']}, numba {mc['numba']}, "
             f"sympy {mc['sympy']}; BLAS threads: {mc['blas_threads']}")
    L.append("")
    if "derive" in res:
        d = res["derive"]
        L.append("1. make derive (derive/generate.py into a temp folder, fresh interpreter)")
        L.append(f"   wall                      {_t(d['wall_s'])}   target < 120 s: "
                 f"{d['headroom']:.1f}x headroom  {_yes(d['met'])}")
        L.append(f"   output identical to generated/: {d['output_identical_to_generated']}")
        L.append("")
    if "modes" in res:
        m = res["modes"]
        L.append("2. dsfem modes, paper case, rpm 110 (load + complex modes)")
        L.append(f"   cold, NUMBA cache present {_t(m['cold_cached_s'])}   (fresh python -c, incl. interpreter)")
        if m.get("cold_empty_cache_s"):
            L.append(f"   cold, empty NUMBA cache   {_t(m['cold_empty_cache_s'])}   (true cold compile)")
        L.append(f"   warm, in-process          {_t(m['warm_s'])}   target < 1 s: "
                 f"{m['headroom']:.1f}x headroom  {_yes(m['met'])}")
        L.append(f"     of which modes()        {_t(m['warm_modes_only_s'])}")
        if "warm_default_blas_threads_s" in m:
            L.append(f"   warm, default BLAS threads{_t(m['warm_default_blas_threads_s'])}   (subprocess, info)")
        L.append("")
    if "transients" in res:
        tr = res["transients"]
        L.append(f"3. transients, {tr['case']}; {tr['duration_s']:g} s simulated, "
                 f"rtol {tr['rtol']:g}, atol {tr['atol']:g}; scipy = solve_ivp {tr['scipy_method']} on the same compiled RHS")
        for label in ("full", "reduced8"):
            x = tr[label]
            L.append(f"   {label} ({x['dof']}{' DOF' if label == 'full' else ''})")
            L.append(f"     fast                    {_t(x['fast_s'])}   {x['fast_stats']['steps']} steps, "
                     f"{x['fast_stats']['rhs_evaluations']} RHS, {x['us_per_rhs_fast']:.1f} us/RHS")
            L.append(f"     scipy                   {_t(x['scipy_s'])}   {x['scipy_stats']['rhs_evaluations']} RHS, "
                     f"{x['us_per_rhs_scipy']:.1f} us/RHS")
            L.append(f"     scipy/fast              {x['speedup_scipy_over_fast']:8.2f}x  (median {x['speedup_scipy_over_fast_median']:.2f}x)"
                     f"   aim >= 10x: {_yes(x['met_speedup'])}")
            L.append(f"     real-time factor        {x['real_time_factor']:8.1f}x  (median {x['real_time_factor_median']:.1f}x)"
                     f"   aim >= {x['aim_real_time_factor']:g}x: {_yes(x['met_real_time_factor'])}")
            L.append(f"     fast vs scipy, max |dv| node 3 / peak: {x['fast_vs_scipy_max_rel_diff_v_node3']:.1e}")
        L.append("")
    if "stickslip" in res:
        ss = res["stickslip"]
        L.append(f"4. stick-slip, paper case, {ss['duration_s']:g} s, all couplings, rtol {ss['rtol']:g}, atol {ss['atol']:g}")
        for label in ("full", "reduced12"):
            x = ss[label]
            b = x["baseline"]
            L.append(f"   {label} ({x['dof']}{' DOF' if label == 'full' else ''})")
            L.append(f"     simulate() {ss['duration_s']:g} s          {_t(x['simulate_call_s'])}   "
                     f"integration {x['integration_s']['best']:.2f} s, {x['stats']['steps']} steps")
            aim = f"   aim >= 100x: {_yes(x.get('met_real_time_factor'))}" if label == "full" else ""
            L.append(f"     real-time factor        {x['real_time_factor']:8.1f}x  (median {x['real_time_factor_median']:.1f}x; "
                     f"integration only {x['real_time_factor_integration_only']:.1f}x){aim}")
            L.append(f"     plain baseline, {ss['baseline_span_s']:g} s span (scipy {ss['baseline_method']}, dense NumPy, Python element loop):")
            L.append(f"       baseline              {_t(b['wall_s'])}   {b['rhs_evaluations']} RHS, {b['us_per_rhs']:.0f} us/RHS, "
                     f"{b['baseline_real_time_factor']:.2f}x real time")
            L.append(f"       dsfem, same span      {_t(b['dsfem_same_span_s'])}")
            L.append(f"       scipy RK45 + dsfem RHS{_t(b['scipy_rk45_compiled_rhs_s'])}   (info: compiled RHS, Python integrator)")
            aim = f"   aim >= 10x: {_yes(b.get('met_speedup'))}" if label == "full" else ""
            L.append(f"       baseline/dsfem        {b['speedup_same_span']:8.1f}x  (median {b['speedup_same_span_median']:.1f}x){aim}")
            L.append(f"       per simulated second, baseline span vs dsfem {ss['duration_s']:g} s run: "
                     f"{b['speedup_per_simulated_second_vs_long_run']:.1f}x")
            L.append(f"       check, max |bit speed diff| over 2 s: plain vs dsfem RHS both RK45 "
                     f"{b['max_bit_speed_diff_2s_plain_vs_dsfem_rk45']:.1e} rad/s; plain RK45 vs dsfem fast "
                     f"{b['max_bit_speed_diff_2s_plain_vs_dsfem_fast']:.1e} rad/s")
        x = ss["full_no_lateral"]
        L.append(f"   axial + torsional DOFs only ({x['dof']} DOF; lateral held, exact here)")
        L.append(f"     simulate() {ss['duration_s']:g} s          {_t(x['simulate_call_s'])}   "
                 f"{x['stats']['steps']} steps; real-time factor {x['real_time_factor']:.1f}x, "
                 f"{x['speedup_vs_full']:.2f}x the 140-DOF run; SSI {x['ssi']:.3f} (140 DOF: {x['ssi_full']:.3f})")
        L.append("")
    if "implicit" in res:
        im = res["implicit"]
        L.append(f"6. implicit integrator (generalized-alpha, default tolerances rtol 1e-5; best of "
                 f"{IMPLICIT_REPEATS}) vs DOPRI5 (rtol 1e-7; one run), {im['duration_s']:g} s, "
                 f"{im['damped_case']}, full model")
        L.append("    k   DOF | implicit s   steps | DOPRI5 s    steps | DOPRI5/impl | impl x real time"
                 " | peak ratio impl / DOPRI5")
        for row in im["levels"]:
            a, b = row["implicit"], row["fast"]
            L.append(f"   {row['k']:2d} {row['dof']:5d} | {a['integration_s']:9.2f} {a['steps']:7d} | "
                     f"{b['integration_s']:8.2f} {b['steps']:8d} | {row['speedup_implicit_vs_dopri5']:10.1f}x | "
                     f"{row['real_time_factor_implicit']:15.1f}x | {a['peak_ratio']:.4f} / {b['peak_ratio']:.4f}")
        L.append("   implicit time growth per doubling: "
                 + ", ".join(f"{g:.2f}x" for g in im["implicit_time_growth_per_doubling"])
                 + f"   aim <= 2.3x: {_yes(im['met_growth_le_2.3'])}")
        L.append(f"   k=1 >= 100x real time: {_yes(im['met_real_time_100x_k1'])}"
                 + (f"; k=8 >= 20x real time: {_yes(im['met_real_time_20x_k8'])}" if "met_real_time_20x_k8" in im else ""))
        b = im["baseline"]
        L.append(f"   plain baseline (RK45, dense NumPy), damped, {b['span_s']:g} s: {b['baseline_s']:.1f} s vs "
                 f"implicit {b['implicit_s']:.3f} s = {b['speedup']:.0f}x   aim >= 10x: {_yes(b['met_10x'])}")
        u = im["undamped_paper_k1"]
        L.append(f"   undamped paper case k=1: implicit {u['implicit']['integration_s']:.2f} s ({u['implicit']['steps']} steps, "
                 f"peak {u['implicit']['peak_ratio']:.3f}) vs DOPRI5 {u['fast']['integration_s']:.2f} s "
                 f"({u['fast']['steps']} steps, peak {u['fast']['peak_ratio']:.3f}): ratio "
                 f"{u['ratio_implicit_over_dopri5']:.2f}   aim <= 1: {_yes(u['met_no_slower'])}")
        L.append(f"   dsfem simulate paper --duration 60 --json, whole process: {_t(im['simulate_process_s'])}"
                 f"   aim <= 2 s: {_yes(im['met_process_le_2s'])}")
        tr = im["transient"]
        for label, x in tr["runs"].items():
            L.append(f"   transient initial velocity {tr['duration_s']:g} s, {label} (rtol {x['rtol']:.0e}): "
                     f"{x['s']:.3f} s ({x['steps']} steps) = {x['real_time_factor']:.0f}x real time; RMS "
                     f"error v node 3 against DOPRI5 1e-11: {x['rms_error_v_node3']:.1e}")
        L.append(f"   transient at the default (implicit): aim >= 100x: {_yes(tr['met_100x'])}")
    if "reduced" in res:
        rd = res["reduced"]
        L.append("7. reduced models: integration only, best of repeats; errors = max relative "
                 "difference of peak ratio, SSI, period, mean TOB against the full model")
        for case_name, runs in rd["stickslip"].items():
            for label, x in runs.items():
                st = x["stats"]
                err = (f"; error {x['reduction_error']:.2e} (1 %: {_yes(x['met_1_percent'])})"
                       if "reduction_error" in x else "")
                sp = (f", {x['speedup_vs_full_integration']:.1f}x the full model"
                      if "speedup_vs_full_integration" in x else "")
                if "speedup_vs_dopri5" in x:
                    sp += f", {x['speedup_vs_dopri5']:.1f}x DOPRI5"
                if "met_10000x" in x:
                    sp += f" (10 000x: {_yes(x['met_10000x'])})"
                L.append(f"   stick-slip {case_name:6s} {label:31s} {x['integration_s']['best']:8.4f} s  "
                         f"{st['steps']} steps, {st['rhs_evaluations']} RHS, {x['us_per_rhs_in_run']:.2f} us/RHS, "
                         f"{x['real_time_factor_integration']:.0f}x real time{sp}{err}")
        for label, x in rd["rhs_us"].items():
            L.append(f"   RHS {label}: local {x['local']:.2f} us, full projection {x['full_projection']:.2f} us "
                     f"({x['ratio']:.1f}x)")
        for label, x in rd["transient"].items():
            L.append(f"   transient 20 s {label}: {x['fast_s']['best'] * 1e3:.1f} ms, {x['stats']['steps']} steps, "
                     f"{x['us_per_rhs']:.2f} us/RHS, {x['real_time_factor']:.0f}x real time "
                     f"(aim 10 000x: {_yes(x['met_10000x'])})")
        for label, x in rd["transient_rms"].items():
            L.append(f"   transient RMS error node 3, 10 s, {label}: "
                     + ", ".join(f"{k} modes {v:.3f}" for k, v in x.items()))
        for label, x in rd["integrators"].items():
            L.append(f"   integrator {label}: " + ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
                                                        for k, v in x.items()))
        L.append("")
    if "sweep" in res:
        sw = res["sweep"]
        st = sw["settings"]
        L.append("5. stability maps and severity sweeps")
        for label in ("constant_speed", "torque_feedback"):
            L.append(f"   50 x 50 linear map, {label:16s}{_t(sw[f'stability_50x50_{label}_s'])}   "
                     f"target 'seconds' (< 10 s): {sw[f'stability_50x50_{label}_headroom_vs_10s']:.1f}x headroom")
        L.append(f"   sweep of {st['points']} points ({st['case']}, {st['duration_s']:g} s simulated each, axial + torsional DOFs)")
        L.append(f"     one process (serial)    {_t(sw['serial_s'])}   {sw['throughput_serial_pts_per_s']:.2f} points/s")
        L.append(f"     2 workers, running      {_t(sw['running_cluster_s'])}   {sw['throughput_2_workers_pts_per_s']:.2f} points/s"
                 f"   = {sw['speedup_2_workers_vs_serial']:.2f}x one process")
        L.append(f"     2 workers, new cluster  {_t(sw['local_cluster_incl_startup_s'])}   "
                 f"= {sw['speedup_2_workers_incl_startup_vs_serial']:.2f}x one process (cluster start-up included)")
        L.append("     cost against points (running cluster): "
                 + ", ".join(f"{x['points']}: {x['wall_s']:.1f} s" for x in sw["scaling"])
                 + f"; fit {sw['scaling_fit_s_per_point']:.2f} s/point + {sw['scaling_fit_fixed_s']:.2f} s; "
                 f"per-point cost largest/smallest {sw['scaling_largest_over_smallest_per_point']:.2f}")
        L.append("")
    if "borehole" in res:
        bh = res["borehole"]
        L.append(f"8. borehole: paper string, 0.311 m hole, stabilizer 5 m above the bit, "
                 f"110 rpm, {bh['duration_s']:g} s, full model")
        for label in ("stated_hole", "stated_no_hole", "imbalance_hole", "imbalance_no_hole"):
            x = bh[label]
            L.append(f"   {label:18s} {x['integration_s']:8.2f} s  {x['steps']} steps  {x['dof']} DOF  "
                     f"{x['real_time_factor']:7.1f}x real time  SSI {x['ssi']}  peak side force "
                     f"{x['max_contact_force_n']}  whirl {x['whirl']}")
        for label, x in bh["mesh"].items():
            L.append(f"   whirl example {label:12s} {x['dof']} DOF {x['integration_s']:6.2f} s: peak {x['peak_ratio']:.4f} "
                     f"SSI {x['ssi']:.4f}, impacts/s {x['impacts_per_s']}, peak side force "
                     f"{x['max_contact_force_n']}, orbit RMS mm {x['orbit_rms_mm']}, whirl {x['whirl']}")
        for label, x in bh["inclined_1s"].items():
            L.append(f"   inclined well, first 1 s, {label:22s} {x['integration_s']:6.2f} s  {x['steps']} steps  "
                     f"contact fraction {x['contact_fraction']:.2f}")
        L.append(f"   hole / no hole: stated {bh['stated_hole_over_no_hole']:.2f}x, with imbalance "
                 f"{bh['imbalance_hole_over_no_hole']:.2f}x   aim >= 10x real time (stated): "
                 f"{_yes(bh['met_10x_stated'])}")
        L.append("")
    if "wells" in res:
        we = res["wells"]
        L.append(f"9. real wells: soft-string torque and drag, {we['well_md_m']:.0f} m well, "
                 f"{we['stations']} stations")
        L.append(f"   four operations + profiles ({we['profile_points']} points)  {_t(we['soft_string_s'])}"
                 f"   aim < 0.1 s: {_yes(we['met_soft_0.1s'])}")
        L.append(f"   broomstick 4 frictions x 50 depths        {_t(we['broomstick_s'])}"
                 f"   aim < 2 s: {_yes(we['met_broomstick_2s'])}")
        L.append(f"   stiff string, {we['stiff_md_m']:.0f} m, {we['stiff_elements']} elements, four operations "
                 f"{_t(we['stiff_four_operations_s'])}   aim < 10 s: {_yes(we['met_stiff_10s'])}")
        L.append(f"   stiff with its buckling WOB {_t(we['stiff_with_buckling_s'])}: "
                 + (f"{we['buckling']['wob_n'] / 1e3:.1f} kN at {we['buckling']['md_m']:.0f} m"
                    if we["buckling"] else "none"))
        L.append("   stiff / soft hook load: " + ", ".join(f"{op} {v:.4f}" for op, v in
                                                        we["stiff_over_soft_hook_load"].items()))
        L.append("")
    if "rock" in res:
        ro = res["rock"]
        L.append(f"10. the regenerative bit, {ro['duration_s']:.0f} s on the damped string "
                 f"(full model, {ro['integrator']})")
        L.append(f"   paper law (khulief2007_damped)  {_t(ro['paper_s'])}   {ro['paper_steps']} steps")
        L.append(f"   regenerative (rgd_pdc)          {_t(ro['rgd_s'])}   {ro['rgd_steps']} steps")
        L.append(f"   ratio rgd / paper (best) {ro['ratio_best']:.2f}, (median) {ro['ratio_median']:.2f}"
                 f"   aim <= 1.5: {_yes(ro['met_1.5x'])}")
        L.append("")
    if "whirlspeed" in res:
        ws = res["whirlspeed"]
        L.append("11. a string on the wall: generalized-α's Newton on the wall against the old "
                 "iteration (same process, interleaved)")
        for name in ("bha_whirl_x8", "inclined_well"):
            x = ws[name]
            L.append(f"   {name:14s} {x['dof']} DOF, {x['duration_s']:g} s: old {_t(x['old_s'])} "
                     f"({x['real_time_factor_old']:.2f}x real time), new {_t(x['new_s'])} "
                     f"({x['real_time_factor_new']:.2f}x real time); old / new {x['speedup_best']:.2f} "
                     f"(best), {x['speedup_median']:.2f} (median)")
            L.append(f"     closed-form state kernels with the wall Newton {_t(x['kernels_s'])} "
                     f"({x['real_time_factor_kernels']:.2f}x real time); kernels / fused "
                     f"{x['speedup_fused_best']:.2f} (best)")
            for label in ("old", "kernels", "new"):
                c = x["counts"][label]
                L.append(f"     {label}: per simulated second {c['steps_per_s']:.0f} steps, "
                         f"{c['rejected_per_s']:.0f} rejected, {c['newton_iterations_per_s']:.0f} "
                         f"Newton iterations, {c['newton_matrices_per_s']:.0f} Newton matrices; "
                         f"SSI {c['ssi']:.5f}, peak side force {c['max_contact_force_n']:.1f} N")
        L.append(f"   aim >= 5x real time (8x whirl case): {_yes(ws['met_5x_bha_x8'])}; inclined well "
                 f">= 1x: {_yes(ws['met_1x_inclined'])}")
    if "fullwell" in res:
        fw = res["fullwell"]
        L.append(f"12. the full lateral model in a curved well, {fw['duration_s']:.0f} s from standstill "
                 f"({fw['dof']} DOF, {fw['integrator']})")
        L.append(f"   {fw['t_reached_s']:.1f} s simulated in {fw['wall_s']:.1f} s: "
                 f"{fw['real_time_factor']:.2f}x real time   aim >= 5x: {_yes(fw['met_5x'])}")
        L.append(f"   per simulated second: {fw['steps_per_s']:.0f} steps, "
                 f"{fw['newton_per_s']:.0f} Newton iterations, {fw['rejected_per_s']:.1f} rejected")
        L.append("")
    if "offbottom" in res:
        L += table_offbottom(res)
    L.append(f"total bench wall: {res['total_wall_s']:.0f} s")
    return "\n".join(L)


# ------------------------------------------------------------------------------- 8. borehole
BHA_CASE = ROOT / "examples" / "bha_whirl.toml"


def bench_borehole(duration: float) -> dict:
    """Issue 13: the paper string in a 0.311 m hole with a stabilizer 5 m above the bit, 110 rpm,
    full model, against the same run without the hole; as stated (no imbalance: the lateral
    state stays zero, so this is the cost of carrying the wall) and with the collar imbalance of
    examples/bha_whirl.toml (whirl and impacts)."""
    from dsfem.model.config import config_from_dict, load_config
    from dsfem.model.drillstring import Model
    from dsfem.analysis.stickslip import simulate

    base = load_config(BHA_CASE).to_dict()

    def variant(hole: bool, imbalance: bool):
        d = json.loads(json.dumps(base))
        if not imbalance or not hole:
            # the bench's case is the vertical hole (the example is inclined 2 degrees since the
            # lateral convergence study); a string without a wall is measured vertical too
            d["wellbore"]["inclination_deg"] = 0.0
        if not imbalance:
            d["sections"][1].pop("imbalance", None)
        if not hole:
            for sec in d["sections"]:
                sec.pop("hole_diameter", None)
            d.pop("stabilizers", None)
            d.pop("output", None)
        return Model(config_from_dict(d))

    out = {"duration_s": duration}
    for label, hole, imb in (("stated_hole", True, False), ("stated_no_hole", False, False),
                             ("imbalance_hole", True, True), ("imbalance_no_hole", False, True)):
        model = variant(hole, imb)
        simulate(model, 0.05, window_s=0.02)  # warm-up (compilation)
        res = simulate(model, duration, window_s=min(20.0, duration / 2))
        s = res.summary()
        out[label] = {"integration_s": res.response.wall_time_s, "steps": s["solver_steps"],
                      "dof": s["dof"], "real_time_factor": duration / res.response.wall_time_s,
                      "status": s["solver_status"], "ssi": s.get("ssi"),
                      "max_contact_force_n": s.get("max_contact_force_n"),
                      "whirl": s.get("whirl")}
        log(f"borehole bench {label}: {res.response.wall_time_s:.2f} s, {s['solver_steps']} steps")
    # are the lateral answers of the whirl example mesh- and tolerance-converged? (k = 2, rtol)
    from dsfem.analysis.converge import refined

    cfg = load_config(BHA_CASE)
    out["mesh"] = {}
    for label, model, rtol in (("k1", Model(cfg), None), ("k2", Model(refined(cfg, 2)), None),
                               ("k4", Model(refined(cfg, 4)), None),
                               ("k1_rtol1e-6", Model(cfg), 1e-6)):
        res = simulate(model, duration, window_s=min(20.0, duration / 2), rtol=rtol,
                       atol=None if rtol is None else 1e-2 * rtol)
        s = res.summary()
        out["mesh"][label] = {
            "dof": s["dof"], "integration_s": res.response.wall_time_s, "steps": s["solver_steps"],
            **{k: s.get(k) for k in ("peak_ratio", "ssi", "period_s", "impacts_per_s",
                                     "max_contact_force_n", "whirl", "whirl_frequency_hz")},
            "orbit_rms_mm": {n: None if e["orbit_rms_m"] is None else 1e3 * e["orbit_rms_m"]
                             for n, e in s["lateral"]["nodes"].items()}}
        log(f"borehole bench mesh {label}: {out['mesh'][label]}")
    # the inclined well lying on the wall: steps over its first second, as configured (damped)
    # and undamped, with and without wall friction (what sets its step count)
    incl = load_config(ROOT / "examples" / "inclined_well.toml").to_dict()
    out["inclined_1s"] = {}
    for label, damped, friction in (("damped", True, None), ("undamped", False, None),
                                    ("undamped_no_friction", False, 0.0)):
        d = json.loads(json.dumps(incl))
        if not damped:
            d.pop("damping", None)
        if friction is not None:
            d["wellbore"]["contact"]["friction"] = friction
        res = simulate(Model(config_from_dict(d)), 1.0, window_s=0.5)
        out["inclined_1s"][label] = {"integration_s": res.response.wall_time_s,
                                     "steps": res.response.stats["steps"],
                                     "contact_fraction": res.summary()["contact_fraction"]}
        log(f"borehole bench inclined {label}: {out['inclined_1s'][label]}")
    for case in ("stated", "imbalance"):
        a, b = out[f"{case}_hole"], out[f"{case}_no_hole"]
        out[f"{case}_hole_over_no_hole"] = ratio(a["integration_s"], b["integration_s"])
    out["met_10x_stated"] = out["stated_hole"]["real_time_factor"] >= 10.0
    return out


# ------------------------------------------------------------------------------- 9. real wells
def wells_case_config(depth: float = 5000.0, station_step: float = 30.0):
    """A 5000 m J-well surveyed every 30 m (vertical to 1000 m, build 3°/30 m to 70°,
    hold), with the drill string of examples/j_well.toml lengthened to the bit depth."""
    from dsfem.model.config import config_from_dict, load_config

    d = load_config(ROOT / "examples" / "j_well.toml").to_dict()
    md = np.append(np.arange(0.0, depth, station_step), depth)
    inc = np.clip((md - 1000.0) / 30.0 * 3.0, 0.0, 70.0)
    d["wellbore"]["stations"] = [[float(m), float(i), 45.0] for m, i in zip(md, inc)]
    d["wellbore"]["intervals"][-1]["to_md"] = depth
    d["sections"][0]["length"] = depth - d["sections"][1]["length"]
    d["sections"][0]["elements"] = int(d["sections"][0]["length"] // 20)
    return config_from_dict(d)


def bench_wells(repeats: int) -> dict:
    """Soft-string torque and drag of a 5000 m well (the four operations with their profiles
    every 10 m) against 0.1 s, its broomstick of 4 friction factors x 50 depths against 2 s, and
    the stiff string of examples/j_well.toml (3000 m, 300 elements) at rest against 10 s."""
    from dsfem.analysis.torque_drag import broomstick, torque_drag
    from dsfem.model.config import load_config

    cfg = wells_case_config()
    torque_drag(cfg)  # warm-up (numba cache load)
    td, bs = [], []
    depths = np.linspace(cfg.total_length / 50, cfg.total_length, 50)
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = torque_drag(cfg)
        td.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        broomstick(cfg, [0.1, 0.2, 0.3, 0.4], depths)
        bs.append(time.perf_counter() - t0)
    # the stiff string of examples/j_well.toml: 3000 m, 300 elements, the four operations at rest
    jw = load_config(ROOT / "examples" / "j_well.toml")
    stiff, buck = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        st = torque_drag(jw, model="stiff", buckling=False)
        stiff.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    with_buckling = torque_drag(jw, model="stiff")
    buck.append(time.perf_counter() - t0)
    soft_jw = torque_drag(jw)
    out = {"well_md_m": cfg.total_length, "stations": len(cfg.wellbore.stations),
           "soft_string_s": summary(td), "broomstick_s": summary(bs),
           "profile_points": len(res.md),
           "hook_load_pick_up_n": res.operations["pick_up"]["hook_load_n"],
           "met_soft_0.1s": min(td) < 0.1, "met_broomstick_2s": min(bs) < 2.0,
           "stiff_elements": jw.n_elements, "stiff_md_m": jw.total_length,
           "stiff_four_operations_s": summary(stiff), "met_stiff_10s": min(stiff) < 10.0,
           "stiff_with_buckling_s": summary(buck), "buckling": with_buckling.buckling,
           "stiff_over_soft_hook_load": {op: st.operations[op]["hook_load_n"]
                                         / soft_jw.operations[op]["hook_load_n"] for op in st.operations}}
    log(f"wells bench: soft {min(td) * 1e3:.1f} ms, broomstick {min(bs):.2f} s, stiff {min(stiff):.2f} s")
    return out


# ------------------------------------------------------------------------- 10. regenerative bit
RGD_CASE = ROOT / "examples" / "rgd_pdc.toml"
DAMPED_CASE = ROOT / "examples" / "khulief2007_damped.toml"


def bench_rock(repeats: int, duration: float) -> dict:
    """A `duration` s simulate() of the damped string with the regenerative PDC bit
    (examples/rgd_pdc.toml) against the same run with the paper's law
    (examples/khulief2007_damped.toml): full model, default integrator and tolerances, from
    rest; repeats interleaved, each ratio from this one process."""
    from dsfem.analysis.stickslip import simulate
    from dsfem.model.drillstring import load

    paper, rgd = load(DAMPED_CASE), load(RGD_CASE)
    simulate(paper, duration=1.0)  # warm-up: numba cache load
    simulate(rgd, duration=1.0)
    tp, tr = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        rp = simulate(paper, duration=duration)
        tp.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        rr = simulate(rgd, duration=duration)
        tr.append(time.perf_counter() - t0)
    best = min(tr) / min(tp)
    median = statistics.median(tr) / statistics.median(tp)
    out = {"duration_s": duration, "integrator": rr.response.stats["integrator"],
           "paper_s": summary(tp), "rgd_s": summary(tr),
           "paper_steps": rp.response.stats["steps"], "rgd_steps": rr.response.stats["steps"],
           "ratio_best": best, "ratio_median": median, "met_1.5x": best <= 1.5,
           "rgd_metrics": {k: rr.metrics.get(k) for k in ("peak_ratio", "ssi", "stick_fraction")}}
    log(f"rock bench: paper {min(tp):.2f} s, rgd {min(tr):.2f} s, ratio {best:.2f}")
    return out


# ------------------------------------------------------------------------------- 11. whirlspeed
def bench_whirlspeed(duration_bha: float, duration_inclined: float, repeats: int) -> dict:
    """A string on the wall, full lateral model, generalized-α at its default tolerance: the
    2780-DOF BHA whirl case (examples/bha_whirl.toml with every section's elements times 8) and
    examples/inclined_well.toml (lying on the wall of a 30° hole), each with generalized-α's
    Newton on the wall (the default) and with the old iteration (Dynamics.contact_newton =
    False: every step from ë_n to the Newton tolerance, the step changed on any decrease), the
    interleaved in this process; the counts per simulated second say where the cost goes. Three
    variants: "old" (the old iteration, the element state terms by the closed-form kernels:
    Dynamics.state_kernels = True), "kernels" (the wall Newton, the closed-form kernels) and
    "new" (the wall Newton, the fused state-term loop with the axial-bending force by
    quadrature, the default)."""
    from dsfem.analysis.converge import refined
    from dsfem.analysis.stickslip import simulate
    from dsfem.dynamics.integrate import Dynamics
    from dsfem.model.config import load_config
    from dsfem.model.drillstring import Model

    cases = {"bha_whirl_x8": (Model(refined(load_config(BHA_CASE), 8)), duration_bha),
             "inclined_well": (Model(load_config(ROOT / "examples" / "inclined_well.toml")),
                               duration_inclined)}
    out = {}
    try:
        for name, (model, duration) in cases.items():
            simulate(model, 0.05, window_s=0.02)  # warm-up (compilation)
            runs = {"old": [], "kernels": [], "new": []}
            counts = {}
            for _ in range(repeats):
                for label in ("old", "kernels", "new"):
                    Dynamics.contact_newton = label != "old"
                    Dynamics.state_kernels = label != "new"
                    res = simulate(model, duration, window_s=duration / 2)
                    runs[label].append(res.response.wall_time_s)
                    st = res.response.stats
                    s = res.summary()
                    counts[label] = {
                        **{f"{k}_per_s": st[k] / duration for k in
                           ("steps", "rejected", "rhs_evaluations", "newton_iterations",
                            "newton_matrices")},
                        "ssi": s.get("ssi"), "max_contact_force_n": s.get("max_contact_force_n"),
                        "impacts_per_s": s.get("impacts_per_s"),
                        "contact_fraction": s.get("contact_fraction")}
                    log(f"whirlspeed {name} {label}: {res.response.wall_time_s:.2f} s")
            old, new = summary(runs["old"]), summary(runs["new"])
            kern = summary(runs["kernels"])
            out[name] = {"dof": model.n_dof, "duration_s": duration, "old_s": old, "new_s": new,
                         "kernels_s": kern,
                         "real_time_factor_old": duration / old["best"],
                         "real_time_factor_kernels": duration / kern["best"],
                         "real_time_factor_new": duration / new["best"],
                         "speedup_best": ratio(old["best"], new["best"]),
                         "speedup_median": ratio(old["median"], new["median"]),
                         "speedup_fused_best": ratio(kern["best"], new["best"]),
                         "counts": counts}
    finally:
        Dynamics.contact_newton = True
        Dynamics.state_kernels = False
    out["met_5x_bha_x8"] = out["bha_whirl_x8"]["real_time_factor_new"] >= 5.0
    out["met_1x_inclined"] = out["inclined_well"]["real_time_factor_new"] >= 1.0
    return out


# ------------------------------------------------------------------------------ 12. fullwell
FULLWELL_CASE = ROOT / "tests" / "data" / "curved_offbottom.toml"


def bench_fullwell(duration: float) -> dict:
    """The full lateral model in a curved well (tests/data/curved_offbottom.toml: 2500 m,
    vertical to 1500 m, build 3°/30 m to 60°, hold; μs 0.3, μk 0.2; PI top drive; off bottom),
    `duration` s from standstill, default integrator: wall time against simulated time, steps
    and Newton iterations per simulated second (after a 1 s warm-up run: the numba cache)."""
    from dsfem.analysis.stickslip import simulate
    from dsfem.model.drillstring import load

    model = load(FULLWELL_CASE)
    simulate(model, duration=1.0, window_s=0.5, start="standstill")
    t0 = time.perf_counter()
    res = simulate(model, duration=duration, window_s=min(20.0, duration / 2), start="standstill")
    wall = time.perf_counter() - t0
    st = res.response.stats
    reached = float(st["t_reached"])
    out = {"duration_s": duration, "t_reached_s": reached, "wall_s": wall, "dof": model.n_dof,
           "real_time_factor": reached / wall, "integrator": st["integrator"],
           "steps_per_s": st["steps"] / reached, "newton_per_s": st["newton_iterations"] / reached,
           "rejected_per_s": st["rejected"] / reached, "status": res.response.message,
           "met_5x": reached / wall >= 5.0,
           "surface_torque_mean_nm": res.summary().get("surface_torque_mean_nm")}
    log(f"fullwell bench: {reached:.1f} s in {wall:.1f} s ({reached / wall:.2f}x real time), "
        f"{out['steps_per_s']:.0f} steps/s, {out['newton_per_s']:.0f} Newton/s")
    return out


# ------------------------------------------------------------------------------ 13. off bottom
OFFBOTTOM_CASE = ROOT / "examples" / "offbottom_well.toml"


def bench_offbottom(repeats: int, duration: float) -> dict:
    """`duration` s of examples/offbottom_well.toml from standstill with the held-lateral model
    (the default integrator and tolerances): wall time of the integration against real time,
    steps, rejected steps and Newton iterations per simulated second, and the surface-torque
    and stick metrics; repeats in this one process, the best and the median."""
    from dsfem.analysis.stickslip import simulate
    from dsfem.model.drillstring import load

    model = load(OFFBOTTOM_CASE)
    simulate(model, duration=1.0, window_s=0.5, start="standstill")  # warm-up: numba cache load
    walls, integration = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = simulate(model, duration=duration, window_s=min(20.0, duration / 2),
                       start="standstill")
        walls.append(time.perf_counter() - t0)
        integration.append(res.response.wall_time_s)
    st = res.response.stats
    s = res.summary()
    out = {"duration_s": duration, "dof": model.n_dof, "integrator": st["integrator"],
           "wall_s": summary(walls), "integration_s": summary(integration),
           "real_time_factor_best": duration / min(integration),
           "real_time_factor_median": duration / statistics.median(integration),
           "steps_per_s": st["steps"] / duration, "rejected_per_s": st["rejected"] / duration,
           "newton_per_s": st["newton_iterations"] / duration,
           "met_100x": duration / min(integration) >= 100.0,
           "metrics": {k: s.get(k) for k in ("surface_torque_mean_nm", "surface_torque_min_nm",
                                             "surface_torque_max_nm", "surface_torque_peak_nm",
                                             "stick_fraction", "period_s")},
           "held_wall": s.get("held_wall")}
    log(f"offbottom bench: {min(integration):.2f} s integration for {duration:g} s "
        f"({out['real_time_factor_best']:.1f}x real time)")
    return out


def table_offbottom(res: dict) -> list[str]:
    """The off-bottom section's lines of the bench table."""
    ob = res["offbottom"]
    return [f"13. off bottom from standstill, {ob['duration_s']:.0f} s of offbottom_well "
            f"(held lateral, {ob['dof']} DOF, {ob['integrator']})",
            f"   integration {_t(ob['integration_s'])}, whole simulate {_t(ob['wall_s'])}",
            f"   real-time factor (best) {ob['real_time_factor_best']:.1f}x, (median) "
            f"{ob['real_time_factor_median']:.1f}x   aim >= 100x: {_yes(ob['met_100x'])}",
            f"   per simulated second: {ob['steps_per_s']:.0f} steps, {ob['rejected_per_s']:.0f} "
            f"rejected, {ob['newton_per_s']:.0f} Newton iterations",
            ""]


# ------------------------------------------------------------------------------------ main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="shorter spans and fewer repeats (smoke run)")
    ap.add_argument("--repeats", type=int, default=None, help="repeats per measurement (default 3)")
    ap.add_argument("--baseline-span", type=float, default=None,
                    help="simulated seconds for the plain stick-slip baseline (default 5)")
    ap.add_argument("--only", nargs="+",
                    choices=("derive", "modes", "transients", "stickslip", "sweep", "implicit",
                             "reduced", "borehole", "wells", "rock", "whirlspeed", "fullwell", "offbottom"),
                    help="run only these sections")
    ap.add_argument("--blas-threads", default="1",
                    help="threads for OpenBLAS/MKL/OpenMP, set before NumPy loads; 'default' leaves them")
    ap.add_argument("--out", type=Path, default=HERE / "out" / "results.json")
    args = ap.parse_args(argv)
    repeats = args.repeats or (2 if args.quick else 3)
    span = args.baseline_span or (2.0 if args.quick else 5.0)
    only = set(args.only or ("derive", "modes", "transients", "stickslip", "sweep", "implicit",
                             "reduced", "borehole", "wells", "rock", "whirlspeed", "fullwell", "offbottom"))
    start = time.perf_counter()
    res = {"machine": machine(), "settings": {"repeats": repeats, "quick": args.quick}}
    log(f"machine: {res['machine']['cpu_model']}, {res['machine']['cores']} cores, "
        f"load {res['machine']['loadavg_start'][0]:.2f}")
    if "derive" in only:
        res["derive"] = bench_derive(1 if args.quick else 2)
    if "modes" in only:
        res["modes"] = bench_modes(repeats, 0 if args.quick else 2)
    if "transients" in only:
        res["transients"] = bench_transients(repeats, 5.0 if args.quick else T_TRANSIENT)
    if "stickslip" in only:
        res["stickslip"] = bench_stickslip(repeats, 10.0 if args.quick else T_STICKSLIP, span,
                                           1 if args.quick else 2)
    if "reduced" in only:
        res["reduced"] = bench_reduced(repeats, 10.0 if args.quick else T_STICKSLIP,
                                       5.0 if args.quick else T_TRANSIENT)
    if "sweep" in only:
        res["sweep"] = bench_sweep(repeats if not args.quick else 1, 4 if args.quick else 12,
                                   10.0 if args.quick else 30.0, (2, 4) if args.quick else (4, 8, 16, 32))
    if "implicit" in only:
        res["implicit"] = bench_implicit(10.0 if args.quick else T_STICKSLIP, 2 if args.quick else 4,
                                         span, 5.0 if args.quick else T_TRANSIENT)
    if "borehole" in only:
        res["borehole"] = bench_borehole(10.0 if args.quick else T_STICKSLIP)
    if "wells" in only:
        res["wells"] = bench_wells(repeats)
    if "rock" in only:
        res["rock"] = bench_rock(repeats, 10.0 if args.quick else T_STICKSLIP)
    if "whirlspeed" in only:
        res["whirlspeed"] = bench_whirlspeed(2.0 if args.quick else 10.0, 2.0 if args.quick else 10.0,
                                             1 if args.quick else 2)
    if "fullwell" in only:
        res["fullwell"] = bench_fullwell(2.0 if args.quick else 10.0)
    if "offbottom" in only:
        res["offbottom"] = bench_offbottom(min(repeats, 2), 10.0 if args.quick else T_STICKSLIP)
    res["machine"]["loadavg_end"] = list(os.getloadavg())
    res["total_wall_s"] = time.perf_counter() - start
    text = table(res)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    res["table"] = text
    args.out.write_text(json.dumps(res, indent=2, default=json_default) + "\n")
    print(f"\nwrote {args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
