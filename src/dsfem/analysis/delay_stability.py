"""Linear stability of steady drilling with the regenerative bit and its delay
(docs/theory/regenerative_bit.md).

Stages, each a function:

1. :func:`bit_plant`: the string's axial and torsional DOFs (lateral held: they do not enter at
   linear order about steady drilling in a vertical hole), with the top as configured (hook held
   or lowered at a rate: axially fixed; constant hook load: axially free; rotary table or top
   drive with its controller, dsfem.laws.control), as a first-order system restricted to its
   modes up to ``f_max_hz`` (an ordered complex Schur form), the others kept as their static
   compliance: the bit's 2 x 2 receptance H(s) (axial force and torque at the bit to its axial
   and angular displacement, :meth:`BitPlant.receptance`). The convergence in the cap is part of
   the tests.
2. The linearised law (Richard, Germay & Detournay 2007): about steady drilling at rate V and
   speed Ω, δd = n (1 − e^{−s t_n}) (δU − (V/Ω) δΦ), t_n = 2π/(nΩ); δW = ζ ε a δd,
   δT = ½ ε a² δd; the wear flats stay fully mobilised (the bit advances).
3. :func:`delay_roots`: the characteristic roots of the delay system by the spectral
   (pseudospectral collocation) discretisation of Breda, Maset & Vermiglio (SIAM J. Sci. Comput.
   2005): the delayed quantity g = δU − (V/Ω) δΦ is a scalar, so its history over [−t_n, 0] is
   the only function state; it is collocated at ``nodes`` + 1 Chebyshev points and the
   transport equation ∂g/∂t = ∂g/∂θ is differentiated spectrally. The eigenvalues of the
   resulting matrix converge to the rightmost characteristic roots spectrally fast.
4. :func:`delay_stability_map`: the least stable root (growth rate, frequency) over an ROP (or
   WOB, for a weight-fed string) x rpm grid: stability.csv and stability.png.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg as sla

from dsfem.errors import InputError
from dsfem.io.blas import single_threaded_blas
from dsfem.io.plots import figure_and_axes
from dsfem.io.results import Part, Paragraph, ReportSpec, Result, json_ready, output_dir
from dsfem.laws.control import tune
from dsfem.model import assembly
from dsfem.model.drillstring import (FAMILY_OF_DOF, LINEAR_MATRICES_INDEX, NODE_DOFS, Model,
                                     boundary_fixed)
from dsfem.model.options import MAX_RPM, RangeError
from dsfem.model.subsystems import string_torque_coefficient, torsional_subsystem

from dsfem.analysis.stability import closed_loop

#: columns of the regenerative bit's stability.csv, one row per (ROP or WOB, rpm) point
DELAY_STABILITY_COLUMNS = {
    "rop_m_per_h": ("m/h", "rate of penetration of steady drilling"),
    "rpm": ("rev/min", "table speed"),
    "wob_n": ("N", "weight on bit of steady drilling, W_c + sigma a l"),
    "growth_rate_1_s": ("1/s", "Re s of the least stable characteristic root (> 0: unstable)"),
    "frequency_hz": ("Hz", "Im s / 2 pi of that root"),
}

#: default Chebyshev collocation intervals over the delay and modal cap (Hz): on
#: examples/rgd_pdc.toml the growth rate is converged to 1e-7 in the nodes and within 0.1 % of
#: the uncapped model (tests/test_delay_stability.py; docs/theory/regenerative_bit.md)
DEFAULT_NODES = 16
DEFAULT_F_MAX_HZ = 25.0
#: roots with |s| below this (1/s, an e-folding time of hours) are the neutral rigid-body drift
#: of a weight-fed string or a top drive's angle: the delayed feedback vanishes at s = 0, so the
#: string's zero modes stay roots; they do not decide stability
NEUTRAL_ROOT = 1e-4


# ----------------------------------------------------------------------------- the plant


def axial_subsystem(model: Model, top_free: bool):
    """(M, K, C, bit index, top index) of the string's axial DOFs with the top axially free
    (``top_free``: a constant hook load) or held (a hook lowered at a fixed rate: fixed in the
    frame that moves with it). Top index −1 when held. Empty matrices when the bit is fixed
    axially (the torsional-only case)."""
    cfg = model.config
    fixed = boundary_fixed(cfg, model.n_nodes, lateral=False)
    if top_free:
        fixed[0, NODE_DOFS.index("u")] = False
    free = np.full(fixed.size, -1, dtype=np.int64)
    free[~fixed.ravel()] = np.arange(int((~fixed).sum()))
    element_dofs = (np.arange(model.n_elements)[:, None] * len(NODE_DOFS)
                    + np.arange(2 * len(NODE_DOFS))[None, :])
    dofmap = free[element_dofs]
    n = int((~fixed).sum())
    p = assembly.half_bandwidth(dofmap)
    bands = assembly.assemble_linear(model.mesh.props, dofmap, n, p)

    def dense(name):
        return assembly.band_to_dense(bands[LINEAR_MATRICES_INDEX[name]])

    mass = dense("mass_translational") + dense("mass_rotary") + dense("mass_torsional")
    stiffness = dense("stiffness_elastic") + dense("stiffness_geometric")
    d = cfg.damping
    damping = dense("damping_viscous") + d.rayleigh_alpha * mass + d.rayleigh_beta * stiffness
    names = np.array(NODE_DOFS * model.n_nodes)[~fixed.ravel()]
    idx = np.nonzero(np.array([FAMILY_OF_DOF[k] for k in names]) == "axial")[0]
    sub = np.ix_(idx, idx)
    M, K, C = mass[sub], stiffness[sub], damping[sub]
    if idx.size and d.modal_ratio > 0:
        w2, phi = sla.eigh(K, M)
        mphi = M @ phi
        C = C + (mphi * (2 * d.modal_ratio * np.sqrt(np.maximum(w2, 0.0)))) @ mphi.T
    node_of = np.repeat(np.arange(model.n_nodes), len(NODE_DOFS))[~fixed.ravel()][idx]
    bit = int(np.nonzero(node_of == model.n_nodes - 1)[0][0]) if cfg.bit.axial == "free" else -1
    top = int(np.nonzero(node_of == 0)[0][0]) if top_free else -1
    return M, K, C, bit, top


@dataclass
class BitPlant:
    """The string seen from the bit: ẋ = A x + B f, y = C x + D f with f = (axial force on the bit,
    downward, N; torque on the bit in the drilling direction, N m) and y = (δU, m; δΦ, rad),
    restricted to the invariant subspace of its modes with |λ| <= 2π f_max_hz (complex Schur
    form, ordered; the dropped modes decoupled by a Sylvester equation, so the kept part is
    exact for them) and their static compliance D. ``axial``: the bit moves axially; ``modes``:
    the count kept."""

    A: np.ndarray  # (m, m) complex upper triangular: the kept modes' block of the Schur form
    B: np.ndarray  # (m, 2)
    C: np.ndarray  # (2, m)
    #: (2, 2) static compliance of the dropped modes (m/N, rad/(N m), ...): their quasi-static
    #: share of H(s), y = C x + D f
    D: np.ndarray
    axial: bool
    f_max_hz: float

    @property
    def modes(self) -> int:
        return int(self.A.shape[0])

    @property
    def eigenvalues(self) -> np.ndarray:
        return np.diag(self.A).copy()

    def receptance(self, s: complex) -> np.ndarray:
        """H(s) (2 x 2, complex): y = H f in the Laplace domain (kept modes plus the dropped
        modes' static compliance D)."""
        return self.C @ np.linalg.solve(s * np.eye(self.modes) - self.A, self.B) + self.D


def bit_plant(model: Model, f_max_hz: float = DEFAULT_F_MAX_HZ) -> BitPlant:
    """The axial and torsional string with its top (table or top drive and controller; hook held,
    lowered at a rate or at constant load) as a :class:`BitPlant`, modes up to ``f_max_hz``."""
    if not isinstance(model, Model):
        raise TypeError(f"model: expected a dsfem Model (dsfem.load), got {type(model).__name__}")
    if not (math.isfinite(f_max_hz) and f_max_hz > 0):
        raise InputError(f"f_max_hz = {f_max_hz!r}: must be a finite number > 0 Hz")
    if model.bit_torsion_dof < 0:
        raise InputError("the bit's torsional DOF is fixed: the regenerative bit needs it free")
    cfg = model.config
    Mt, Kt, Ct, bit_t, top_t = torsional_subsystem(model)
    gains = tune(model) if top_t >= 0 else None
    A_t = closed_loop(Mt, Kt, Ct, bit_t, 0.0, top_t, gains, string_torque_coefficient(model))
    nt = Mt.shape[0]
    B_t = np.zeros(A_t.shape[0])
    B_t[nt:2 * nt] = np.linalg.solve(Mt, np.eye(nt)[bit_t])
    blocks, inputs, outputs = [A_t], [(B_t, 1)], [(np.eye(A_t.shape[0])[bit_t], 1)]
    axial = cfg.bit.axial == "free"
    if axial:
        Ma, Ka, Ca, bit_a, _ = axial_subsystem(model, top_free=cfg.top.feed == "weight")
        na = Ma.shape[0]
        Minv = np.linalg.inv(Ma)
        A_a = np.block([[np.zeros((na, na)), np.eye(na)], [-Minv @ Ka, -Minv @ Ca]])
        B_a = np.zeros(2 * na)
        B_a[na:] = Minv[:, bit_a]
        blocks.insert(0, A_a)
        inputs.insert(0, (B_a, 0))
        outputs.insert(0, (np.eye(2 * na)[bit_a], 0))
    A = sla.block_diag(*blocks)
    B = np.zeros((A.shape[0], 2))
    C = np.zeros((2, A.shape[0]))
    start = 0
    for block, (b, col), (c, row) in zip(blocks, inputs, outputs):
        size = block.shape[0]
        B[start:start + size, col] = b
        C[row, start:start + size] = c
        start += size
    cap = 2 * math.pi * f_max_hz
    T, Q, kept = sla.schur(A, output="complex", sort=lambda z: abs(z) <= cap)
    Bq, Cq = Q.conj().T @ B, C @ Q
    if kept < A.shape[0]:
        # z1 = w1 + X w2 with T11 X − X T22 = T12 decouples the kept modes from the dropped ones
        X = sla.solve_sylvester(T[:kept, :kept], -T[kept:, kept:], T[:kept, kept:])
        Bk = Bq[:kept] + X @ Bq[kept:]
        # the dropped modes (|λ| > the cap) answer quasi-statically: w2 = −T22⁻¹ B2 f
        C2 = Cq[:, kept:] - Cq[:, :kept] @ X
        D = -(C2 @ np.linalg.solve(T[kept:, kept:], Bq[kept:])).real
    else:
        Bk, D = Bq, np.zeros((2, 2))
    return BitPlant(A=T[:kept, :kept], B=Bk, C=Cq[:, :kept], axial=axial, f_max_hz=float(f_max_hz),
                    D=D)


# ----------------------------------------------------------------------------- the delay system


def bit_gains(rock) -> np.ndarray:
    """(ζ ε a n, ½ ε a² n): ∂W/∂d·n and ∂T/∂d·n, the bit's axial (N/m) and torsional (N m/m)
    gains on the per-blade depth U(t) − U(t − t_n)."""
    n, a, eps, zeta = rock.blades, rock.radius, rock.intrinsic_specific_energy, rock.cutting_ratio
    return np.array([zeta * eps * a * n, 0.5 * eps * a * a * n])


def chebyshev(nodes: int):
    """(points x_k = cos(kπ/N) on [−1, 1], k = 0..N; differentiation matrix) (Trefethen,
    Spectral Methods in MATLAB, cheb.m)."""
    k = np.arange(nodes + 1)
    x = np.cos(np.pi * k / nodes)
    c = np.where((k == 0) | (k == nodes), 2.0, 1.0) * (-1.0) ** k
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(nodes + 1))
    D -= np.diag(D.sum(axis=1))
    return x, D


