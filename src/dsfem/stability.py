"""Linear stability of steady drilling over WOB and table speed (REFERENCE §8).

About steady drilling at bit speed ω = Ω (the whole string turning with the table, twisted by
the steady TOB), the friction law adds a bit damping c_b = ∂TOB/∂ω = μk·W0·f′(Ω) for the paper
law: negative where f falls (velocity weakening), the source of self-excitation. The torsional
subsystem (the torsional DOFs of M0, K and C, constant-speed table) with c_b at the bit is
linear and time-invariant; its least stable eigenvalue says whether steady drilling is stable.
Lateral and axial motion do not enter at linear order about this state (the kf·x0 WOB ripple is
a forcing, not a change of stability), so each map point is a small eigenproblem.

Scope: the constant-speed table of the paper; the top-drive controllers are not modelled here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .bit import friction_slope, pack_law


@dataclass
class StabilityMap:
    wob: np.ndarray  # (nw,) N
    rpm: np.ndarray  # (nr,) rev/min
    growth_rate: np.ndarray  # (nw, nr) max Re λ, 1/s (> 0: steady drilling unstable)
    damping_ratio: np.ndarray  # (nw, nr) of the least stable mode (< 0: unstable)
    frequency_hz: np.ndarray  # (nw, nr) of the least stable mode

    @property
    def stable(self) -> np.ndarray:
        return self.growth_rate < 1e-9  # neutral (undamped, zero bit damping) counts as stable

    def to_csv(self, path) -> None:
        with open(path, "w") as fh:
            fh.write("wob_n,rpm,growth_rate_1_s,damping_ratio,frequency_hz,stable\n")
            for i, w in enumerate(self.wob):
                for j, r in enumerate(self.rpm):
                    fh.write(f"{w:.6g},{r:.6g},{self.growth_rate[i, j]:.8g},"
                             f"{self.damping_ratio[i, j]:.8g},{self.frequency_hz[i, j]:.8g},"
                             f"{int(self.stable[i, j])}\n")

    def plot(self, ax=None):
        from .plots import plot_stability

        return plot_stability(self, ax=ax)


def torsional_subsystem(model):
    """(M, K, C, bit index) restricted to the torsional DOFs."""
    idx = np.nonzero(model.dof_family == "torsional")[0]
    sub = np.ix_(idx, idx)
    C = model.damping[sub] if model.damped else np.zeros((idx.size, idx.size))
    bit = int(np.nonzero(idx == model.bit_torsion_dof)[0][0])
    return model.mass[sub], model.stiffness[sub], C, bit


def least_stable(M, K, C, bit: int, bit_damping: float) -> tuple[float, float, float]:
    """(growth rate, damping ratio, frequency Hz) of the least stable mode."""
    n = M.shape[0]
    Cb = C.copy()
    Cb[bit, bit] += bit_damping
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ Cb]])
    lam = sla.eigvals(A)
    k = int(np.argmax(lam.real))
    mag = abs(lam[k])
    return float(lam[k].real), float(-lam[k].real / mag) if mag > 0 else 0.0, float(abs(lam[k].imag) / (2 * np.pi))


def stability_map(model, wob, rpm) -> StabilityMap:
    wob = np.asarray(wob, dtype=float)
    rpm = np.asarray(rpm, dtype=float)
    if wob.ndim != 1 or wob.size < 1 or np.any(~np.isfinite(wob)) or np.any(wob < 0):
        raise ValueError("wob: must be one or more finite values >= 0 (N)")
    if rpm.ndim != 1 or rpm.size < 1 or np.any(~np.isfinite(rpm)) or np.any(rpm <= 0):
        raise ValueError("rpm: must be one or more finite speeds > 0 (rev/min)")
    if model.bit_torsion_dof < 0:
        raise ValueError("the bit's torsional DOF is fixed: nothing can stick")
    fr = model.config.bit.friction
    law, params = pack_law(fr.law, fr.as_dict())
    M, K, C, bit = torsional_subsystem(model)
    shape = (wob.size, rpm.size)
    g, z, f = np.empty(shape), np.empty(shape), np.empty(shape)
    for i, w in enumerate(wob):
        for j, r in enumerate(rpm):
            cb = friction_slope(law, params, w, r * 2 * np.pi / 60)
            g[i, j], z[i, j], f[i, j] = least_stable(M, K, C, bit, cb)
    return StabilityMap(wob=wob, rpm=rpm, growth_rate=g, damping_ratio=z, frequency_hz=f)
