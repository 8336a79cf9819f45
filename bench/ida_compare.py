"""Generalized-α (dsfem.dynamics.schemes.generalized_alpha) against SUNDIALS IDA (scikit-sundae, band solver) on the damped
example: same compiled forces, same tolerances, steps and wall time at k = 1, 2, 4, 8 times the
paper's elements. Run: .venv/bin/python bench/ida_compare.py [--duration S] [--levels N]
(needs `pip install scikit-sundae`; not a dependency of dsfem).

IDA integrates the first-order residual form F(t, y, y') = 0 with y interleaved per DOF,
y = [e_0, ė_0, e_1, ė_1, ...], so that the Jacobian is a band of half-width 2p + 1:
    F_e = e' − ė,    F_ė = (M0 + Mc(e)) ė' − f(t, e, ė)
with IDA's own band difference-quotient Jacobian (variable-order BDF, orders 1-5).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from dsfem.dynamics import rhs  # noqa: E402
from dsfem.dynamics import system  # noqa: E402
from dsfem.model.assembly import band_matvec_add  # noqa: E402
from dsfem.model.config import load_config  # noqa: E402
from dsfem.analysis.converge import refined  # noqa: E402
from dsfem.dynamics.integrate import Dynamics  # noqa: E402
from dsfem.model.drillstring import Model  # noqa: E402


@njit
def ida_residual(t, y, yp, res, sys, ws, e, ed, acc, f, diag, cs):
    n = e.shape[0]
    for i in range(n):
        e[i] = y[2 * i]
        ed[i] = y[2 * i + 1]
        acc[i] = yp[2 * i + 1]
    rhs.physical_forces(t, e, ed, cs, sys, f, ws, diag)
    for i in range(n):
        f[i] = -f[i]
    band_matvec_add(sys.mats[system.M_MASS], acc, 1.0, f)
    if ws[system.W_SCALARS, system.WS_MC_ACTIVE] != 0.0:
        band_matvec_add(system.workspace_mc(sys, ws), acc, 1.0, f)
    for i in range(n):
        res[2 * i] = yp[2 * i] - ed[i]
        res[2 * i + 1] = f[i]


def run_ida(dyn, t, rtol, atol):
    import sksundae

    n = dyn.n
    p = (dyn.sys.mats.shape[1] - 1) // 2
    bufs = [np.zeros(n) for _ in range(4)]
    diag = np.zeros(system.N_DIAG)
    cs = np.zeros(0)
    calls = [0]

    def resfn(tt, y, yp, res):
        calls[0] += 1
        ida_residual(tt, y, yp, res, dyn.sys, dyn.ws, *bufs, diag, cs)

    y0 = np.zeros(2 * n)
    yp0 = np.zeros(2 * n)
    acc0 = dyn.rhs(0.0, np.zeros(2 * n))[n:]
    yp0[1::2] = acc0
    band = 2 * p + 1
    solver = sksundae.ida.IDA(resfn, rtol=rtol, atol=atol, linsolver="band", lband=band,
                              uband=band, max_num_steps=10_000_000)
    resfn(0.0, y0, yp0, np.zeros(2 * n))
    start = time.perf_counter()
    sol = solver.solve(np.array([t[0], t[-1]]), y0, yp0)  # rows at IDA's own steps
    wall = time.perf_counter() - start
    bit = dyn.model.bit_torsion_dof
    speed = np.interp(t, sol.t, dyn.omega + sol.y[:, 2 * bit + 1])
    return sol, wall, calls[0], speed


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--levels", type=int, default=4)
    ap.add_argument("--rtol", type=float, default=1e-5)
    a = ap.parse_args(argv)
    base = load_config(ROOT / "examples" / "khulief2007_damped.toml")  # the bench's damped example
    t = np.linspace(0.0, a.duration, int(round(a.duration * 100)) + 1)
    print(f"damped example (mud drag + rayleigh_beta 1e-3), {a.duration:g} s, rtol {a.rtol:g}, atol {a.rtol * 1e-2:g}")
    print("k  DOF   | gen-alpha steps  time s  | IDA steps  residuals  time s | max |Δ bit speed| rad/s (IDA linearly interpolated)")
    for k in [2 ** i for i in range(a.levels)]:
        dyn = Dynamics(Model(refined(base, k)))
        dyn.run(t[:3], method="implicit")
        ga = dyn.run(t, method="implicit", rtol=a.rtol, atol=a.rtol * 1e-2)
        sol, wall, calls, bit_ida = run_ida(dyn, t, a.rtol, a.rtol * 1e-2)
        info = sol.t.size - 1
        diff = np.nanmax(np.abs(bit_ida - ga.diagnostics[:, 2]))
        print(f"{k}  {dyn.n:4d}  | {ga.stats['steps']:8d}  {ga.wall_time_s:8.2f}  | "
              f"{str(info):>9}  {calls:9d}  {wall:7.2f} | {diff:.2e}  ({sol.message})", flush=True)


if __name__ == "__main__":
    main()