def delay_matrix(plant: BitPlant, gains: np.ndarray, rop: float, omega: float, blades: int,
                 nodes: int = DEFAULT_NODES) -> np.ndarray:
    """The (m + nodes) x (m + nodes) matrix whose eigenvalues approximate the characteristic
    roots of steady drilling at rate ``rop`` (m/s) and speed ``omega`` (rad/s).

    Modal states ξ (m) and the history z_k = g(t + θ_k) of g = δU − (V/Ω) δΦ at the Chebyshev
    points θ_k = t_n (x_k − 1)/2, k = 1..N. The bit's forces are f = −κ (g(t) − g(t − t_n)) and
    g = r (C ξ + D f), so g(t) = z_0 = (r C ξ + β z_N)/(1 + β) with β = r D κ (D: the dropped
    modes' static compliance; β = 0 without a cap). Then ξ̇ = A ξ + B f and ż_k = Σ_j D_kj z_j
    (the transport ∂g/∂t = ∂g/∂θ, differentiated spectrally over θ)."""
    t_n = 2 * math.pi / (blades * omega)
    kappa = gains if plant.axial else np.array([0.0, gains[1]])
    row = np.array([1.0 if plant.axial else 0.0, -rop / omega])  # g = row · y
    beta = float(row @ plant.D @ kappa)
    bk = plant.B @ kappa  # modal input of a unit depth change, per unit g(t) − g(t − t_n)
    rc = (row @ plant.C) / (1.0 + beta)  # z_0 = rc ξ + (β/(1+β)) z_N
    w = beta / (1.0 + beta)
    m = plant.modes
    x, Dm = chebyshev(nodes)
    Dm = Dm * (2.0 / t_n)  # d/dθ on [−t_n, 0], θ = t_n (x − 1)/2
    big = np.zeros((m + nodes, m + nodes), dtype=complex)
    # f = −κ (z_0 − z_N) = −κ (rc ξ − (1 − w) z_N)
    big[:m, :m] = plant.A - np.outer(bk, rc)
    big[:m, m + nodes - 1] = bk * (1.0 - w)
    big[m:, :m] = np.outer(Dm[1:, 0], rc)
    big[m:, m:] = Dm[1:, 1:]
    big[m:, m + nodes - 1] += Dm[1:, 0] * w
    return big


