"""The paper's case: the string of Khulief, Al-Sulaiman & Bashmal (2007), its modes, a lateral
transient with full and reduced models, and the self-excited stick-slip at the bit.

    python docs/tutorials/paper_case.py [OUT_DIR]

Short durations keep it to seconds; `make run` runs the full-length case (60 s) into results/.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no window

import dsfem  # noqa: E402
from dsfem.analysis.stickslip import simulate  # noqa: E402
from dsfem.analysis.transient import run_transient  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="dsfem_"))

# 1. The model: 1000 m of drill pipe over 200 m of collars, 24 elements, 140 free DOFs.
model = dsfem.load(EXAMPLES / "khulief2007.toml")
print(f"hook load {model.hook_load / 1e3:.1f} kN, "
      f"neutral point {model.neutral_point_height:.1f} m above the bit")

# 2. Modes at the table speed (110 rpm), labelled axial / lateral / torsional with their whirl.
modes = dsfem.modes(model, rpm=110, count=12)
print(modes.table())

# 3. A lateral transient: an initial lateral velocity at node 10, full model against 5- and
#    8-mode complex modal models (the static correction on, the default).
#    The error is the RMS of v at node 3 against the full run, relative to the full run's RMS.
transient = run_transient(model, "initial-velocity", modes=(5, 8), duration=5.0)
for k, err in transient.summary()["rms_error_reduced_vs_full"].items():
    print(f"{k} modes: RMS error at node 3 {err:.3f}")

# 4. Stick-slip: the velocity-weakening bit drives the string into a limit cycle.
#    60 s, metrics over the last 20 s, as make run (about a second of computing).
res = simulate(model, duration=60.0, window_s=20.0)
m = res.metrics
print(f"SSI {m['ssi']:.2f}, stick fraction {m['stick_fraction']:.3f}, "
      f"period {m['period_s']:.2f} s, peak bit speed {m['peak_ratio']:.2f} x table speed")
paths = res.write(out / "stickslip")
print("wrote", len(paths), "files to", out / "stickslip")

assert 1.5 < m["peak_ratio"] < 4.0, "the bit speed swings well above the table speed"
