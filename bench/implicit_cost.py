"""Cost of the implicit integrator on the three cases of bench section 6, and where each step's time
goes.

    python bench/implicit_cost.py run OUT.npz      # the three runs: times, counters, states
    python bench/implicit_cost.py compare A.npz B.npz   # max |A − B| / peak per state array
    python bench/implicit_cost.py pieces            # µs per piece of a step, on real states
    python bench/implicit_cost.py block             # axial-torsional restriction vs the whole model

Cases (as bench/run.py section 6): the damped example with every section's elements × 8 (1148
DOF), 60 s; the undamped paper case, 60 s (what `dsfem simulate ... --duration 60` integrates);
the lateral transient (initial velocity, 20 s, bit off, rtol 1e-8 / atol 1e-11). Every time is
the best of `--repeats` runs after a warm-up; the states saved are the last run's.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

PAPER = ROOT / "examples" / "khulief2007.toml"
DAMPED = ROOT / "examples" / "khulief2007_damped.toml"


def _cases():
    import dsfem
    from dsfem.analysis.converge import refined
    from dsfem.analysis.transient import excitation
    from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
    from dsfem.model.drillstring import Model

    paper = dsfem.load(PAPER)
    damped8 = Model(refined(dsfem.load(DAMPED).config, 8))
    t60 = np.linspace(0.0, 60.0, 6001)
    e0, ed0, force = excitation(paper, "initial-velocity")
    t20 = np.linspace(0.0, 20.0, 4001)
    return {
        "damped_k8": (Dynamics(damped8, DynamicsOptions()), t60, None, None, 1e-5, 1e-7),
        "paper": (Dynamics(paper, DynamicsOptions()), t60, None, None, 1e-5, 1e-7),
        "transient": (Dynamics(paper, DynamicsOptions(bit=False, external_force=force)), t20,
                      e0, ed0, 1e-8, 1e-11),
    }


def run(out: str, repeats: int, only, ulps: int) -> None:
    """ulps: rtol moved by that many units in the last place, a round-off perturbation of the
    same code, to measure how far round-off alone moves each run's states (adaptive steps)."""
    arrays = {}
    for name, (dyn, t, e0, ed0, rtol, atol) in _cases().items():
        if only and name not in only:
            continue
        for _ in range(abs(ulps)):
            rtol = np.nextafter(rtol, np.inf if ulps > 0 else 0.0)
        dyn.run(t[:3], e0, ed0, method="implicit", rtol=rtol, atol=atol)
        best = np.inf
        for _ in range(repeats):
            r = dyn.run(t, e0, ed0, method="implicit", rtol=rtol, atol=atol)
            best = min(best, r.wall_time_s)
        st = r.stats
        print(f"{name:10s} n={r.n_dof:5d}  {best:6.3f} s  = {t[-1] / best:6.1f}x real time  "
              f"steps {st['steps']}  rejected {st['rejected']}  force evals {st['rhs_evaluations']}"
              f"  newton {st.get('newton_iterations')}  matrices {st.get('newton_matrices')}  "
              f"({1e6 * best / st['steps']:.1f} us/step)", flush=True)
        arrays[name + "_y"] = r.y
        arrays[name + "_diag"] = r.diagnostics
        arrays[name + "_s"] = np.array([best])
    np.savez(out, **arrays)


def compare(a: str, b: str) -> None:
    A, B = np.load(a), np.load(b)
    for key in A.files:
        if key.endswith("_s") or key not in B.files:
            continue
        x, y = A[key], B[key]
        ok = np.isfinite(x) & np.isfinite(y)
        # per column (DOF), relative to that column's peak; report the worst column
        peak = np.nanmax(np.where(ok, np.abs(x), 0.0), axis=0)
        d = np.where(ok, np.abs(x - y), 0.0).max(axis=0)
        rel = np.where(peak > 0, d / np.where(peak > 0, peak, 1.0), d)
        whole = d.max() / np.nanmax(np.abs(x))
        print(f"{key:18s} max|diff|/peak: whole array {whole:.2e}, worst column {rel.max():.2e}"
              f"  (finite rows equal: {bool(np.array_equal(np.isfinite(x), np.isfinite(y)))})")
    for key in A.files:
        if key.endswith("_s") and key in B.files:
            print(f"{key[:-2]:18s} time {A[key][0]:.3f} s -> {B[key][0]:.3f} s "
                  f"(ratio {A[key][0] / B[key][0]:.2f}x)")


