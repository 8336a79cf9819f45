"""The full model at rest in a curved well: the stiff string's static state carried into the
dynamic model's node frames, and settled on the dynamic model's own equations
(docs/theory/well_dynamics_full.md).

    rest = rest_state(model)        # RestState: x (free DOFs), the stiff string, the residuals
    rest.x                          # the start of a simulation

The stiff string (dsfem.model.stiff_string, "rotating_off_bottom" off bottom, "drilling" on
bottom: the string at rest, no axial friction) gives the nodes' displacements in the global
frame; their projections on each node's (e2, e3) are the lateral DOFs (u and φ stay at the
prestressed state, whose tension is the same: w cos I integrated from the bit). The two models
discretise the same string differently (chords with kinks against node frames with the
curvature load made explicit, a linear penalty against the contact law's quadratic onset), so
the carried state is not exactly at rest in the dynamic model: Newton on the dynamic model's
static equations, K x = f_static + Q_wall(x), from it (a few iterations) settles it. The
torsional DOFs stay at 0 (no torque at rest; with a top drive they have no static stiffness).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded

from dsfem.errors import StaticsError
from dsfem.model.assembly import ELEMENT_DOFS, add_state_terms
from dsfem.model.borehole import Borehole
from dsfem.model.stiff_string import StiffString, stiff_string

#: Newton stops when the largest force residual is below this share of the largest nodal weight
FORCE_RTOL = 1e-10
MAX_NEWTON = 200


@dataclass
class RestState:
    """The dynamic model at rest in the curved hole: x (free DOFs), the stiff string it came
    from, the normal force per node of both (N), Newton's iterations and the largest residual
    of the carried state before them (N)."""

    x: np.ndarray
    stiff: StiffString
    normal_force: np.ndarray
    stiff_normal_force: np.ndarray
    iterations: int
    carried_residual: float

    @property
    def contact_force_difference(self) -> float:
        """max |N_dynamic − N_stiff| / max N_stiff over the nodes."""
        return float(np.max(np.abs(self.normal_force - self.stiff_normal_force))
                     / max(float(np.max(self.stiff_normal_force)), 1e-300))


def static_forces(model, hole: Borehole, x: np.ndarray, tangent: bool = True,
                  axial_bending: bool = True):
    """(residual K x − f_static − Q_wall(x, 0) + f_ab(x), its tangent band K − ∂Q/∂x or None)
    of the model at rest (N); f_ab the nonlinear axial-bending force (the dynamics' default
    physics, dsfem.dynamics.integrate.DynamicsOptions; its tangent is left out of the band: it
    is second order in the small lateral slopes, and Newton converges with it linearly)."""
    K = model.stiffness_band
    grav, pre = model.static_loads
    f = grav - pre + hole.lateral_load
    if model.bit_axial_dof >= 0:
        f[model.bit_axial_dof] -= model.config.bit.applied_wob
    q = np.zeros(model.n_dof)
    band = K.copy() if tangent else None
    hole.add_contact(x, np.zeros_like(x), q, band)
    p = model.half_bandwidth
    kx = np.zeros(model.n_dof)
    n = model.n_dof
    for k in range(-p, p + 1):  # band[p + i − j, j] = K[i, j], j = i + k
        i = np.arange(max(0, -k), min(n, n - k))
        kx[i] += K[p - k, i + k] * x[i + k]
    if axial_bending:
        from_state = np.zeros(model.n_dof)
        add_state_terms(model.mesh.props, model.dofmap, p, x, np.zeros_like(x), False, True,
                        np.zeros((2 * p + 1, n)), from_state, np.empty(ELEMENT_DOFS),
                        np.empty(ELEMENT_DOFS), np.empty((ELEMENT_DOFS, ELEMENT_DOFS)),
                        np.empty(ELEMENT_DOFS))
        q += from_state
    return kx - f - q, band


def rest_state(model, stiff: StiffString | None = None) -> RestState:
    """The model (with a curved reference, model.curve) at rest in the hole, started from the
    stiff string at rest (module doc)."""
    if model.curve is None:
        raise StaticsError("rest_state: the model has no curved reference (no survey)")
    cfg = model.config
    if stiff is None:
        operation = "drilling" if cfg.bit.on_bottom else "rotating_off_bottom"
        stiff = stiff_string(cfg, operation)
    hole = Borehole(model, omega=0.0)
    x = model.curve.node_state(model, stiff.displacement)
    solve = np.flatnonzero(model.dof_family != "torsional")
    p = model.half_bandwidth
    scale = float(np.max(model.mesh.load_intensity * np.diff(model.mesh.node_x))) + 1.0
    res, band = static_forces(model, hole, x)
    carried = float(np.max(np.abs(res)))
    for it in range(MAX_NEWTON):
        r0 = float(np.max(np.abs(res[solve])))
        if r0 <= FORCE_RTOL * scale:
            break
        sub = _sub_band(band, solve, p)
        dx = -solve_banded((p, p), sub, res[solve], check_finite=False)
        # a step moves no node across more than the hole's clearance (the wall is a penalty:
        # Newton from a state off the wall would otherwise overshoot through it)
        reach = float(np.max(hole.clearance[hole.active])) if hole.has_wall else np.inf
        step = min(1.0, reach / max(float(np.max(np.abs(dx))), 1e-300))
        x[solve] += step * dx
        res, band = static_forces(model, hole, x)
    else:
        raise StaticsError(f"the full model at rest in the curved hole: Newton did not settle "
                           f"(largest residual {r0:.3g} N)")
    return RestState(x=x, stiff=stiff, normal_force=hole.normal_force(x),
                     stiff_normal_force=stiff.contact_force, iterations=it,
                     carried_residual=carried)


def _sub_band(band: np.ndarray, keep: np.ndarray, p: int) -> np.ndarray:
    """The band of the matrix restricted to the DOFs ``keep`` (sorted; dropping DOFs keeps the
    band inside p)."""
    n = band.shape[1]
    full_index = -np.ones(n, dtype=np.int64)
    full_index[keep] = np.arange(len(keep))
    out = np.zeros((2 * p + 1, len(keep)))
    for r in range(2 * p + 1):
        j = np.arange(n)
        i = j + r - p
        ok = (i >= 0) & (i < n)
        i, j = i[ok], j[ok]
        ok = (full_index[i] >= 0) & (full_index[j] >= 0)
        ii, jj = full_index[i[ok]], full_index[j[ok]]
        inside = np.abs(ii - jj) <= p
        out[p + ii[inside] - jj[inside], jj[inside]] = band[r, j[ok][inside]]
    return out
