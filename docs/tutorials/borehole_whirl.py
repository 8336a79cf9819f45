"""The borehole: the string at rest in a hole (side force, contact, buckling WOB), then its
dynamics with wall contact and a collar imbalance, and the whirl of the BHA
(`dsfem static`, `dsfem simulate` in a hole).

    python docs/tutorials/borehole_whirl.py [OUT_DIR]

10 s of simulation keeps it to seconds; `make run` simulates 60 s into results/bha_whirl/, and
`dsfem converge examples/bha_whirl.toml` says which lateral numbers are mesh-converged.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import dsfem  # noqa: E402
from dsfem.analysis.statics import static_state  # noqa: E402
from dsfem.analysis.stickslip import simulate  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="dsfem_"))

# The damped paper string in a 0.311 m hole inclined 2 degrees, a stabilizer 5 m above the
# bit and 20 kg m of imbalance on the collar.
model = dsfem.load(EXAMPLES / "bha_whirl.toml")

# 1. At rest: the string lies on the low side; the side force per length is w sin(alpha)
#    where it lies, and the buckling WOB is that of the string lying in the hole.
rest = static_state(model)
s = rest.summary()
print(f"hook load {s['hook_load_n'] / 1e3:.1f} kN, buckling WOB {s['buckling_wob_n'] / 1e3:.1f} kN")
print(f"{s['nodes_in_contact']} of {rest.node_x.size} nodes touch the wall at rest, largest "
      f"side force {s['max_side_force_n_per_m']:.1f} N/m")
rest.write(out / "static")

# 2. Dynamics: stick-slip at the bit, the imbalance rocking the BHA on the wall. simulate
#    reports the wall contact and, per monitored node (the stabilizer and the lowest laterally
#    free node unless [output] nodes says otherwise), the orbit and its whirl.
res = simulate(model, duration=10.0, window_s=5.0)
res.write(out / "bha_whirl")
lat = res.summary()["lateral"]
print(f"contact fraction {lat['contact_fraction']:.3f}, "
      f"peak side force {lat['max_contact_force_n'] / 1e3:.2f} kN, "
      f"impacts {lat['impacts_per_s']:.2f} /s")
for node in lat["nodes"].values():
    print(f"node {node['node']} at {node['depth_m']:.0f} m: orbit RMS "
          f"{node['orbit_rms_m'] * 1e3:.2f} mm, whirl {node['whirl']} "
          f"({node['whirl_frequency_hz']:+.2f} Hz), in contact {node['contact_fraction']:.0%}")


assert lat["contact_fraction"] > 0.5, "the BHA lies on the low side of the inclined hole"
