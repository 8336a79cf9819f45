"""Linear stability of steady drilling over WOB and table speed (docs/theory/control.md).

About steady drilling at bit speed ω = Ω (the whole string turning with the table, twisted by
the steady TOB), the friction law adds a bit damping c_b = ∂TOB/∂ω = μk·W0·f′(Ω) for the paper
law: negative where f falls (velocity weakening), the source of self-excitation. The torsional
subsystem (the torsional DOFs of M0, K and C, constant-speed table) with c_b at the bit is
linear and time-invariant; its least stable eigenvalue says whether steady drilling is stable.
Lateral and axial motion do not enter at linear order about this state (the kf·x0 WOB ripple is
a forcing, not a change of stability), so each map point is a small eigenproblem.

With a top drive (``[top] model = "drive"``) the top's torsional DOF, the top drive's inertia
and the controller's states join the linear system (dsfem.laws.control): the closed loop.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg as sla

from dsfem.errors import InputError
from dsfem.laws.bit import friction_slope, pack_law
from dsfem.model.subsystems import torsional_subsystem  # noqa: F401  (part of this module's API)
from dsfem.io.plots import StabilityData, plot_stability
from dsfem.model.options import check_grid
from dsfem.io.results import ReportSpec, Result, json_ready, output_dir
from dsfem.model.drillstring import Model
from dsfem.laws.control import tune
from dsfem.model.subsystems import string_torque_coefficient
from dsfem.model.drillstring import check_dense_memory


#: columns of stability.csv, one row per (WOB, rpm) point
STABILITY_COLUMNS = {
    "wob_n": ("N", "weight on bit W0"),
    "rpm": ("rev/min", "table speed"),
    "growth_rate_1_s": ("1/s", "max Re λ of the linearised torsional system (> 0: unstable)"),
    "damping_ratio": ("-", "damping ratio of the least stable mode (< 0: unstable)"),
    "frequency_hz": ("Hz", "frequency of the least stable mode"),
    "stable": ("0/1", "1 where steady drilling is linearly stable"),
    "buckled": ("0/1", "1 where the string buckles at this WOB (no steady state: NaN values)"),
}


@dataclass
class StabilityMap(Result):
    """Linear stability of steady drilling over a WOB x rpm grid (stability_map).

    wob (nw,): weights on bit (N); rpm (nr,): table speeds (rev/min); growth_rate (nw, nr):
    max Re λ of the least stable mode (1/s, > 0: steady drilling self-excites); damping_ratio
    and frequency_hz (nw, nr) of that mode; controller: the top's controller
    ("constant_speed" for a rotary table); buckling_wob: the string's buckling WOB (N);
    buckled_wob (nw,): True at a WOB at or past it (those rows are NaN).

    write(dir) writes stability.csv (STABILITY_COLUMNS) and stability.png.
    """

    wob: np.ndarray  # (nw,) N
    rpm: np.ndarray  # (nr,) rev/min
    growth_rate: np.ndarray  # (nw, nr) max Re λ, 1/s (> 0: steady drilling unstable)
    damping_ratio: np.ndarray  # (nw, nr) of the least stable mode (< 0: unstable)
    frequency_hz: np.ndarray  # (nw, nr) of the least stable mode
    controller: str = "constant_speed"
    buckling_wob: float = np.inf  # N: past it the string buckles (docs/theory/borehole.md)
    buckled_wob: np.ndarray | None = None  # (nw,) bool: the string buckles at this WOB

    @property
    def buckled(self) -> np.ndarray:
        """(nw, nr) True where the string buckles: no steady drilling there (growth rate NaN)."""
        rows = np.zeros(self.wob.shape, bool) if self.buckled_wob is None else self.buckled_wob
        return np.broadcast_to(np.asarray(rows, bool)[:, None], self.growth_rate.shape)

    @property
    def stable(self) -> np.ndarray:
        # neutral (undamped, zero bit damping) counts as stable; a buckled point is not stable
        return self.growth_rate < 1e-9

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of stability.csv."""
        return dict(STABILITY_COLUMNS)

    def summary(self) -> dict:
        """Counts of stable, unstable and buckled points, the controller and the buckling WOB."""
        n_buckled = int(self.buckled.sum())
        n_unstable = int((~self.stable).sum()) - n_buckled
        return json_ready({"controller": self.controller, "points": int(self.growth_rate.size),
                           "unstable_points": n_unstable, "buckled_points": n_buckled,
                           "stable_points": int(self.growth_rate.size) - n_unstable - n_buckled,
                           "buckling_wob_n": float(self.buckling_wob)})

    def to_dict(self) -> dict:
        """summary() and the grids (rows: WOB, columns: rpm; NaN as null)."""
        return {**self.summary(), **json_ready({
            "wob_n": self.wob, "rpm": self.rpm, "growth_rate_1_s": self.growth_rate,
            "damping_ratio": self.damping_ratio, "frequency_hz": self.frequency_hz,
            "stable": self.stable, "buckled": self.buckled})}

    def to_csv(self, path) -> None:
        """stability.csv: one row per point, STABILITY_COLUMNS."""
        with open(path, "w") as fh:
            fh.write(",".join(STABILITY_COLUMNS) + "\n")
            for i, w in enumerate(self.wob):
                for j, r in enumerate(self.rpm):
                    fh.write(f"{w:.6g},{r:.6g},{self.growth_rate[i, j]:.8g},"
                             f"{self.damping_ratio[i, j]:.8g},{self.frequency_hz[i, j]:.8g},"
                             f"{int(self.stable[i, j])},{int(self.buckled[i, j])}\n")

    def plot(self, ax=None):
        """Growth rate over WOB x rpm with the stability boundary (plots.plot_stability)."""
        return plot_stability(StabilityData(self.wob, self.rpm, self.growth_rate, self.controller,
                                            self.buckling_wob), ax=ax)

    def figures(self) -> dict:
        return {"stability": self.plot()}

    kind = "stability"

    def report_spec(self) -> ReportSpec:
        return ReportSpec("control", "Top-drive control and stability maps", "stability.csv",
                          figures=(("stability.png", "Linear stability map: growth rate over "
                                                     "WOB × rpm (red unstable, black boundary)."),))

    def write(self, out_dir) -> list[Path]:
        """stability.csv and stability.png (``dsfem stability --out``)."""
        out = output_dir(out_dir)
        self.to_csv(out / "stability.csv")
        return [out / "stability.csv"] + self._save_figures(out)