def delay_roots(plant: BitPlant, rock, rop: float, omega: float, nodes: int = DEFAULT_NODES) -> np.ndarray:
    """Approximate characteristic roots (1/s) of the linearised regenerative bit on ``plant``,
    sorted by decreasing real part; roots of |s| < NEUTRAL_ROOT are left out."""
    lam = sla.eigvals(delay_matrix(plant, bit_gains(rock), rop, omega, rock.blades, nodes))
    lam = lam[np.abs(lam) > NEUTRAL_ROOT]
    return lam[np.argsort(-lam.real)]


def characteristic(plant: BitPlant, rock, rop: float, omega: float, s: complex) -> complex:
    """det(I + H(s) K(s)) with K(s) = κ (1 − e^{−s t_n}) [1, −V/Ω]: zero at a characteristic root
    (an independent check of the discretisation by the receptance)."""
    t_n = 2 * math.pi / (rock.blades * omega)
    kappa = bit_gains(rock) if plant.axial else np.array([0.0, bit_gains(rock)[1]])
    row = np.array([1.0 if plant.axial else 0.0, -rop / omega])
    K = np.outer(kappa, row) * (1 - np.exp(-s * t_n))
    return complex(np.linalg.det(np.eye(2) + plant.receptance(s) @ K))


def least_stable(plant: BitPlant, rock, rop: float, omega: float, nodes: int = DEFAULT_NODES
                 ) -> tuple[float, float]:
    """(growth rate 1/s, frequency Hz) of the rightmost characteristic root."""
    s = delay_roots(plant, rock, rop, omega, nodes)[0]
    return float(s.real), float(abs(s.imag) / (2 * math.pi))


