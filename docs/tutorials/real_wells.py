"""Real wells: the J-well of examples/j_well.toml, its path, its torque and drag, the broomstick.

    python docs/tutorials/real_wells.py [OUT_DIR]

Runs in a few seconds (the first run compiles the soft-string kernel). With OUT_DIR it saves the
figures there.
"""

import sys
from pathlib import Path

import numpy as np

from dsfem.analysis.torque_drag import broomstick, torque_drag
from dsfem.analysis.wellpath import well_survey
from dsfem.io.plots import save
from dsfem.model.config import load_config

ROOT = Path(__file__).resolve().parents[2]
config = load_config(ROOT / "examples" / "j_well.toml")  # quantities such as "5 in" are now SI
print(f"drill pipe OD {config.sections[0].outer_diameter:.4f} m, "
      f"mud {config.environment.mud_density:.1f} kg/m^3")

# 1. The path: minimum curvature through the stations
survey = well_survey(config)
print(survey.table())
path = survey.path
print("at 1200 m MD: TVD %.2f m, inclination %.2f deg" % (path.position(1200.0)[0, 2],
                                                         np.degrees(path.inclination_at(1200.0)[0])))

# 2. Torque and drag of the four operations (soft string)
td = torque_drag(config)
for op, v in td.operations.items():
    print(f"{op:20s} hook load {v['hook_load_n'] / 1e3:7.1f} kN   "
          f"surface torque {v['surface_torque_nm'] / 1e3:6.2f} kN m")

# rotating off bottom there is no axial friction: the hook load is the buoyed weight x TVD
pipe, collar = config.sections
w_pipe, w_collar = ((s.material.density - config.environment.mud_density) * s.area * 9.81
                    for s in (pipe, collar))
tvd_collar_top, tvd_bit = path.position([pipe.length, config.total_length])[:, 2]
weight = w_pipe * tvd_collar_top + w_collar * (tvd_bit - tvd_collar_top)
print(f"buoyed weight x TVD: {weight / 1e3:.1f} kN")

# in the build the tension pulls the pipe to the high side, its weight to the low side
i = np.searchsorted(td.md, 1200.0)
print(f"side force at {td.md[i]:.0f} m: pick-up {td.side_force['pick_up'][i]:.0f} N/m, "
      f"slack-off {td.side_force['slack_off'][i]:.0f} N/m")

# the stiff string at rest in the curved hole (the config's 300 elements): within 1 % of the soft
# string where tension dominates
stiff = torque_drag(config, model="stiff", buckling=False)
for op in ("pick_up", "slack_off"):
    ratio = stiff.operations[op]["hook_load_n"] / td.operations[op]["hook_load_n"]
    print(f"{op}: stiff / soft hook load {ratio:.4f}")

# 3. The broomstick chart: hook load while tripping, four friction factors
bs = broomstick(config, [0.1, 0.2, 0.3, 0.4], np.linspace(100.0, 3000.0, 30))
print("pick-up at the bottom:", ", ".join(f"mu {f:g}: {bs.hook_load['pick_up'][j, -1] / 1e3:.0f} kN"
                                          for j, f in enumerate(bs.frictions)))

if len(sys.argv) > 1:
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    save(survey.plot(), out / "well_path.png")
    save(td.plot(), out / "torque_drag_profiles.png")
    save(bs.plot(), out / "broomstick.png")
    print(f"figures in {out}")
