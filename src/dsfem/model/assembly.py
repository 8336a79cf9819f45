"""Global assembly in compiled code: element loop, generated kernels, scatter into band storage.

Storage: a general band matrix with half-bandwidth p stored LAPACK-style, ab[p + i - j, j] =
A[i, j], shape (2p + 1, n). Constrained DOFs are removed before assembly (dofmap entry −1), which
keeps the band. Band helpers (matvec, Cholesky solve) live here too so that the integrators can
call them from numba.

Note on the numba cache: functions here inline the kernels imported from dsfem.generated; numba's
cache only watches this file, so `make derive` clears the cache when generated/ changes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dsfem.generated import (
    DOF_NAMES,
    LINEAR_MATRICES,
    PROP_NAMES,
    axial_bending_energy,
    axial_bending_force,
    axial_load_unit,
    coupling_force,
    linear_matrices,
    mass_coupling,
    prestress_force,
)
from dsfem.generated.state_kernels import MASS_COUPLING_NONZERO

# The kernel contract (dsfem.generated), read here once for the runtime:
#: coordinates of an element (its kernels' local vectors), DOF_NAMES order
ELEMENT_DOFS = len(DOF_NAMES)
#: a node's coordinates: DOF_NAMES lists node 1's then node 2's, each name the coordinate
#: followed by its node number
NODE_DOFS = tuple(name[:-1] for name in DOF_NAMES[:ELEMENT_DOFS // 2])
DOFS_PER_NODE = len(NODE_DOFS)
if DOF_NAMES != tuple(f"{name}{node}" for node in (1, 2) for name in NODE_DOFS):
    raise ImportError(f"dsfem.generated.DOF_NAMES = {DOF_NAMES}: expected node 1's coordinates, "
                      "then node 2's, each name followed by its node number")
#: the bending coordinates of a node
BENDING_DOFS = ("v", "w", "theta_y", "theta_z")
#: local indices of the bending coordinates at both nodes
_BENDING_LOCAL = tuple(i for i, name in enumerate(DOF_NAMES) if name[:-1] in BENDING_DOFS)
# LINEAR_MATRICES (generated): the constant matrices, in the order of assemble_linear's stack


def half_bandwidth(dofmap: np.ndarray) -> int:
    p = 0
    for row in dofmap:
        free = row[row >= 0]
        if free.size:
            p = max(p, int(free.max() - free.min()))
    return p


@njit(cache=True)
def _scatter_matrix(local, dofs, p, ab):
    for a in range(ELEMENT_DOFS):
        i = dofs[a]
        if i < 0:
            continue
        for b in range(ELEMENT_DOFS):
            j = dofs[b]
            if j < 0:
                continue
            ab[p + i - j, j] += local[a, b]


#: the entries of mass_coupling's 12x12 that are not identically zero (16 of 144: Mc is linear
#: in w and θy and couples φ with v and θz only), as (row, column) columns of one array
_MC_PATTERN = np.array(MASS_COUPLING_NONZERO, dtype=np.int64).T.copy()


@njit(cache=True)
def _scatter_pattern(local, dofs, p, ab, pattern):
    """_scatter_matrix over the entries pattern[0, k], pattern[1, k] of local only: the same
    sums when every other entry is zero (adding 0.0 changes no value), at the cost of the
    non-zero entries (the band entries an element touches are distinct, so the order of the
    additions into each is the element order either way)."""
    for k in range(pattern.shape[1]):
        a = pattern[0, k]
        b = pattern[1, k]
        i = dofs[a]
        j = dofs[b]
        if i >= 0 and j >= 0:
            ab[p + i - j, j] += local[a, b]


@njit(cache=True)
def _scatter_vector(local, dofs, out):
    for a in range(ELEMENT_DOFS):
        i = dofs[a]
        if i >= 0:
            out[i] += local[a]


@njit(cache=True)
def assemble_linear(props, dofmap, n, p):
    """Constant matrices (LINEAR_MATRICES order) in band storage, shape
    (len(LINEAR_MATRICES), 2p+1, n)."""
    count = len(LINEAR_MATRICES)
    out = np.zeros((count, 2 * p + 1, n))
    buf = np.empty((count, ELEMENT_DOFS, ELEMENT_DOFS))
    for el in range(props.shape[0]):
        dofs = dofmap[el]
        linear_matrices(props[el], buf)
        for k in range(count):
            _scatter_matrix(buf[k], dofs, p, out[k])
    return out


@njit(cache=True)
def assemble_static_loads(props, load_intensity, dofmap, n):
    """(gravity load, prestress internal force) over all DOFs of dofmap's numbering."""
    grav = np.zeros(n)
    pre = np.zeros(n)
    buf = np.empty(ELEMENT_DOFS)
    for el in range(props.shape[0]):
        axial_load_unit(props[el], buf)
        for a in range(ELEMENT_DOFS):
            buf[a] *= load_intensity[el]
        _scatter_vector(buf, dofmap[el], grav)
        prestress_force(props[el], buf)
        _scatter_vector(buf, dofmap[el], pre)
    return grav, pre