# ----------------------------------------------------------------------------- the map


@dataclass
class DelayStabilityMap(Result):
    """Linear stability of steady drilling with the regenerative bit over a grid.

    rpm (nr,): table speeds (rev/min); rop_m_per_h and wob_n (nv, nr): the rate of penetration
    and weight on bit of steady drilling at each point (one of them is the grid's first axis:
    ``axis`` = "rop_m_per_h" or "wob_n"); growth_rate and frequency_hz (nv, nr) of the least
    stable root; nodes and f_max_hz: the discretisation. write(dir): stability.csv
    (DELAY_STABILITY_COLUMNS) and stability.png."""

    rpm: np.ndarray
    rop_m_per_h: np.ndarray
    wob_n: np.ndarray
    growth_rate: np.ndarray
    frequency_hz: np.ndarray
    axis: str
    nodes: int
    f_max_hz: float
    modes: int
    case: str

    kind = "stability"

    @property
    def stable(self) -> np.ndarray:
        return self.growth_rate < 0

    def report_spec(self) -> ReportSpec:
        """The report's regenerative section: its unstable points and the map."""
        intro = (Part("Steady drilling with the regenerative (Richard, Germay & Detournay) bit: "
                      "each blade cuts the surface the blade before it left, a delay that "
                      "couples the axial and torsional motion. The maps give the growth rate of "
                      "the least stable characteristic root of the delay system ("),
                 Part("> 0: steady drilling is unstable", fixed=True), Part(")."))
        counts = Paragraph((Part(key="unstable_points", fmt="d"), Part(" of "),
                            Part(key="points", fmt="d"), Part(" points unstable.")))
        return ReportSpec("regenerative", "Regenerative bit: linear stability with the delay",
                          "stability.csv", intro_parts=intro, folder_heading=True,
                          blocks=(counts,), figures=(("stability.png", (
                              "Regenerative bit, {folder}: growth rate of the least stable root "
                              "over the rate of penetration (or WOB) and rpm.")),))

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        return dict(DELAY_STABILITY_COLUMNS)

    def summary(self) -> dict:
        finite = np.isfinite(self.growth_rate)
        return json_ready({"case": self.case, "points": int(self.growth_rate.size),
                           "unstable_points": int((finite & ~self.stable).sum()),
                           "stable_points": int((finite & self.stable).sum()),
                           "no_cutting_points": int((~finite).sum()),
                           "chebyshev_nodes": self.nodes, "f_max_hz": self.f_max_hz,
                           "modes": self.modes})

    def to_dict(self) -> dict:
        return {**self.summary(), **json_ready({
            "rpm": self.rpm, "rop_m_per_h": self.rop_m_per_h, "wob_n": self.wob_n,
            "growth_rate_1_s": self.growth_rate, "frequency_hz": self.frequency_hz})}

    def to_csv(self, path) -> None:
        with open(path, "w") as fh:
            fh.write(",".join(DELAY_STABILITY_COLUMNS) + "\n")
            for i in range(self.growth_rate.shape[0]):
                for j, r in enumerate(self.rpm):
                    fh.write(f"{self.rop_m_per_h[i, j]:.8g},{r:.6g},{self.wob_n[i, j]:.8g},"
                             f"{self.growth_rate[i, j]:.8g},{self.frequency_hz[i, j]:.8g}\n")

    def plot(self, ax=None):
        """Growth rate of the least stable root over (ROP or WOB) x rpm, with the boundary."""
        fig, ax = figure_and_axes(ax)
        values = getattr(self, self.axis)[:, 0]
        scale, label = (1.0, "rate of penetration (m/h)") if self.axis == "rop_m_per_h" else \
            (1e-3, "weight on bit W0 (kN)")
        g = self.growth_rate
        lim = (float(np.nanmax(np.abs(g))) if np.isfinite(g).any() else 0.0) or 1.0
        R, Y = np.meshgrid(self.rpm, values * scale)
        mesh = ax.pcolormesh(R, Y, np.ma.masked_invalid(g), cmap="RdBu_r", vmin=-lim, vmax=lim,
                             shading="auto")
        fig.colorbar(mesh, ax=ax, label="growth rate of the least stable root (1/s)")
        if g.shape[0] > 1 and g.shape[1] > 1 and np.isfinite(g).any() and np.nanmin(g) < 0 < np.nanmax(g):
            ax.contour(R, Y, g, levels=[0.0], colors="k", linewidths=2.0)
        ax.set_xlabel("rotary speed (rpm)")
        ax.set_ylabel(label)
        ax.set_title(f"Regenerative bit, steady drilling: {self.case}\n"
                     "(red: unstable, black: boundary)")
        return fig

    def figures(self) -> dict:
        return {"stability": self.plot()}

    def write(self, out_dir) -> list[Path]:
        out = output_dir(out_dir)
        self.to_csv(out / "stability.csv")
        return [out / "stability.csv"] + self._save_figures(out)