def pieces(n_calls: int) -> None:
    """µs per call of each piece of a generalized-α step, at the state a 60 s run reaches."""
    from numba import njit

    from dsfem.dynamics.schemes.generalized_alpha import band_lu, band_lu_solve, element_scratch, newton_matrix
    from dsfem.dynamics.rhs import physical_forces
    from dsfem.dynamics.system import (D_HOLD, D_MOTOR, M_MASS, N_DIAG, W_SCALARS, WS_MC_ACTIVE,
                                       workspace, workspace_mc)
    from dsfem.model.assembly import band_matvec_add

    @njit
    def time_forces(sys, e, ed, cs, f, ws, diag, count):
        for _ in range(count):
            physical_forces(1.0, e, ed, cs, sys, f, ws, diag)

    @njit
    def time_matrix(sys, e, ed, acc, S, diag, ws, count):
        loc, loc_ed, loc_a, unit, buf, buf2 = element_scratch()
        for _ in range(count):
            newton_matrix(1.0, e, ed, acc, sys, 1e-3, 1e-6, S, loc, buf, diag[D_HOLD],
                          diag[D_MOTOR], loc_ed, loc_a, unit, buf2, workspace_mc(sys, ws),
                          ws[W_SCALARS, WS_MC_ACTIVE] != 0.0)

    @njit
    def time_lu(S, p, lu, count):
        for _ in range(count):
            band_lu(S, p, lu)

    @njit
    def time_solve(lu, p, b, count):
        for _ in range(count):
            band_lu_solve(lu, p, b)

    @njit
    def time_matvec(ab, x, r, count):
        for _ in range(count):
            band_matvec_add(ab, x, 1.0, r)

    def us(fn, *args):
        fn(*args, 10)
        t0 = time.perf_counter()
        fn(*args, n_calls)
        return 1e6 * (time.perf_counter() - t0) / n_calls

    for name, (dyn, t, e0, ed0, rtol, atol) in _cases().items():
        dyn.run(t[:3], e0, ed0, method="implicit", rtol=rtol, atol=atol)  # loads the cache
        r = dyn.run(t, e0, ed0, method="implicit", rtol=rtol, atol=atol)
        sys_ = dyn.sys
        n = r.n_dof
        y = r.y[-1]
        e, ed = y[:n].copy(), y[n:2 * n].copy()
        cs = np.zeros(2)
        p = (sys_.mats.shape[1] - 1) // 2
        ws = workspace(n, p)
        f = np.empty(n)
        diag = np.zeros(N_DIAG)
        S = np.empty((2 * p + 1, n))
        lu = np.empty((n, 2 * p + 1))
        acc = np.zeros(n)
        rv = np.zeros(n)
        tf = us(time_forces, sys_, e, ed, cs, f, ws, diag)
        tm = us(time_matrix, sys_, e, ed, acc, S, diag, ws)
        tl = us(time_lu, S, p, lu)
        tsolve = us(time_solve, lu, p, rv)
        tmv = us(time_matvec, sys_.mats[M_MASS], ed, rv)
        st = r.stats
        steps = st["steps"]
        per_step = (tf * st["rhs_evaluations"] + tm * st["newton_matrices"]
                    + tl * st["newton_matrices"] + (tsolve + tmv) * st["newton_iterations"]) / steps
        print(f"{name:10s} n={n:5d} p={p}: physical_forces {tf:7.2f} us, newton_matrix {tm:7.2f} us,"
              f" band_lu {tl:7.2f} us, solve {tsolve:6.2f} us, mass matvec {tmv:6.2f} us;"
              f" per step: {st['rhs_evaluations'] / steps:.2f} evals, "
              f"{st['newton_matrices'] / steps:.2f} matrices, {st['newton_iterations'] / steps:.2f}"
              f" solves -> pieces {per_step:.1f} us of {1e6 * r.wall_time_s / steps:.1f} us/step",
              flush=True)


def block(repeats: int) -> None:
    """The two stick-slip cases integrated on the axial-torsional DOFs alone (the default for a
    state on the axis, system.axial_torsional_restriction) and on every DOF, alternately in one
    process, best of `repeats`; the states must be equal to the bit."""
    from dsfem.dynamics.system import V_BENDING

    for name, (dyn, t, e0, ed0, rtol, atol) in _cases().items():
        if name == "transient":  # every element bends: it never applies
            continue
        dyn.run(t[:3], e0, ed0, method="implicit", rtol=rtol, atol=atol)
        best, ys = {}, {}
        for _ in range(repeats):
            for label, alone in (("restriction", True), ("whole", False)):
                dyn.axial_torsional_restriction = alone
                r = dyn.run(t, e0, ed0, method="implicit", rtol=rtol, atol=atol)
                best[label] = min(best.get(label, np.inf), r.wall_time_s)
                ys[label] = r.y
        dyn.axial_torsional_restriction = True
        kept = int(np.sum(dyn.sys.vecs[V_BENDING] == 0.0))
        print(f"{name:10s} n={r.n_dof:5d}: restriction ({kept} DOFs) "
              f"{best['restriction']:.3f} s, whole model {best['whole']:.3f} s, ratio "
              f"{best['whole'] / best['restriction']:.2f}x, {r.stats['steps']} steps, states equal "
              f"to the bit: {bool(np.array_equal(ys['restriction'], ys['whole']))}", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("run")
    a.add_argument("out")
    a.add_argument("--repeats", type=int, default=2)
    a.add_argument("--only", nargs="*", default=None)
    a.add_argument("--ulps", type=int, default=0, help="perturb rtol by this many ulps")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    pc = sub.add_parser("pieces")
    pc.add_argument("--calls", type=int, default=2000)
    bl = sub.add_parser("block")
    bl.add_argument("--repeats", type=int, default=4)
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if args.cmd == "run":
        run(args.out, args.repeats, args.only, args.ulps)
    elif args.cmd == "compare":
        compare(args.a, args.b)
    elif args.cmd == "block":
        block(args.repeats)
    else:
        pieces(args.calls)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