@njit(cache=True)
def has_bending(local):
    """True if any bending coordinate of an element's local vector is non-zero: the skip rule of
    the state-dependent terms, which vanish identically without bending."""
    for a in _BENDING_LOCAL:
        if local[a] != 0.0:
            return True
    return False


def bending_mask(dofmap: np.ndarray, n: int) -> np.ndarray:
    """1.0 on the free DOFs that are an element's bending coordinate (has_bending's), else 0."""
    mask = np.zeros(n)
    local = dofmap[:, list(_BENDING_LOCAL)]
    mask[local[local >= 0]] = 1.0
    return mask


#: any_bending scans in blocks of this many DOFs: branch-free inside a block (it vectorises: the
#: scan of an all-zero lateral state, its common case, is 4x faster than a test per DOF), with an
#: exit between blocks (a bending state is found in the first block)
_SCAN_BLOCK = 128


@njit(cache=True)
def any_bending(mask, e, ed):
    """True if a bending DOF (mask of bending_mask) of e or ė is non-zero: exactly when some
    element has bending (has_bending of its e or ė), one pass instead of the element loop's
    gathers, for a string whose lateral state is exactly zero (axial-torsional runs)."""
    n = mask.shape[0]
    full = n - n % _SCAN_BLOCK
    for start in range(0, full, _SCAN_BLOCK):
        hit = 0
        for i in range(start, start + _SCAN_BLOCK):
            hit |= ((e[i] != 0.0) | (ed[i] != 0.0)) & (mask[i] != 0.0)
        if hit != 0:
            return True
    hit = 0
    for i in range(full, n):
        hit |= ((e[i] != 0.0) | (ed[i] != 0.0)) & (mask[i] != 0.0)
    return hit != 0


@njit(cache=True)
def gather(x, dofs, local):
    for a in range(ELEMENT_DOFS):
        i = dofs[a]
        local[a] = x[i] if i >= 0 else 0.0


@njit(cache=True)
def add_state_terms(props, dofmap, p, e, ed, inertia_coupling, axial_bending, mass_ab, force,
                    loc_e, loc_ed, buf_m, buf_v):
    """Add the state-dependent terms into caller-owned storage.

    mass_ab += Σ −2Me(e) (band), force += coupling force(e, ė) − axial-bending force(e).
    Each coupling can be switched off (paper-exact linear model when both are False). Both
    terms vanish identically when an element has no bending (v, w, θy, θz and their rates all
    zero), as in a purely axial-torsional run; such elements are skipped, exactly. Returns True
    if any mass-coupling entry was added.
    """
    added = False
    for el in range(props.shape[0]):
        pr = props[el]
        dofs = dofmap[el]
        gather(e, dofs, loc_e)
        gather(ed, dofs, loc_ed)
        if not (has_bending(loc_e) or has_bending(loc_ed)):
            continue
        if inertia_coupling:
            added = True
            mass_coupling(pr, loc_e, buf_m)
            _scatter_pattern(buf_m, dofs, p, mass_ab, _MC_PATTERN)
            coupling_force(pr, loc_e, loc_ed, buf_v)
            _scatter_vector(buf_v, dofs, force)
        if axial_bending:
            axial_bending_force(pr, loc_e, buf_v)
            for a in range(ELEMENT_DOFS):
                buf_v[a] = -buf_v[a]
            _scatter_vector(buf_v, dofs, force)
    return added