def closed_loop(M, K, C, bit: int, bit_damping: float, top: int = -1, gains=None, gjl: float = 0.0):
    """State matrix of the linearised torsional system, x = [φ; φ̇] plus, with a top drive,
    the controller's integrator ∫ε dt (when ki > 0) and torque low-pass T_lp (torque feedback).

    Top drive (dsfem.laws.control): ε = −φ̇_top − g (T_s − T_lp), T_s = gjl (φ_top − φ_2),
    T_motor = kp ε + ki ∫ε dt on the top DOF; the torque limit is not active about steady drilling
    (it is a large-signal effect)."""
    n = M.shape[0]
    Cb = C.copy()
    Cb[bit, bit] += bit_damping
    Minv = np.linalg.inv(M)
    if top < 0:
        return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ Cb]])
    use_z = gains.ki > 0
    use_f = gains.feedback_gain > 0 and gains.filter_time_s > 0
    m = 2 * n + use_z + use_f
    iz, il = 2 * n, 2 * n + use_z
    # ε as a row over the state
    ts = np.zeros(m)
    ts[top] = gjl
    ts[top + 1] = -gjl  # the node below the top is the next torsional DOF
    eps = -gains.feedback_gain * ts
    eps[n + top] -= 1.0
    if use_f:
        eps[il] += gains.feedback_gain
    tm = gains.kp * eps
    if use_z:
        tm[iz] += gains.ki
    A = np.zeros((m, m))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -Minv @ K
    A[n:2 * n, n:2 * n] = -Minv @ Cb
    A[n:2 * n, :] += np.outer(Minv[:, top], tm)
    if use_z:
        A[iz] = eps
    if use_f:
        A[il] = ts / gains.filter_time_s
        A[il, il] -= 1.0 / gains.filter_time_s
    return A


def least_stable(A) -> tuple[float, float, float]:
    """(growth rate, damping ratio, frequency Hz) of the least stable eigenvalue of A, leaving
    out exact zeros (|λ| < 1e-9 max|λ|): the rigid-body angle of a top drive, which is neutral
    and does not decide whether steady drilling is stable."""
    lam = sla.eigvals(A)
    lam = lam[np.abs(lam) > 1e-9 * np.abs(lam).max()]
    k = int(np.argmax(lam.real))
    mag = abs(lam[k])
    return float(lam[k].real), float(-lam[k].real / mag), float(abs(lam[k].imag) / (2 * np.pi))


def stability_map(model, wob, rpm) -> StabilityMap:
    """Least stable mode of steady drilling at each (WOB, RPM), with the config's table or top
    drive and controller (gains tuned as in dsfem.laws.control). Points at or past the buckling WOB
    (dsfem.model.drillstring.Model.buckling_wob) have no steady state: NaN, marked in `buckled`."""
    if isinstance(model, Model) and model.config.bit.rock is not None:
        raise InputError("stability_map: a [bit.rock] config has the delay law; use "
                         "dsfem.analysis.delay_stability.delay_stability_map")
    if not isinstance(model, Model):
        raise TypeError(f"model: expected a dsfem Model (dsfem.load), got {type(model).__name__}")
    wob, rpm = check_grid(wob, rpm)
    if model.bit_torsion_dof < 0:
        raise InputError("the bit's torsional DOF is fixed: nothing can stick")
    fr = model.config.bit.friction
    law, params = pack_law(fr.law, fr.as_dict())
    idx_count = int(np.count_nonzero(model.dof_family == "torsional"))
    check_dense_memory(2 * idx_count + 2, 6.0, "the linear stability eigenproblem",
                       "use fewer elements")
    M, K, C, bit, top = torsional_subsystem(model)
    gains = tune(model) if top >= 0 else None
    # the bit damping c_b only changes the column of φ̇_bit in the acceleration rows:
    # A(c_b) = A(0) − c_b M⁻¹ e_bit there, so the closed loop is built once
    n = M.shape[0]
    A0 = closed_loop(M, K, C, bit, 0.0, top, gains, string_torque_coefficient(model))
    unit = np.zeros(n)
    unit[bit] = 1.0
    minv_bit = np.linalg.solve(M, unit)
    shape = (wob.size, rpm.size)
    g, z, f = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    buckled = np.array([not model.lateral_stable(w) for w in wob])
    for i, w in enumerate(wob):
        if buckled[i]:
            continue
        for j, r in enumerate(rpm):
            cb = friction_slope(law, params, w, r * 2 * np.pi / 60)
            A = A0.copy()
            A[n:2 * n, n + bit] -= cb * minv_bit
            g[i, j], z[i, j], f[i, j] = least_stable(A)
    return StabilityMap(wob=wob, rpm=rpm, growth_rate=g, damping_ratio=z, frequency_hz=f,
                        controller=gains.type if gains else "constant_speed",
                        buckling_wob=model.buckling_wob, buckled_wob=buckled)
