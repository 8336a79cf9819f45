"""Damping and mesh convergence: why the undamped paper string's stick-slip answer moves with
the mesh, and how a stated damping model makes it converge (`dsfem converge`).

    python docs/tutorials/damping_converge.py [OUT_DIR]

Two mesh levels, 30 s runs and the lateral DOFs held (exact for a vertical string in
stick-slip) keep it to seconds; `make run` writes the four-level, 60 s tables into results/.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import dsfem  # noqa: E402
from dsfem.analysis.converge import converge  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="dsfem_"))

# 1. The damped example is the paper string plus laminar mud drag on the pipe and a
#    stiffness-proportional (Rayleigh beta) term for the losses that grow with frequency.
damped = dsfem.load(EXAMPLES / "khulief2007_damped.toml").config
print("damping:", damped.damping)

# 2. Refine every section 1x and 2x, the tolerance tightened tenfold per level, and compare the
#    stick-slip metrics of the last two levels: converged when each moved by less than 1 %.
result = converge(damped, levels=2, duration=30.0, window=10.0, lateral=False)
print(result.table())
result.write(out / "converge_damped")

# 3. The undamped paper string, the same two levels with DOPRI5 at one tolerance (as make run):
#    the velocity-weakening bit feeds the highest modes the mesh carries, so the answer moves.
paper = dsfem.load(EXAMPLES / "khulief2007.toml").config
undamped = converge(paper, levels=2, duration=30.0, window=10.0, lateral=False,
                    method="fast", tighten=1.0)
print(undamped.table())

assert result.verdict == "converged", result.reason
assert undamped.verdict == "not converged"