#: Gauss-Legendre points per element of the axial-bending force by quadrature: U_nl's integrand
#: ½EA ũ′s + ⅛EA s², s = v′² + w′², is of degree 8 in x on an element (v′, w′ quadratic, ũ′
#: constant), which 5 points integrate exactly (docs/theory/energies.md)
AB_GAUSS_POINTS = 5


def ab_gauss_table(points: int) -> np.ndarray:
    """(5, points): the Gauss points ξ on [0, 1], their weights on [0, 1] and the factors of the
    Hermite shape derivatives, v′ = (6ξ² − 6ξ)/l (v1 − v2) + (1 − 4ξ + 3ξ²) θz1 + (3ξ² − 2ξ) θz2
    (w′ alike with −θy, θy = −w′), the shapes of derive/symbolic.py."""
    x, w = np.polynomial.legendre.leggauss(points)
    xi = 0.5 * (x + 1.0)
    return np.array([xi, 0.5 * w, 6.0 * xi * xi - 6.0 * xi, 1.0 - 4.0 * xi + 3.0 * xi * xi,
                     3.0 * xi * xi - 2.0 * xi])


_AB_GAUSS = ab_gauss_table(AB_GAUSS_POINTS)
_L_L, _L_A, _L_E = (PROP_NAMES.index(name) for name in ("l", "A", "E"))
(_U1, _V1, _W1, _TY1, _TZ1, _U2, _V2, _W2, _TY2, _TZ2) = (
    DOF_NAMES.index(name) for name in ("u1", "v1", "w1", "theta_y1", "theta_z1",
                                       "u2", "v2", "w2", "theta_y2", "theta_z2"))


@njit(cache=True)
def axial_bending_force_quadrature(pr, loc, out):
    """out −= ∂U_nl/∂e (N, N·m), the axial-bending internal force of one element, by Gauss
    quadrature of U_nl = ∫ EA [½ ũ′ s + ⅛ s²] dx (s = v′² + w′², ũ′ = (u2 − u1)/l) at
    AB_GAUSS_POINTS points, exact for this polynomial: the generated axial_bending_force to
    round-off in ~130 operations instead of its 1033 (tests/test_forcecost.py). loc: the
    element's 12 local coordinates (DOF_NAMES); pr: its properties (PROP_NAMES). Only the u, v,
    w, θy, θz entries of out change."""
    gauss = _AB_GAUSS
    l = pr[_L_L]
    il = 1.0 / l
    lea = l * pr[_L_A] * pr[_L_E]
    v1, v2, w1, w2 = loc[_V1], loc[_V2], loc[_W1], loc[_W2]
    ty1, ty2, tz1, tz2 = loc[_TY1], loc[_TY2], loc[_TZ1], loc[_TZ2]
    up = (loc[_U2] - loc[_U1]) * il
    dv = v1 - v2
    dw = w1 - w2
    gv = gtz1 = gtz2 = gw = gty1 = gty2 = gam = 0.0
    for q in range(AB_GAUSS_POINTS):
        d1 = gauss[2, q] * il
        d2 = gauss[3, q]
        d4 = gauss[4, q]
        vp = d1 * dv + d2 * tz1 + d4 * tz2
        wp = d1 * dw - d2 * ty1 - d4 * ty2
        s = vp * vp + wp * wp
        c = lea * gauss[1, q]
        a = c * (up + 0.5 * s)
        av = a * vp
        aw = a * wp
        gv += av * d1
        gtz1 += av * d2
        gtz2 += av * d4
        gw += aw * d1
        gty1 -= aw * d2
        gty2 -= aw * d4
        gam += c * s
    gu = 0.5 * gam * il  # ∂/∂u2 = −∂/∂u1 of Σ c ½ ũ′ s
    out[_U1] += gu
    out[_U2] -= gu
    out[_V1] -= gv
    out[_V2] += gv
    out[_W1] -= gw
    out[_W2] += gw
    out[_TY1] -= gty1
    out[_TY2] -= gty2
    out[_TZ1] -= gtz1
    out[_TZ2] -= gtz2


