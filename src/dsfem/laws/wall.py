"""The wall of the held-lateral model: static and kinetic friction on the axial and torsional
DOFs of every node that lies on the wall (docs/theory/well_dynamics.md).

    wall = held_wall(model, omega)          # HeldWall: per contact node its props and DOFs
    add_wall_forces(wall.props, wall.dofs, ed, f)            # in the right-hand side
    add_wall_tangent(wall.props, wall.dofs, ed, cg, S, p)    # in generalized-α's Newton matrix

With the lateral DOFs held (``[dynamics] lateral = "held"``) the string's lateral state is its
static state in the hole: the stiff string at rest (dsfem.model.stiff_string), whose nodal
contact forces are the normal forces N_j the wall presses on the nodes with, at the contact
radius r_j (a tool joint's where the section has them, a stabilizer's blades at its node). The
friction law (derive/wall.py) acts against each contact point's whole sliding velocity: axial,
the trip speed plus u̇_j, and around, r_j (Ω + φ̇_j), with the interval's static coefficient
μs (``static_friction``) at rest falling to the kinetic one μk (``friction``) over the Stribeck
speed, and a regularised stick (``[dynamics] wall_regularisation_speed``).

The stiff string rather than the soft string: its N is at the nodes the dynamics have, it
carries the bending stiffness and the clearance (a pipe in the build section touches at its tool
joints, not along its length), and it is the static state the issue's held model starts from. On
examples/j_well.toml its rotating surface torque is 0.9 % below the soft string's
(docs/theory/wells.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from dsfem.errors import InputError
from dsfem.generated.wall_kernels import (
    PROP_NAMES as WALL_PROP_NAMES,
    wall_friction_damping,
    wall_friction_force,
)
from dsfem.model.stiff_string import StiffSetup, stiff_string
from dsfem.model.well import interval_index

#: the props columns (dsfem.generated.wall_kernels.PROP_NAMES)
(W_NORMAL, W_STATIC, W_KINETIC, W_RADIUS, W_STRIBECK, W_REG, W_OMEGA, W_TRIP) = range(
    len(WALL_PROP_NAMES))


@dataclass(frozen=True)
class HeldWall:
    """The held model's contact nodes: props (k, WALL_PROP_NAMES), dofs (k, 2) the free (u, φ)
    DOFs of each (−1: held), nodes (k,) their paper node numbers, md (k,) their depths (m),
    and the static state's hook load and rotating torques (N, N m)."""

    props: np.ndarray
    dofs: np.ndarray
    nodes: np.ndarray
    md: np.ndarray

    @property
    def normal_force(self) -> np.ndarray:
        return self.props[:, W_NORMAL]

    @property
    def breakaway_torque(self) -> float:
        """μs Σ N r (N m): the torque that starts the string at rest turning."""
        p = self.props
        return float(np.sum(p[:, W_STATIC] * p[:, W_NORMAL] * p[:, W_RADIUS]))

    @property
    def sliding_torque(self) -> float:
        """μk Σ N r (N m): the wall's torque on the string rotating fast, fully sliding."""
        p = self.props
        return float(np.sum(p[:, W_KINETIC] * p[:, W_NORMAL] * p[:, W_RADIUS]))


def held_wall(model, omega: float) -> HeldWall:
    """The held model's wall at table speed omega (rad/s): the stiff string at rest in the hole
    (rotating off bottom, or drilling at W0 with the bit on bottom) gives each node's normal
    force; nodes it does not press on are left out."""
    cfg = model.config
    if not cfg.has_hole:
        raise InputError('dynamics.lateral = "held": needs a wall (give [[wellbore.intervals]] '
                         "with the hole's diameter and friction by depth, or every section's "
                         "hole_diameter)")
    setup = StiffSetup(cfg)
    operation = "drilling" if cfg.bit.on_bottom and cfg.bit.applied_wob > 0 else "rotating_off_bottom"
    state = stiff_string(cfg, operation, setup=setup)
    md = setup.md
    intervals = cfg.wellbore.intervals
    if intervals:
        index = interval_index(intervals, md)
        static = np.array([iv.static_friction for iv in intervals])[index]
        kinetic = np.array([iv.friction for iv in intervals])[index]
    else:  # a straight hole's wall: the contact law's one coefficient
        static = kinetic = np.full(md.size, cfg.wellbore.contact.friction)
    dyn = cfg.dynamics
    touching = np.flatnonzero(state.contact_force > 0.0)
    props = np.zeros((touching.size, len(WALL_PROP_NAMES)))
    props[:, W_NORMAL] = state.contact_force[touching]
    props[:, W_STATIC] = static[touching]
    props[:, W_KINETIC] = kinetic[touching]
    props[:, W_RADIUS] = setup.contact_radius[touching]
    props[:, W_STRIBECK] = dyn.wall_stribeck_speed
    props[:, W_REG] = dyn.wall_regularisation_speed
    props[:, W_OMEGA] = omega
    props[:, W_TRIP] = dyn.trip_speed
    nodes = touching + 1
    dofs = np.array([[model.dof(int(j), "u"), model.dof(int(j), "phi")] for j in nodes],
                    dtype=np.int64).reshape(-1, 2)
    return HeldWall(props=props, dofs=dofs, nodes=nodes, md=md[touching])


@njit(cache=True)
def _gather2(ed, dofs, node, loc):
    for a in range(2):
        d = dofs[node, a]
        loc[a] = ed[d] if d >= 0 else 0.0


@njit(cache=True)
def add_wall_forces(props, dofs, ed, f):
    """f += the wall friction on each contact node's (u, φ) at the rates ed (N, N m)."""
    loc = np.empty(2)
    out = np.empty(2)
    for node in range(props.shape[0]):
        _gather2(ed, dofs, node, loc)
        wall_friction_force(props[node], loc, out)
        for a in range(2):
            d = dofs[node, a]
            if d >= 0:
                f[d] += out[a]


@njit(cache=True)
def add_wall_tangent(props, dofs, ed, cg, S, p):
    """S −= cg ∂Q/∂ė of the wall friction (band S[p + i − j, j], half-bandwidth p)."""
    loc = np.empty(2)
    c = np.empty((2, 2))
    for node in range(props.shape[0]):
        _gather2(ed, dofs, node, loc)
        wall_friction_damping(props[node], loc, c)
        for a in range(2):
            i = dofs[node, a]
            if i < 0:
                continue
            for b in range(2):
                j = dofs[node, b]
                if j >= 0 and abs(i - j) <= p:
                    S[p + i - j, j] -= cg * c[a, b]


@njit(cache=True)
def wall_torque(props, dofs, ed_rows, out):
    """The wall's torque on the string (N m, positive resisting the forward turning) at each
    row of rates ed_rows (nt, n): Σ −Q_φ over the contact nodes, into out (nt,)."""
    loc = np.empty(2)
    q = np.empty(2)
    for k in range(ed_rows.shape[0]):
        s = 0.0
        for node in range(props.shape[0]):
            _gather2(ed_rows[k], dofs, node, loc)
            wall_friction_force(props[node], loc, q)
            s -= q[1]
        out[k] = s