def _case(config) -> str:
    if config.bit.axial == "fixed":
        return "torsional only (axial motion prescribed)"
    return f"axial-torsional, {'rate' if config.top.feed == 'rate' else 'weight'} feed"


def _values(name: str, values, unit: str, positive: bool) -> np.ndarray:
    try:
        values = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise RangeError(f"{name}: must be numbers ({unit})", name) from None
    if values.ndim != 1 or values.size < 1 or not np.all(np.isfinite(values)):
        raise RangeError(f"{name}: must be one or more finite numbers ({unit})", name, rule="finite")
    if positive and np.any(values <= 0):
        raise RangeError(f"{name}: values must be > 0 {unit}", name, rule="positive", unit=unit)
    if not positive and np.any(values < 0):
        raise RangeError(f"{name}: values must be >= 0 {unit}", name, rule="minimum", bound=0.0, unit=unit)
    return values


def delay_stability_map(model: Model, rpm, rop_m_per_h=None, wob=None, nodes: int = DEFAULT_NODES,
                        f_max_hz: float = DEFAULT_F_MAX_HZ) -> DelayStabilityMap:
    """Least stable root of steady drilling with the config's [bit.rock] law over rpm and the
    rate of penetration (bit.axial = "fixed" or top.feed = "rate": ``rop_m_per_h``, m/h) or the
    weight on bit (top.feed = "weight": ``wob``, N). The other quantity of each point follows
    from steady drilling: W0 = ζ ε a d + σ a l with d = 2π V/Ω. A weight-fed point with W0 at or
    below σ a l does not cut: NaN."""
    if not isinstance(model, Model):
        raise TypeError(f"model: expected a dsfem Model (dsfem.load), got {type(model).__name__}")
    cfg = model.config
    rock = cfg.bit.rock
    if rock is None:
        raise InputError("delay_stability_map: the config has no [bit.rock] table (the "
                         "regenerative bit); dsfem.analysis.stability maps the other laws")
    if int(nodes) != nodes or nodes < 2:
        raise InputError(f"nodes = {nodes!r}: must be an integer >= 2")
    by_weight = cfg.top.feed == "weight"
    if by_weight and (wob is None or rop_m_per_h is not None):
        raise InputError('top.feed = "weight": map over wob (N), not rop_m_per_h')
    if not by_weight and (rop_m_per_h is None or wob is not None):
        raise InputError("a rate-fed or axially fixed bit: map over rop_m_per_h (m/h), not wob")
    rpm = _values("rpm", rpm, "rev/min", positive=True)
    if np.any(rpm >= MAX_RPM):
        raise RangeError(f"rpm: values must be < {MAX_RPM:g} rev/min", "rpm", rule="below",
                         bound=MAX_RPM, unit="rev/min")
    axis = _values("wob", wob, "N", positive=False) if by_weight else \
        _values("rop_m_per_h", rop_m_per_h, "m/h", positive=True)
    plant = bit_plant(model, f_max_hz)
    omega = rpm * 2 * math.pi / 60
    w_flat = rock.wear_flat_weight
    k_w = rock.cutting_ratio * rock.intrinsic_specific_energy * rock.radius
    shape = (axis.size, rpm.size)
    if by_weight:
        depth = np.broadcast_to(((axis - w_flat) / k_w)[:, None], shape)
        rop = depth * omega[None, :] / (2 * math.pi)
        wob_n = np.broadcast_to(axis[:, None], shape).copy()
        rop = np.where(depth > 0, rop, np.nan)
    else:
        rop = np.broadcast_to(axis[:, None] / 3600.0, shape).copy()
        wob_n = k_w * 2 * math.pi * rop / omega[None, :] + w_flat
    growth, freq = np.full(shape, np.nan), np.full(shape, np.nan)
    with single_threaded_blas():  # many small eigenproblems: BLAS threads only contend
        for i in range(shape[0]):
            for j in range(shape[1]):
                if np.isfinite(rop[i, j]):
                    growth[i, j], freq[i, j] = least_stable(plant, rock, rop[i, j], omega[j], nodes)
    return DelayStabilityMap(rpm=rpm, rop_m_per_h=rop * 3600.0, wob_n=wob_n, growth_rate=growth,
                             frequency_hz=freq, axis="wob_n" if by_weight else "rop_m_per_h",
                             nodes=int(nodes), f_max_hz=float(f_max_hz),
                             modes=plant.modes, case=_case(cfg))