@njit(cache=True)
def add_state_terms_fused(props, dofmap, p, e, ed, inertia_coupling, axial_bending, mass_ab,
                          force, loc_e, loc_ed, buf_m, buf_v):
    """add_state_terms in one element loop and one scatter of the element force: mass_ab +=
    Σ −2Me(e) (band), force += coupling force(e, ė) − axial-bending force(e), the axial-bending
    force by quadrature (axial_bending_force_quadrature), the coupling terms by the generated
    kernels. The same skip rule (elements without bending add nothing, exactly) and the same
    answer to round-off; add_state_terms is the reference it is tested against. Returns True if
    any mass-coupling entry was added."""
    added = False
    for el in range(props.shape[0]):
        dofs = dofmap[el]
        gather(e, dofs, loc_e)
        gather(ed, dofs, loc_ed)
        if not (has_bending(loc_e) or has_bending(loc_ed)):
            continue
        pr = props[el]
        if inertia_coupling:
            added = True
            mass_coupling(pr, loc_e, buf_m)
            _scatter_pattern(buf_m, dofs, p, mass_ab, _MC_PATTERN)
            coupling_force(pr, loc_e, loc_ed, buf_v)
        else:
            for a in range(ELEMENT_DOFS):
                buf_v[a] = 0.0
        if axial_bending:
            axial_bending_force_quadrature(pr, loc_e, buf_v)
        _scatter_vector(buf_v, dofs, force)
    return added


@njit(cache=True)
def axial_bending_energy_total(props, dofmap, e):
    loc = np.empty(ELEMENT_DOFS)
    out = np.empty(1)
    total = 0.0
    for el in range(props.shape[0]):
        gather(e, dofmap[el], loc)
        axial_bending_energy(props[el], loc, out)
        total += out[0]
    return total


@njit(cache=True)
def mass_coupling_band(props, dofmap, p, e, n):
    ab = np.zeros((2 * p + 1, n))
    loc = np.empty(ELEMENT_DOFS)
    buf = np.empty((ELEMENT_DOFS, ELEMENT_DOFS))
    for el in range(props.shape[0]):
        gather(e, dofmap[el], loc)
        mass_coupling(props[el], loc, buf)
        _scatter_matrix(buf, dofmap[el], p, ab)
    return ab


# ---------------------------------------------------------------------------------- band algebra
def band_to_dense(ab: np.ndarray) -> np.ndarray:
    rows, n = ab.shape
    p = (rows - 1) // 2
    dense = np.zeros((n, n))
    for k in range(-p, p + 1):  # k = i - j
        j = np.arange(max(0, -k), min(n, n - k))
        dense[j + k, j] = ab[p + k, j]
    return dense


@njit(cache=True)
def _diagonal_span(ab, r):
    """Row r of band storage ab is the diagonal i − j = off = r − p; its entries inside the
    matrix are the columns lo..hi − 1, whose rows are lo + off..hi + off − 1."""
    p = (ab.shape[0] - 1) // 2
    n = ab.shape[1]
    off = r - p
    return off, max(0, -off), min(n, n - off)


@njit(cache=True)
def _diagonal_add(ab, r, x, scale, out):
    """out += scale · (diagonal r of A) ∘ x, the diagonal i − j = r − p: three contiguous
    slices (the slices let numba drop the negative-index checks and vectorise)."""
    off, lo, hi = _diagonal_span(ab, r)
    row = ab[r, lo:hi]
    xs = x[lo:hi]
    o = out[lo + off:hi + off]
    for j in range(hi - lo):
        o[j] += row[j] * (scale * xs[j])


@njit(cache=True)
def _diagonal2_sub(a, b, r, x, y, out):
    """out −= (diagonal r of A) ∘ x + (diagonal r of B) ∘ y, as _diagonal_add."""
    off, lo, hi = _diagonal_span(a, r)
    ar = a[r, lo:hi]
    br = b[r, lo:hi]
    xs = x[lo:hi]
    ys = y[lo:hi]
    o = out[lo + off:hi + off]
    for j in range(hi - lo):
        o[j] -= ar[j] * xs[j] + br[j] * ys[j]


