"""Reduced bases of a model: k complex modes, with or without residual static modes.

    basis = reduced_basis(model, omega, 8)                                # the 8 lowest modes
    basis = reduced_basis(model, omega, 8, load_patterns=[b])             # + K⁻¹ b exactly

The reduced model's state is y = [ė; e] ≈ 2 Re(R q) with the retained complex modes (Im λ > 0;
their conjugates are implied) and q̇ = Λ q + L1ᵀ f (docs/theory/equations.md, the reduction).
The static correction adds, for each load pattern, the part of its static response outside the
retained shapes (a residual static mode), so that a constant or slowly varying force is exact at
steady state whatever the mode count. The compiled reduced right-hand side is
dsfem.dynamics.rhs; Dynamics(model, modes=k) builds its basis here.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from dsfem.errors import InputError
from dsfem.model.eigen import FAMILIES, complex_modes, energy_fractions


@dataclass
class ReducedBasis:
    """k complex modes (Im λ > 0), right/left vectors with LᵀAR = I.

    Without a static correction these are the `retained` lowest modes of the model. With one
    (reduced_basis(..., load_patterns=...), see _static_correction) the retained modes come
    first, unchanged, followed by `static_vectors` residual static modes (one oscillator per
    load pattern, or two real modes if it is overdamped) that carry the truncated modes' static
    flexibility. A real eigenvalue is stored as a mode with a real shape and half its left
    vector, so that 2 Re(R q) still rebuilds it.
    """

    eigenvalues: np.ndarray  # (k,)
    right: np.ndarray  # (2n, k), rows [velocities; displacements]
    left: np.ndarray  # (2n, k)
    families: list[str]
    A: np.ndarray = field(repr=False)  # the state-space A (docs/theory/equations.md)
    retained: int = 0  # modes asked for (k without a static correction)
    static_vectors: int = 0  # modes added by the static correction

    @property
    def k(self) -> int:
        return self.eigenvalues.shape[0]

    def project(self, y_phys: np.ndarray) -> np.ndarray:
        """Modal coordinates q of a physical state y = [ė; e]: q = Lᵀ A y (by LᵀAR = I)."""
        return self.left.T @ (self.A @ y_phys)

    def to_physical(self, q: np.ndarray) -> np.ndarray:
        return 2.0 * np.real(self.right @ q)


def _family_blocks_decoupled(model) -> bool:
    """True when M, K, G and C couple no two families (axial, lateral, torsional): then every
    non-degenerate mode lives in one family and its other rows are zero but for round-off."""
    fam = model.dof_family
    off = fam[:, None] != fam[None, :]
    for mat in (model.mass, model.stiffness, model.gyroscopic, model.damping):
        scale = np.abs(mat).max()
        if scale > 0 and np.abs(mat[off]).max() > 1e-12 * scale:
            return False
    return True


def _clean_families(model, right, left, A, families):
    """Zero the round-off rows of each mode outside its family (when the families decouple) and
    keep each lᵀAr (1, or ½ for a real mode): the reduced model then sees exactly zero lateral
    state in a torsional-axial basis, so its local right-hand side skips the lateral couplings
    exactly."""
    if not _family_blocks_decoupled(model):
        return right, left
    fam2 = np.tile(model.dof_family, 2)
    right, left = right.copy(), left.copy()
    for j, f in enumerate(families):
        other = fam2 != f
        before = left[:, j] @ (A @ right[:, j])
        for vec in (right[:, j], left[:, j]):
            size = np.abs(vec).max()
            if size > 0 and np.abs(vec[other]).max() <= 1e-8 * size:
                vec[other] = 0.0
        left[:, j] *= before / (left[:, j] @ (A @ right[:, j]))
    return right, left


_COMPLEX_MODES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def reduced_basis(model, omega: float, count: int, families=None,
                  load_patterns=None) -> ReducedBasis:
    """The `count` lowest modes, optionally only of the given families (e.g. torsional, axial).

    load_patterns: force vectors b (n each) whose static response K⁻¹ b must be represented
    exactly (static, residual-flexibility correction): each adds the part of K⁻¹ b outside the
    retained shapes to the basis (docs/theory/equations.md; see ReducedBasis).
    """
    if count < 1:
        raise InputError(f"modes = {count}: must be an integer >= 1")
    # one eigen-solution per model and speed: --modes auto builds many bases of one model
    per_model = _COMPLEX_MODES.setdefault(model, {})
    if float(omega) not in per_model:
        per_model.clear()
        per_model[float(omega)] = complex_modes(model, omega)
    cm = per_model[float(omega)]
    n = model.n_dof
    frac = energy_fractions(model, cm.right[n:])
    fam = [FAMILIES[int(k)] for k in np.argmax(frac, axis=1)]
    idx = [i for i, f in enumerate(fam) if families is None or f in families]
    if count > len(idx):
        raise InputError(f"modes = {count}: the model has only {len(idx)} modes"
                         + (f" of families {', '.join(families)}" if families else ""))
    idx = np.array(idx[:count])
    fams = [fam[i] for i in idx]
    right, left = _clean_families(model, cm.right[:, idx], cm.left[:, idx], cm.A, fams)
    basis = ReducedBasis(cm.eigenvalues[idx], right, left, fams, cm.A, retained=count)
    if load_patterns is not None and len(load_patterns):
        basis = _static_correction(model, cm, basis,
                                   np.asarray(load_patterns, float).reshape(-1, n))
    return basis


def _static_correction(model, cm, basis: ReducedBasis, patterns: np.ndarray) -> ReducedBasis:
    """Add residual static modes: state-space Petrov-Galerkin on span{retained modes, P[0; d],
    P[d; 0]} for each static shape d = K⁻¹ b, P the projector that removes the retained modes
    (P y = y − 2 Re(R Lᵀ A y)).

    The static state y* = [0; d] lies in the span, so the reduced statics are exact; the extra
    vectors are A-orthogonal to the retained left vectors and the test vectors to the retained
    right ones, so the retained modes (eigenvalues and shapes) stay exactly as they were and the
    extra block is a small separate pencil (2 states per pattern: an oscillator whose
    frequency is the static shape's, after the retained modes are taken out)."""
    n = model.n_dof
    A, B = cm.A, cm.B
    Rk, Lk = basis.right, basis.left
    static = np.linalg.solve(model.stiffness, patterns.T)  # n x s
    raw = []
    for d in static.T:
        if np.any(d != 0.0):
            z = np.zeros(n)
            raw += [np.concatenate([z, d]), np.concatenate([d, z])]  # [0; d] first: the statics
    if not raw:
        return basis
    raw = np.array(raw).T  # 2n x 2s
    V, W = raw.copy(), raw.copy()
    for _ in range(2):  # twice: one pass leaves cancellation errors of the large K block
        V -= 2.0 * np.real(Rk @ (Lk.T @ (A @ V)))
        W -= 2.0 * np.real(Lk @ (Rk.T @ (A.T @ W)))
    # keep only new directions: not carried by the retained modes (e.g. when every mode is
    # kept) nor by an earlier pattern (e.g. an extra pattern parallel to the external force)
    keep, ortho = [], []
    for j in range(V.shape[1]):
        v = V[:, j] / np.linalg.norm(raw[:, j])
        size = np.linalg.norm(v)
        for _ in range(2):
            for o in ortho:
                v = v - o * (o @ v)
        if np.linalg.norm(v) > 1e-8 * max(size, 1e-300) and size > 1e-8:
            keep.append(j)
            ortho.append(v / np.linalg.norm(v))
    if not keep:
        return basis
    V, W = V[:, keep], W[:, keep]
    A_s, B_s = W.T @ A @ V, W.T @ B @ V
    mu, vl, vr = sla.eig(B_s, A_s, left=True, right=True)
    lam = -mu
    tol = 1e-9 * max(1.0, np.abs(lam).max())
    real = np.abs(lam.imag) <= tol
    idx = np.nonzero((lam.imag > tol) | real)[0]
    lam, vl, vr, real = lam[idx], vl[:, idx], vr[:, idx], real[idx]
    l_s = vl.conj()
    for j in np.nonzero(real)[0]:  # real shapes and left vectors for a real eigenvalue
        lam[j] = lam[j].real
        for vec in (vr[:, j], l_s[:, j]):
            big = vec[np.argmax(np.abs(vec))]
            vec /= big / abs(big)
            vec.imag = 0.0
    l_s = l_s / np.einsum("im,ij,jm->m", l_s, A_s, vr)
    l_s[:, real] *= 0.5  # y = 2 Re(r q) rebuilds a real mode too
    if np.any(lam.real > 1e-9 * np.abs(lam).max()):
        raise RuntimeError("static correction: the residual modes are unstable "
                           f"(eigenvalues {lam}); use static_correction=False")
    right_s, left_s = V @ vr, W @ l_s
    frac = energy_fractions(model, right_s[n:])
    fams_s = [FAMILIES[int(k)] for k in np.argmax(frac, axis=1)]
    right_s, left_s = _clean_families(model, right_s, left_s, A, fams_s)
    return ReducedBasis(np.concatenate([basis.eigenvalues, lam]), np.hstack([Rk, right_s]),
                        np.hstack([Lk, left_s]), basis.families + fams_s, A,
                        retained=basis.retained, static_vectors=int(lam.size))
