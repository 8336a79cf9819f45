"""Eigenproblems of the assembled string that the layers above share (docs/theory/equations.md): the
state-space pencil, its complex modes with left vectors, the kinetic-energy family of a mode
shape and its whirl direction, and the check that the static state is stable.

State space, y = [ė; e]:  A ẏ + B y = 0,  A = [[M, 0], [0, K]], B = [[ΩG + C, K], [−K, 0]]
(with a top drive, whose free rigid-body rotation makes K singular: A = [[M, 0], [0, I]],
B = [[ΩG + C, K], [−I, 0]]). Right and left eigenvectors of (λA + B) r = 0 are normalised so
that LᵀAR = I. The labelled modal analysis and the Campbell diagram are dsfem.analysis.modes;
the reduced modal models of dsfem.dynamics use the complex modes from here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from dsfem.errors import InputError
from dsfem.model.assembly import band_cholesky, hold_dof
from dsfem.model.drillstring import check_dense_memory

#: the families a mode is labelled with, in the column order of energy_fractions
FAMILIES = ("axial", "lateral", "torsional")


@dataclass
class ComplexModes:
    """Modes of the state-space problem with Im λ > 0, sorted by |Im λ|."""

    eigenvalues: np.ndarray  # (m,) complex λ (rad/s)
    right: np.ndarray  # (2n, m) R
    left: np.ndarray | None  # (2n, m) L, with Lᵀ A R = I (None: not asked for)
    A: np.ndarray
    B: np.ndarray

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.abs(self.eigenvalues.imag) / (2 * np.pi)

    @property
    def damping_ratios(self) -> np.ndarray:
        lam = self.eigenvalues
        return -lam.real / np.abs(lam)


def state_space(model, omega: float):
    """(A, B) of docs/theory/equations.md at table speed `omega` (rad/s), damping included."""
    M, K, G = model.mass, model.stiffness, model.gyroscopic
    n = M.shape[0]
    Z = np.zeros((n, n))
    C = omega * G + (model.damping if model.damped else 0.0)
    if model.floating:
        # K is singular (the string turns freely as a whole with a top drive, or drifts axially
        # under a constant hook load): [[M, 0], [0, K]] would make the pencil singular, so the
        # second row is the plain kinematic identity λ e − ė = 0 instead
        I = np.eye(n)
        return np.block([[M, Z], [Z, I]]), np.block([[C, K], [-I, Z]])
    A = np.block([[M, Z], [Z, K]])
    B = np.block([[C, K], [-K, Z]])
    return A, B


def complex_modes(model, omega: float, left: bool = True) -> ComplexModes:
    """Solve (λA + B) r = 0; keep Im λ > 0. With left vectors (left=True, for the reduced
    models' projection) normalised LᵀAR = I; without (left=False: a modal analysis, which uses
    only R; LAPACK then skips about a quarter of the work) ComplexModes.left is None."""
    check_dense_memory(2 * model.n_dof, DENSE_STATE_COPIES, "the dense state-space eigenproblem",
                       "use fewer elements")
    A, B = state_space(model, omega)
    if left:
        mu, vl, vr = sla.eig(B, A, left=True, right=True)  # B r = μ A r, μ = −λ
    else:
        mu, vr = sla.eig(B, A)
    lam = -mu
    require_finite(lam, "modes")
    keep = lam.imag > 1e-9 * max(1.0, np.abs(lam).max())
    order = np.lexsort((lam[keep].real, np.abs(lam[keep].imag)))
    lam, vr = lam[keep][order], vr[:, keep][:, order]
    if not left:
        return ComplexModes(eigenvalues=lam, right=vr, left=None, A=A, B=B)
    vl = vl[:, keep][:, order]
    # scipy's left vectors satisfy vlᴴ (B − μA) = 0, i.e. Lᵀ = vlᴴ. Normalise lᵀ A r = 1 per mode.
    L = vl.conj()
    scale = np.einsum("im,ij,jm->m", L, A, vr)
    L = L / scale
    return ComplexModes(eigenvalues=lam, right=vr, left=L, A=A, B=B)


def energy_fractions(model, shapes: np.ndarray) -> np.ndarray:
    M = model.sparse(model.mass_band)  # sparse: also for meshes too large for dense matrices
    fam = model.dof_family
    out = np.zeros((shapes.shape[1], 3))
    for k, name in enumerate(FAMILIES):
        idx = np.nonzero(fam == name)[0]
        sub = shapes[idx]
        out[:, k] = np.real(np.sum(sub.conj() * (M[idx][:, idx] @ sub), axis=0))
    total = out.sum(axis=1, keepdims=True)
    return out / np.where(total > 0, total, 1.0)


def whirl_directions(model, shapes: np.ndarray, omega: float) -> list[str | None]:
    """Forward if the lateral orbits turn with the spin (+X, from Y towards Z)."""
    v = shapes[model.dof_names == "v"]
    w = shapes[model.dof_names == "w"]
    # mean angular momentum of the orbit ∝ −Im(conj(v̂) ŵ) for time dependence e^{+iωt}
    h = -np.imag(np.sum(v.conj() * w, axis=0))
    scale = np.sum(np.abs(v) ** 2 + np.abs(w) ** 2, axis=0)
    out = []
    for hk, sk in zip(h, scale):
        if omega <= 0 or sk == 0 or abs(hk) < 1e-6 * sk:
            out.append(None)
        else:
            out.append("forward" if hk * np.sign(omega) > 0 else "backward")
    return out


#: the dense state-space eigenproblem holds about this many (2n x 2n) float64 arrays at once
#: (A, B, the complex left and right vectors, LAPACK's work copies)
DENSE_STATE_COPIES = 10.0


def check_stable_statics(model) -> None:
    """Raise BucklingError (dsfem.model.drillstring) if the string buckles at its W0, and a ValueError if the
    rest of K is not positive definite either (a numerically singular model). With a top drive
    the string may turn freely as a whole (a rigid-body torsional mode, ω = 0): K is checked with
    the top's torsional DOF held."""
    model.check_buckling()
    k = model.stiffness_band.copy()
    p = model.half_bandwidth
    if model.has_top_drive:
        hold_dof(k, p, model.top_torsion_dof)
    if model.top_axial_dof >= 0:  # a constant hook load: the string may drift axially as a whole
        hold_dof(k, p, model.top_axial_dof)
    if not band_cholesky(k, p, np.zeros((p + 1, k.shape[1]))):
        raise InputError("the stiffness matrix K = Ke + Kg is not positive definite though the "
                         "lateral buckling check passed: the model is numerically singular; "
                         "check the sections' lengths, diameters and elements")


def require_finite(values, what: str) -> None:
    bad = int(np.count_nonzero(~np.isfinite(values)))
    if bad:
        raise InputError(
            f"{what}: {bad} of {np.size(values)} eigenvalues are not finite (the mass or stiffness "
            "matrix is numerically singular: very different section sizes, or a section too short "
            "or too thin for its elements); no modes can be trusted")