# ----------------------------------------------------------------------------- torsional-only pipe
# The torsional-only case (axial motion prescribed) on a uniform pipe whose top turns at constant
# speed, against the wave equation with distributed damping, in the nondimensional form of
# Aarsnes & van de Wouw (J. Sound Vib. 2019): docs/theory/regenerative_bit.md derives it.


@dataclass(frozen=True)
class PipeNumbers:
    """The nondimensional numbers of the torsional-only regenerative bit on a uniform pipe:
    t_t = L/c_t (s), D = K L/(G J) with K = ½ ε a² n V/Ω (the gain), Ω̄ = t_t/t_n, k̄ = c t_t/(ρJ)
    (c: distributed viscous damping, N m s/rad per m)."""

    t_t: float
    gain: float
    omega_bar: float
    damping: float


def pipe_numbers(model: Model, rop: float, omega: float) -> PipeNumbers:
    """PipeNumbers of ``model`` at rate ``rop`` (m/s) and speed ``omega`` (rad/s). The model
    must be the torsional-only case on one uniform section under a constant-speed table, with
    only distributed (mud) torsional damping: else an InputError says which condition fails."""
    cfg = model.config
    if cfg.bit.rock is None or cfg.bit.axial != "fixed":
        raise InputError('pipe_numbers: needs [bit.rock] with bit.axial = "fixed" (torsional only)')
    if len(cfg.sections) != 1 or cfg.top.model != "constant_speed":
        raise InputError("pipe_numbers: needs one uniform section under a constant-speed table")
    d = cfg.damping
    if d.rayleigh_alpha or d.rayleigh_beta or d.modal_ratio:
        raise InputError("pipe_numbers: only distributed (damping.mud_torsional) damping maps onto the wave equation")
    sec, rock = cfg.sections[0], cfg.bit.rock
    rho, G, J, L = sec.material.density, sec.material.shear_modulus, sec.polar_moment, sec.length
    t_t = L / math.sqrt(G / rho)
    K = 0.5 * rock.intrinsic_specific_energy * rock.radius**2 * rock.blades * rop / omega
    t_n = 2 * math.pi / (rock.blades * omega)
    return PipeNumbers(t_t=t_t, gain=K * L / (G * J), omega_bar=t_t / t_n,
                       damping=d.mud_torsional * t_t / (rho * J))


