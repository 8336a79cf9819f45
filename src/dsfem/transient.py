"""Transient response to lateral excitation (the paper's §4.1-4.2, Figs 3-11).

Cases, all lateral (v, the Y direction) at paper node 10, the middle of the drill pipe:
  initial-displacement  the static deflection e0 = K⁻¹F under a lateral force F at node 10
  initial-velocity      a lateral velocity V0 at node 10 (an impulse), e = 0
  constant-force        a constant lateral force F at node 10 applied at t = 0 from rest

The full model has every coupling on (inertia, axial-bending, gyroscopic at the table speed);
the bit law is off (constant W0, no torque), so any axial or torsional motion is caused by the
lateral motion alone. Reduced models retain the lowest complex modes of the whole model (the
paper's choice: "the first five modes"), which for this string are all lateral.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .integrate import Dynamics, DynamicsOptions
from .stickslip import _json_number, write_csv

CASES = ("initial-displacement", "initial-velocity", "constant-force")
DEFAULT_FORCE_N = 100.0  # N: about 5 cm static deflection at node 10 of the paper string
DEFAULT_VELOCITY_M_S = 0.1


@dataclass
class TransientResult:
    case: str
    series: dict[str, np.ndarray]
    reduced_modes: tuple[int, ...]
    observe_node: int
    excite_node: int
    summary_data: dict = field(default_factory=dict)

    def summary(self) -> dict:
        return self.summary_data

    def plot(self, out_dir=None) -> dict:
        from .plots import plot_transient

        return plot_transient(self, out_dir)

    def columns(self):
        cols = [("t_s", "s", "time"),
                ("lateral_full_m", "m", f"lateral displacement v at node {self.observe_node}, full order")]
        cols += [(f"lateral_reduced{k}_m", "m", f"v at node {self.observe_node}, reduced, {k} modes")
                 for k in self.reduced_modes]
        cols += [("axial_full_m", "m", "axial bit displacement u, full order"),
                 ("torsion_full_rad", "rad", "bit twist φ relative to the table, full order"),
                 ("lateral_excited_node_m", "m", f"v at node {self.excite_node}, full order")]
        return cols

    def write(self, out_dir) -> dict[str, Path]:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = {"timeseries": out / "timeseries.csv", "summary": out / "summary.json"}
        write_csv(paths["timeseries"], self.series, self.columns())
        paths["summary"].write_text(json.dumps(self.summary(), indent=2) + "\n")
        paths.update(self.plot(out))
        return paths


def excitation(model, case: str, amplitude: float | None = None, node: int = 10):
    """(e0, ė0, constant force) on the free DOFs for one of CASES."""
    if case not in CASES:
        raise ValueError(f"case = {case!r}: must be one of {', '.join(CASES)}")
    k = model.dof(node, "v")
    if k < 0:
        raise ValueError(f"node {node}: its lateral DOF v is fixed by the boundary conditions")
    n = model.n_dof
    e0, ed0, force = np.zeros(n), np.zeros(n), np.zeros(n)
    if case == "initial-velocity":
        ed0[k] = DEFAULT_VELOCITY_M_S if amplitude is None else amplitude
    else:
        f = np.zeros(n)
        f[k] = DEFAULT_FORCE_N if amplitude is None else amplitude
        if case == "initial-displacement":
            e0 = np.linalg.solve(model.stiffness, f)
        else:
            force = f
    return e0, ed0, force


#: default output step of the transient time series, s
DT_OUT = 0.005


def run_transient(model, case: str, modes=(5, 8), duration: float = 10.0, dt_out: float = DT_OUT,
                  amplitude: float | None = None, excite_node: int = 10, observe_node: int = 3,
                  rtol: float = 1e-8, atol: float = 1e-11, method: str = "implicit",
                  options: DynamicsOptions | None = None) -> TransientResult:
    from .model import Model
    from .stickslip import _seconds

    if not isinstance(model, Model):
        raise TypeError(f"model: expected a dsfem Model (dsfem.load), got {type(model).__name__}")
    duration = _seconds(duration, "duration")
    dt_out = _seconds(dt_out, "dt_out")
    if dt_out > duration:
        raise ValueError(f"duration = {duration:g}: must be at least dt_out = {dt_out:g} s (the "
                         "output step)")
    model.check_buckling()  # past buckling the model has no valid state (REFERENCE §12)
    modes = tuple(int(k) for k in modes)
    e0, ed0, force = excitation(model, case, amplitude, excite_node)
    base = options or DynamicsOptions(bit=False)
    opts = DynamicsOptions(inertia_coupling=base.inertia_coupling, axial_bending=base.axial_bending,
                           bit=base.bit, rpm=base.rpm, external_force=force)
    t = np.linspace(0.0, duration, int(round(duration / dt_out)) + 1)
    full = Dynamics(model, opts).run(t, e0, ed0, method=method, rtol=rtol, atol=atol)
    obs = model.dof(observe_node, "v")
    bit_u, bit_phi = model.bit_axial_dof, model.bit_torsion_dof
    series = {"t_s": t, "lateral_full_m": full.e[:, obs]}
    summary = {"case": case, "modes": list(modes), "duration_s": duration,
               "excite_node": excite_node, "observe_node": observe_node,
               "amplitude": float(np.abs(e0).max() if case == "initial-displacement" else
                                  (ed0.max() if case == "initial-velocity" else force.max())),
               "amplitude_unit": {"initial-displacement": "m (peak static deflection)",
                                  "initial-velocity": "m/s", "constant-force": "N"}[case],
               "full": {"dof": model.n_dof, "status": full.message, "wall_time_s": full.wall_time_s,
                        "steps": full.stats.get("steps")},
               "rms_error_reduced_vs_full": {}, "reduced": {}}
    ref = full.e[:, obs]
    rms_ref = float(np.sqrt(np.mean(ref**2)))
    for k in modes:
        red = Dynamics(model, opts, modes=k).run(t, e0, ed0, method=method, rtol=rtol, atol=atol)
        v = red.e[:, obs]
        series[f"lateral_reduced{k}_m"] = v
        err = float(np.sqrt(np.mean((v - ref) ** 2)) / rms_ref) if rms_ref > 0 else float("nan")
        summary["rms_error_reduced_vs_full"][str(k)] = _json_number(err)
        summary["reduced"][str(k)] = {"status": red.message, "wall_time_s": red.wall_time_s}
    series["axial_full_m"] = full.e[:, bit_u] if bit_u >= 0 else np.zeros_like(t)
    series["torsion_full_rad"] = full.e[:, bit_phi] if bit_phi >= 0 else np.zeros_like(t)
    series["lateral_excited_node_m"] = full.e[:, model.dof(excite_node, "v")]
    summary["peak_lateral_m"] = float(np.nanmax(np.abs(ref)))
    summary["peak_axial_m"] = float(np.nanmax(np.abs(series["axial_full_m"])))
    summary["peak_torsion_rad"] = float(np.nanmax(np.abs(series["torsion_full_rad"])))
    return TransientResult(case=case, series=series, reduced_modes=modes, observe_node=observe_node,
                           excite_node=excite_node, summary_data=summary)
