"""The top drive: a soft (impedance-matched) speed controller against a stiff one, the linear
stability of steady drilling, and an operating recommendation from stick-slip sweeps
(`dsfem stability`, `dsfem recommend`).

    python docs/tutorials/top_drive.py [OUT_DIR]

A 3 x 2 grid of 20 s simulations, run in this process (scheduler "serial"), keeps it to
seconds; `dsfem recommend` runs the same on a Dask cluster over any grid.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

import dsfem  # noqa: E402
from dsfem.analysis.severity import SweepSettings, recommend  # noqa: E402
from dsfem.analysis.stability import stability_map  # noqa: E402
from dsfem.analysis.stickslip import simulate  # noqa: E402
from dsfem.laws.control import tune, with_controller  # noqa: E402
from dsfem.model.drillstring import Model  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="dsfem_"))

# The paper string with a little stiffness-proportional damping (rayleigh_beta = 1e-3 s),
# turned by a top drive of 500 kg m^2 instead of a constant-speed table.
cfg = dsfem.load(EXAMPLES / "torque_feedback.toml").config

# 1. Gains: tuned from the string when the config gives none.
for name in ("stiff", "soft"):
    model = Model(with_controller(cfg, name))
    print(tune(model).describe())

# 2. Linear stability at the paper's point (100 kN, 110 rpm): the growth rate of the least
#    stable mode of steady drilling, negative = stable. No time simulation.
for name in ("stiff", "soft"):
    lin = stability_map(Model(with_controller(cfg, name)), wob=[100e3], rpm=[110.0])
    print(f"{name}: least stable mode grows at {lin.growth_rate[0, 0]:+.3f} /s")

# 3. The nonlinear answer from the paper's rest start: the stiff loop sticks and slips, the
#    soft one absorbs the torsional waves at the top.
ssi = {}
for name in ("stiff", "soft"):
    res = simulate(Model(with_controller(cfg, name)), duration=30.0, window_s=10.0)
    ssi[name] = res.metrics["ssi"]
    print(f"{name}: SSI {ssi[name]:.2f}, stick fraction {res.metrics['stick_fraction']:.3f}")

# 4. A recommendation: each controller swept over WOB x RPM (one simulation per point), the
#    stick-slip-free envelope, and the point of largest WOB x RPM inside it.
settings = SweepSettings(duration_s=20.0, window_s=8.0)
rec = recommend(cfg, ["stiff", "soft"], wob=np.array([60e3, 100e3, 140e3]),
                rpm=np.array([80.0, 160.0]), out_dir=out / "recommend", settings=settings,
                scheduler="serial")
for name, best in rec.best.items():
    where = ("none free" if best is None
             else f"{best['wob_n'] / 1e3:.0f} kN at {best['rpm']:.0f} rpm")
    print(f"{name}: recommended {where}")

assert ssi["soft"] < ssi["stiff"], "the soft controller damps the stick-slip"