def pipe_characteristic(s_bar, p: PipeNumbers):
    """F(s̄) = 1 − D (1 − e^{−s̄/Ω̄}) tanh(Γ)/Γ, Γ = √(s̄² + k̄ s̄): zero at the characteristic
    roots (s̄ = s t_t) of the torsional-only regenerative bit on a damped uniform pipe, top held
    at constant speed, bit end free."""
    s_bar = np.asarray(s_bar, dtype=complex)
    gamma = np.sqrt(s_bar * (s_bar + p.damping))
    # tanh(Γ)/Γ → 1 as Γ → 0 (the pipe's static compliance)
    small = np.abs(gamma) < 1e-8
    ratio = np.where(small, 1.0, np.tanh(np.where(small, 1.0, gamma)) / np.where(small, 1.0, gamma))
    return 1.0 - p.gain * (1.0 - np.exp(-s_bar / p.omega_bar)) * ratio


def pipe_unstable_count(p: PipeNumbers) -> int:
    """Roots of F in the open right half-plane by the argument principle: minus the winding
    number of F(iω̄) around 0 as ω̄ runs up the imaginary axis from −W to W (the contour around
    the right half-plane is then closed clockwise; F is analytic there for k̄ > 0 and F → 1 on
    the large arc)."""
    if not p.damping > 0:
        raise InputError("pipe_unstable_count: needs distributed damping (k > 0): undamped, the "
                         "pipe's poles lie on the imaginary axis")
    W = 60.0 + 40.0 * p.gain + 20.0 * p.omega_bar
    step = min(2e-3, p.damping / 40.0, 0.05 * p.omega_bar)
    w = np.linspace(-W, W, int(2 * W / step) + 1)
    F = pipe_characteristic(1j * w, p)
    turns = np.sum(np.angle(F[1:] / F[:-1])) / (2 * math.pi)
    return -int(round(turns))


