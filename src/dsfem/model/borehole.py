"""The borehole around the string: per-node wall clearance, stabilizers, the lateral gravity load
of an inclined hole, and the assembly of the generated contact kernels (docs/theory/borehole.md).

    hole = Borehole(model)            # geometry and contact properties of every node
    hole.lateral_load                 # consistent load of w sin α per unit length, towards +v
    hole.add_contact(x, xd, force, stiffness_band)   # compiled node loop, see add_contact

Frame: the hole is a straight cylinder around the undeformed string axis; the low side of an
inclined hole is +v (Y). A node touches the wall when its radial position √(v² + w²) exceeds its
clearance r_c = (hole − OD)/2 (at a node shared by two sections, the smaller one), or at a
stabilizer r_c = (hole − blade diameter)/2 with contact radius the blade radius. In a curved well
(a model with a curved reference, dsfem.model.curved) the hole's axis is the well path, (v, w)
are in each node's frame along it, and the clearance, contact radius (the tool joints' where a
section has them) and the kinetic and static friction are the interval's at the node.

**Decision (stabilizers):** a stabilizer acts at the mesh node nearest to it (snapped, not
inserted, so the mesh, and with it every result without a hole, stays as it was); the snap
distance is reported, and a stabilizer that would land on a node the boundary conditions hold
laterally is refused (it would do nothing): refine the section so a node sits near it.

**Decision (onset):** the penalty force rises quadratically over ONSET_WIDTH of penetration
before it turns linear (derive/contact.py): C¹ in the penetration, so Newton converges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit

from dsfem.model.assembly import DOFS_PER_NODE, ELEMENT_DOFS, NODE_DOFS
from dsfem.model.config import ConfigError
from dsfem.generated import lateral_load_unit
from dsfem.generated.contact_kernels import (
    DOF_NAMES as CONTACT_DOF_NAMES,
)
from dsfem.generated.contact_kernels import (
    PROP_NAMES as CONTACT_PROP_NAMES,
)
from dsfem.generated.contact_kernels import (
    contact_damping,
    contact_energy,
    contact_force,
    contact_normal_force,
    contact_stiffness,
)

#: penetration over which the penalty force turns from quadratic to linear, m
ONSET_WIDTH = 1e-4
_P = {name: k for k, name in enumerate(CONTACT_PROP_NAMES)}
CLEARANCE = _P["clearance"]
#: positions of v, w, φ among a node's coordinates (NODE_DOFS)
_V, _W = NODE_DOFS.index("v"), NODE_DOFS.index("w")
#: a contact node's local coordinates (CONTACT_DOF_NAMES: the kernels' e) and their positions
_NODE_LOCAL = len(CONTACT_DOF_NAMES)
_LV, _LW = CONTACT_DOF_NAMES.index("v"), CONTACT_DOF_NAMES.index("w")


@dataclass(frozen=True)
class StabilizerPlacement:
    distance_from_bit: float  # m, as configured
    diameter: float           # m
    node: int                 # paper node number it acts at
    snapped_by: float         # m, node depth − stabilizer depth

    def to_dict(self) -> dict:
        return {"distance_from_bit_m": self.distance_from_bit, "diameter_m": self.diameter,
                "node": self.node, "snapped_by_m": self.snapped_by}


def buoyed_weight_per_length(config) -> np.ndarray:
    """w per section (N/m): ρ A g (1 − ρ_mud/ρ), the whole weight, before the split by α."""
    g, rho_mud = config.environment.gravity, config.environment.mud_density
    return np.array([s.material.density * s.area * g * (1.0 - rho_mud / s.material.density)
                     for s in config.sections])


class Borehole:
    """Wall geometry and contact properties at the nodes of a Model (built from its config)."""

    def __init__(self, model, omega: float | None = None):
        """omega: table speed Ω in the contact props (rad/s; default the config's, 0 for a
        string at rest)."""
        self.model = model
        cfg = model.config
        n = model.n_nodes
        clearance = np.full(n, np.inf)
        radius = np.zeros(n)
        friction = np.full(n, cfg.wellbore.contact.friction)
        static_friction = friction.copy()
        curve = getattr(model, "curve", None)
        if curve is not None:  # a curved well: the hole by depth (dsfem.model.curved)
            wall = curve.hole
            clearance, radius = wall["clearance"].copy(), wall["radius"].copy()
            friction, static_friction = wall["friction"], wall["static_friction"]
        for el, k in enumerate(model.mesh.element_section):
            s = cfg.sections[int(k)]
            if s.hole_diameter is None:
                continue
            rc = 0.5 * (s.hole_diameter - s.outer_diameter)
            for node in (el, el + 1):
                if rc < clearance[node]:
                    clearance[node], radius[node] = rc, 0.5 * s.outer_diameter
        placements = []
        length = cfg.total_length
        for stab in cfg.stabilizers:
            depth = length - stab.distance_from_bit
            node = int(np.argmin(np.abs(model.mesh.node_x - depth)))
            if model.fixed[node, _V] and model.fixed[node, _W]:
                raise ConfigError(
                    f"stabilizer at {stab.distance_from_bit:g} m from the bit: the nearest node "
                    f"({model.mesh.node_x[node]:g} m deep) is held laterally by the boundary "
                    "conditions, so the stabilizer would do nothing; give that section more elements")
            if any(p.node == node + 1 for p in placements):
                raise ConfigError(f"stabilizer at {stab.distance_from_bit:g} m from the bit: "
                                  f"node {node + 1} already carries a stabilizer; give that section more elements")
            hole = 2 * clearance[node] + 2 * radius[node]
            clearance[node], radius[node] = 0.5 * (hole - stab.diameter), 0.5 * stab.diameter
            placements.append(StabilizerPlacement(stab.distance_from_bit, stab.diameter, node + 1,
                                                  float(model.mesh.node_x[node] - depth)))
        self.clearance = clearance
        self.contact_radius = radius
        self.stabilizers = tuple(placements)
        self.active = np.isfinite(clearance)
        c = cfg.wellbore.contact
        props = np.zeros((n, len(CONTACT_PROP_NAMES)))
        props[:, _P["stiffness"]] = c.stiffness
        props[:, _P["damping"]] = c.damping
        props[:, _P["friction"]] = friction
        props[:, _P["static_friction"]] = static_friction
        props[:, _P["static_speed"]] = c.static_speed
        # the reference's own axial speed: the regenerative bit's string advances at its rate
        # of penetration with the top fed at it (dsfem.dynamics.rock_bit), u rides on it
        props[:, _P["axial_speed"]] = (cfg.bit.rop or 0.0) if getattr(cfg.bit, "rock", None) is not None else 0.0
        props[:, _P["regularisation_speed"]] = c.regularisation_speed
        props[:, _P["clearance"]] = np.where(self.active, clearance, 1.0)
        props[:, _P["outer_radius"]] = radius
        props[:, _P["onset_width"]] = ONSET_WIDTH
        props[:, _P["Omega"]] = model.omega if omega is None else omega
        self.node_props = props
        idx = np.arange(n) * DOFS_PER_NODE
        self.node_dofs = np.stack([model.free_index[idx + NODE_DOFS.index(name)]
                                   for name in CONTACT_DOF_NAMES], axis=1).astype(np.int64)

    @property
    def has_wall(self) -> bool:
        return bool(self.active.any())

    @cached_property
    def tributary_length(self) -> np.ndarray:
        """Half of the lengths of the elements at each node (m): side force per length = N / this."""
        lengths = np.diff(self.model.mesh.node_x)
        out = np.zeros(self.model.n_nodes)
        out[:-1] += 0.5 * lengths
        out[1:] += 0.5 * lengths
        return out

    @property
    def has_lateral_load(self) -> bool:
        """True if gravity (or, in a curved well, the tension's push) loads the string across
        the hole: an inclined straight hole or a survey."""
        cfg = self.model.config
        return cfg.wellbore.inclination_deg > 0 or getattr(self.model, "curve", None) is not None

    @cached_property
    def lateral_load(self) -> np.ndarray:
        """Consistent load (free DOFs) of w sin α per unit length towards the low side (+v); in
        a curved well the weight across the hole and the tension × curvature push at each node
        in its own frame (dsfem.model.curved.CurvedReference.lateral_load)."""
        model = self.model
        cfg = model.config
        if getattr(model, "curve", None) is not None:
            return model.curve.lateral_load(model, buoyed_weight_per_length(cfg)[model.mesh.element_section])
        share = cfg.wellbore.lateral_gravity_share
        w = buoyed_weight_per_length(cfg)[model.mesh.element_section] * share
        return _assemble_lateral_load(model.mesh.props, w, model.dofmap, model.n_dof)

    # ------------------------------------------------------------------ compiled node loops
    def add_contact(self, x, xd, force, stiffness_band=None) -> None:
        """force += Q(x, ẋ) (generalised contact forces), stiffness_band −= ∂Q/∂x if given
        (the integrators call the same compiled loops, with their own coefficients)."""
        add_contact_forces(self.node_props, self.node_dofs, self.active, x, xd, force)
        if stiffness_band is not None:
            add_contact_tangent(self.node_props, self.node_dofs, self.active, x, xd, 1.0, 0.0,
                                stiffness_band, (stiffness_band.shape[0] - 1) // 2)

    def energy(self, x) -> float:
        return float(_contact_energy(self.node_props, self.node_dofs, self.active, x))

    def normal_force(self, x, xd=None) -> np.ndarray:
        """Normal (side) force at each node, N (0 where no wall or out of contact)."""
        xd = np.zeros_like(x) if xd is None else xd
        return _normal_forces(self.node_props, self.node_dofs, self.active, x, xd)

    def radial_position(self, x) -> np.ndarray:
        """√(v² + w²) at each node, m."""
        return np.hypot(*self.node_lateral(x))

    def node_lateral(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(v, w) at each node, m (0 where held)."""
        def coordinate(col):
            dofs = self.node_dofs[:, col]
            return np.where(dofs >= 0, x[np.maximum(dofs, 0)], 0.0)

        return coordinate(_LV), coordinate(_LW)


@njit(cache=True)
def _assemble_lateral_load(props, intensity, dofmap, n):
    out = np.zeros(n)
    buf = np.empty(ELEMENT_DOFS)
    for el in range(props.shape[0]):
        lateral_load_unit(props[el], buf)
        for a in range(ELEMENT_DOFS):
            i = dofmap[el, a]
            if i >= 0:
                out[i] += intensity[el] * buf[a]
    return out


@njit(cache=True)
def gather_node(x, dofs, out):
    for a in range(_NODE_LOCAL):
        out[a] = x[dofs[a]] if dofs[a] >= 0 else 0.0


@njit(cache=True)
def touching(node_props, node_dofs, active, node, x, xd, loc, loc_d):
    """True if ``node`` has a wall and touches it; then loc, loc_d hold its local coordinates
    and rates (the kernels' e, ė) gathered from x, ẋ."""
    if not active[node]:
        return False
    gather_node(x, node_dofs[node], loc)
    if not in_contact(node_props[node], loc):
        return False
    gather_node(xd, node_dofs[node], loc_d)
    return True


@njit(cache=True)
def in_contact(props, loc):
    """True if the node at loc (the kernels' local coordinates) is beyond the clearance."""
    return math.sqrt(loc[_LV] * loc[_LV] + loc[_LW] * loc[_LW]) > props[CLEARANCE]


@njit(cache=True)
def add_contact_forces(node_props, node_dofs, active, e, ed, f):
    """f += Q(e, ė) over the nodes with a wall; returns how many nodes touch."""
    loc = np.empty(_NODE_LOCAL)
    loc_d = np.empty(_NODE_LOCAL)
    q = np.empty(_NODE_LOCAL)
    count = 0
    for node in range(node_props.shape[0]):
        if not touching(node_props, node_dofs, active, node, e, ed, loc, loc_d):
            continue
        count += 1
        contact_force(node_props[node], loc, loc_d, q)
        dofs = node_dofs[node]
        for a in range(_NODE_LOCAL):
            if dofs[a] >= 0:
                f[dofs[a]] += q[a]
    return count


@njit(cache=True)
def add_contact_tangent(node_props, node_dofs, active, e, ed, ck, cg, S, p):
    """S −= ck ∂Q/∂e + cg ∂Q/∂ė (band S[p + i − j, j], half-bandwidth p)."""
    loc = np.empty(_NODE_LOCAL)
    loc_d = np.empty(_NODE_LOCAL)
    k = np.empty((_NODE_LOCAL, _NODE_LOCAL))
    c = np.empty((_NODE_LOCAL, _NODE_LOCAL))
    for node in range(node_props.shape[0]):
        if not touching(node_props, node_dofs, active, node, e, ed, loc, loc_d):
            continue
        dofs = node_dofs[node]
        contact_stiffness(node_props[node], loc, loc_d, k)
        contact_damping(node_props[node], loc, loc_d, c)
        for a in range(_NODE_LOCAL):
            i = dofs[a]
            if i < 0:
                continue
            for b in range(_NODE_LOCAL):
                j = dofs[b]
                if j >= 0 and abs(i - j) <= p:
                    S[p + i - j, j] -= ck * k[a, b] + cg * c[a, b]


@njit(cache=True)
def _contact_energy(node_props, node_dofs, active, x):
    e = np.empty(_NODE_LOCAL)
    out = np.empty(1)
    total = 0.0
    for node in range(node_props.shape[0]):
        if not active[node]:
            continue
        gather_node(x, node_dofs[node], e)
        if in_contact(node_props[node], e):
            contact_energy(node_props[node], e, out)
            total += out[0]
    return total


@njit(cache=True)
def _normal_forces(node_props, node_dofs, active, x, xd):
    n = node_props.shape[0]
    out = np.zeros(n)
    e = np.empty(_NODE_LOCAL)
    ed = np.empty(_NODE_LOCAL)
    buf = np.empty(1)
    for node in range(n):
        if touching(node_props, node_dofs, active, node, x, xd, e, ed):
            contact_normal_force(node_props[node], e, ed, buf)
            out[node] = buf[0]
    return out


def nodal_imbalance(model) -> np.ndarray:
    """mε at each node (kg m): a section's imbalance spread evenly along it and lumped at its
    nodes by tributary length (so the nodal values add up to the section's)."""
    cfg = model.config
    out = np.zeros(model.n_nodes)
    x = model.mesh.node_x
    for el, k in enumerate(model.mesh.element_section):
        s = cfg.sections[int(k)]
        if s.imbalance == 0.0:
            continue
        share = 0.5 * s.imbalance * (x[el + 1] - x[el]) / s.length
        out[el] += share
        out[el + 1] += share
    return out