@njit(cache=True)
def band_matvec_add(ab, x, scale, out):
    """out += scale * A x for A in band storage, diagonal by diagonal (row r of ab is the
    diagonal i − j = r − p; column by column the band's column is strided and the loop ran
    ~4x slower)."""
    for r in range(ab.shape[0]):
        _diagonal_add(ab, r, x, scale, out)


@njit(cache=True)
def band_matvec_add_rows(ab, x, scale, out, rows):
    """band_matvec_add over the diagonals `rows` of ab only: exact when the others are zero
    wherever x is not (see band_rows_reaching)."""
    for q in range(rows.shape[0]):
        _diagonal_add(ab, rows[q], x, scale, out)


@njit(cache=True)
def band_matvec2_sub(a, x, b, y, out):
    """out −= A x + B y for A, B in band storage of the same shape: one pass (the full model's
    linear forces K e + (ΩG + C) ė), diagonal by diagonal as band_matvec_add."""
    for r in range(a.shape[0]):
        _diagonal2_sub(a, b, r, x, y, out)


@njit(cache=True)
def band_matvec2_sub_rows(a, x, b, y, out, rows):
    """band_matvec2_sub over the diagonals `rows` only (as band_matvec_add_rows)."""
    for q in range(rows.shape[0]):
        _diagonal2_sub(a, b, rows[q], x, y, out)


def band_rows_reaching(bands, columns: np.ndarray) -> np.ndarray:
    """The rows of band storage (diagonals) on which any of `bands` has a non-zero entry in one
    of `columns` (a boolean mask over the columns), as int64: for x zero outside `columns`,
    A x is the sum over those diagonals alone, exactly."""
    hit = np.zeros(bands[0].shape[0], dtype=bool)
    for ab in bands:
        hit |= np.any(ab[:, columns] != 0.0, axis=1)
    return np.flatnonzero(hit).astype(np.int64)


@njit(cache=True)
def band_cholesky(ab, p, L):
    """Cholesky of the symmetric band matrix; L[k, j] = L(j + k, j), k = 0..p. False if not SPD."""
    n = ab.shape[1]
    for j in range(n):
        s = ab[p, j]
        for k in range(max(0, j - p), j):
            s -= L[j - k, k] * L[j - k, k]
        if not (s > 0.0):
            return False
        d = np.sqrt(s)
        L[0, j] = d
        for i in range(j + 1, min(n, j + p + 1)):
            s = ab[p + i - j, j]
            for k in range(max(0, i - p), j):
                s -= L[i - k, k] * L[j - k, k]
            L[i - j, j] = s / d
    return True


@njit(cache=True)
def band_cholesky_solve(L, p, b):
    """Solve (L Lᵀ) x = b in place, both passes column by column: each solved entry updates
    the ≤ p entries it enters, which are independent updates (the row form is a chain of
    dependent ones, bound by latency). The forward pass makes the row form's subtractions in
    its order; the backward pass in the reverse order (round-off). Zero entries (the lateral
    rows of an axial-torsional run) are skipped: they subtract zeros."""
    n = b.shape[0]
    for k in range(n):
        bk = b[k] / L[0, k]
        b[k] = bk
        if bk == 0.0:
            continue
        for d in range(1, min(p, n - 1 - k) + 1):
            b[k + d] -= L[d, k] * bk
    for k in range(n - 1, -1, -1):
        bk = b[k] / L[0, k]
        b[k] = bk
        if bk == 0.0:
            continue
        for d in range(1, min(p, k) + 1):  # b[k − d] −= L(k, k − d) b[k]
            b[k - d] -= L[d, k - d] * bk


def hold_dof(band: np.ndarray, p: int, j: int, diagonal: float = 1.0) -> None:
    """Hold free DOF j in a symmetric band matrix (band[p + i − j, j] = A[i, j]) in place: its
    row and column zero, its diagonal ``diagonal`` (e.g. a top drive's free rigid rotation,
    which leaves K singular, held so that definiteness tests see the rest)."""
    for r in range(band.shape[0]):
        i = j + r - p
        if 0 <= i < band.shape[1]:
            band[r, i] = 0.0
        band[r, j] = 0.0
    band[p, j] = diagonal