def pipe_root(s0: complex, p: PipeNumbers, tol: float = 1e-12, max_iter: int = 50) -> complex:
    """A root of F near s̄ = s0 by Newton's method (derivative by a complex central difference;
    steps limited to 0.25, a fraction of the roots' spacing, so that it stays on its root)."""
    s = complex(s0)
    for _ in range(max_iter):
        f = complex(pipe_characteristic(s, p))
        h = 1e-6 * max(1.0, abs(s))
        df = complex((pipe_characteristic(s + h, p) - pipe_characteristic(s - h, p)) / (2 * h))
        step = f / df
        if abs(step) > 0.25:
            step *= 0.25 / abs(step)
        s -= step
        if abs(step) < tol * max(1.0, abs(s)):
            return s
    raise RuntimeError(f"pipe_root: Newton did not converge from {s0}")


def critical_rpm(stable, lo: float, hi: float, rtol: float = 1e-7) -> float:
    """The table speed (rev/min) in [lo, hi] where ``stable(rpm)`` turns from False to True
    (bisection; the caller brackets one change)."""
    if stable(lo) or not stable(hi):
        raise InputError(f"critical_rpm: [{lo:g}, {hi:g}] rpm does not bracket the loss of stability")
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if stable(mid) else (mid, hi)
    return 0.5 * (lo + hi)


def pipe_critical_rpm(model: Model, rop: float, lo: float, hi: float, mode: int = 1,
                      rtol: float = 1e-10) -> tuple[float, complex]:
    """(critical table speed in rev/min, its root s̄ on the imaginary axis) of the pipe's
    ``mode``-th torsional mode (fixed-free: s̄ near i(2 mode − 1)π/2) under the wave equation:
    bisection in [lo, hi] rpm on the sign of Re s̄ of that root, tracked by Newton's method."""
    guess = [1j * (2 * mode - 1) * math.pi / 2]

    def stable(rpm):
        s = pipe_root(guess[0], pipe_numbers(model, rop, rpm * math.pi / 30))
        guess[0] = complex(0.0, s.imag)  # follow the root along the bisection
        return s.real < 0

    rpm = critical_rpm(stable, lo, hi, rtol)
    return rpm, pipe_root(guess[0], pipe_numbers(model, rop, rpm * math.pi / 30))
