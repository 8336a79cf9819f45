"""CPU time per call of the full model's force evaluation on the 2780-DOF whirl case
(examples/bha_whirl.toml, every section's elements times 8) at a random lateral state: the
element state terms by the closed-form kernels (Dynamics.state_kernels = True, iflags
F_STATE_KERNELS = 1) and by the fused quadrature loop (the default), interleaved in this
process, and the largest difference of the two force vectors on random states.

    .venv/bin/python bench/force_profile.py
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from dsfem.analysis.converge import refined
from dsfem.dynamics.integrate import Dynamics
from dsfem.dynamics.rhs import physical_forces
from dsfem.dynamics.system import F_STATE_KERNELS, N_DIAG, workspace_mc
from dsfem.model.assembly import ELEMENT_DOFS, add_state_terms, add_state_terms_fused
from dsfem.model.config import load_config
from dsfem.model.drillstring import Model

ROOT = Path(__file__).resolve().parents[1]


def main(calls: int = 3000, repeats: int = 3) -> None:
    model = Model(refined(load_config(ROOT / "examples" / "bha_whirl.toml"), 8))
    dyn = Dynamics(model)
    sys, ws, n = dyn.sys, dyn.ws, dyn.n
    p = model.half_bandwidth
    rng = np.random.default_rng(1)
    diag, cs = np.zeros(N_DIAG), np.zeros(8)
    worst = 0.0
    for _ in range(20):
        scale = 10.0 ** rng.uniform(-5.0, -1.0)
        e, ed = scale * rng.standard_normal(n), 10.0 * scale * rng.standard_normal(n)
        out = []
        for flag in (1, 0):
            sys.iflags[F_STATE_KERNELS] = flag
            f = np.zeros(n)
            physical_forces(0.3, e, ed, cs, sys, f, ws, diag)
            out.append((f, workspace_mc(sys, ws).copy()))
        worst = max(worst, np.max(np.abs(out[0][0] - out[1][0])) / np.max(np.abs(out[0][0])))
        assert np.array_equal(out[0][1], out[1][1])
    print(f"physical_forces, largest difference / largest entry over 20 states: {worst:.2e}")
    e, ed = 1e-3 * rng.standard_normal(n), 1e-2 * rng.standard_normal(n)
    f = np.zeros(n)
    mc = np.zeros((2 * p + 1, n))
    bufs = (np.empty(ELEMENT_DOFS), np.empty(ELEMENT_DOFS),
            np.empty((ELEMENT_DOFS, ELEMENT_DOFS)), np.empty(ELEMENT_DOFS))
    for rep in range(repeats):
        for flag, label in ((1, "closed-form kernels"), (0, "fused quadrature")):
            sys.iflags[F_STATE_KERNELS] = flag
            t0 = time.process_time()
            for _ in range(calls):
                physical_forces(0.3, e, ed, cs, sys, f, ws, diag)
            force = (time.process_time() - t0) / calls * 1e6
            fn = add_state_terms if flag else add_state_terms_fused
            t0 = time.process_time()
            for _ in range(calls):
                fn(model.mesh.props, model.dofmap, p, e, ed, True, True, mc, f, *bufs)
            terms = (time.process_time() - t0) / calls * 1e6
            print(f"repeat {rep}  {label:20s} physical_forces {force:6.1f} us   "
                  f"state terms {terms:6.1f} us")


if __name__ == "__main__":
    main()
