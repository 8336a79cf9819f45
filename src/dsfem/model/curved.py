"""The full model's reference configuration along a curved well path
(docs/theory/well_dynamics_full.md).

    ref = CurvedReference(config, mesh)    # node frames, curvature, gravity along and across
    ref.axial_load_intensity               # w cos I per element (N/m): loads the prestress
    ref.lateral_load(model)                # gravity across the hole + the tension × curvature push
    ref.curvature_band(model)              # the curved rod's membrane coupling u' − κ·d (band)

**Decision (node frames, curvature load explicit):** each node has the frame of the path at its
MD: u along the path's tangent t, (v, w) along (e2, e3), carried down the path by parallel
transport (the smallest rotation from one node's tangent to the next, so the frame does not
spin), φ about t; the hole's axis is the path, so (v, w) = 0 is the hole's centre at every node
and the straight-hole contact law applies node by node unchanged. The element matrices are the
straight beam's in those coordinates, and the curvature enters through the curved rod's
membrane strain ε = u' − κ·d (κ the curvature vector dt/ds, pointing to the centre of the bend,
d = (v, w)): its prestress part P ε pushes every node with P κ towards the inside of the bend
(the tension × curvature side force, an explicit load), its elastic part ½ EA ε² couples the
axial motion to the lateral (a change of tension changes the push). Element frames rotated into
the global frame (the stiff string's choice, dsfem.model.stiff_string) would carry T κ by
themselves, but would break what the dynamics rely on: u and φ would no longer be the axial and
torsional DOFs of the bit law, the top drive and the torsional-transverse couplings, and a
string sliding metres along the bend (its stretch, tripping) would read as a lateral
displacement of κ l per metre; in node frames it is a rigid motion along the path, as it is in
the hole. Left out: the curvature's coupling of twist and bending (κ φ′ terms) and its
κ² corrections to bending, below 1e-5 of the terms kept for a build of 3°/30 m.
"""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property

import numpy as np
from dsfem.errors import InputError
from dsfem.generated import PROP_NAMES
from dsfem.model.assembly import DOFS_PER_NODE, NODE_DOFS
from dsfem.model.well import interval_index, path_of

_L, _E, _A = PROP_NAMES.index("l"), PROP_NAMES.index("E"), PROP_NAMES.index("A")
_P1, _P2 = PROP_NAMES.index("P1"), PROP_NAMES.index("P2")
_U, _V, _W = NODE_DOFS.index("u"), NODE_DOFS.index("v"), NODE_DOFS.index("w")
_TY, _TZ, _PHI = NODE_DOFS.index("theta_y"), NODE_DOFS.index("theta_z"), NODE_DOFS.index("phi")


def transport_frames(tangents: np.ndarray) -> np.ndarray:
    """Frames (n, 3, 3), rows (t, e2, e3), of unit tangents (n, 3) (north, east, down): e2 and
    e3 carried from one tangent to the next by the smallest rotation (parallel transport)."""
    n = len(tangents)
    frames = np.zeros((n, 3, 3))
    t0 = tangents[0]
    ref = np.array([1.0, 0.0, 0.0]) if abs(t0[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e2 = ref - (ref @ t0) * t0
    e2 /= np.linalg.norm(e2)
    frames[0] = [t0, e2, np.cross(t0, e2)]
    for i in range(1, n):
        a, b = tangents[i - 1], tangents[i]
        axis = np.cross(a, b)
        s, c = np.linalg.norm(axis), float(a @ b)
        e2 = frames[i - 1, 1]
        if s > 1e-14:  # Rodrigues' rotation taking a to b, applied to e2
            k = axis / s
            e2 = e2 * c + np.cross(k, e2) * s + k * (k @ e2) * (1.0 - c)
        e2 = e2 - (e2 @ b) * b
        e2 /= np.linalg.norm(e2)
        frames[i] = [b, e2, np.cross(b, e2)]
    return frames


class CurvedReference:
    """The path under the string's nodes: positions, node frames, the elements' curvature and
    inclination (built from a config with a survey and the straight-string mesh)."""

    def __init__(self, config, mesh):
        self.config = config
        self.path = path_of(config)
        s = mesh.node_x
        if s[-1] > self.path.total_depth * (1 + 1e-12):
            raise InputError(f"the string ({s[-1]:g} m) is longer than the well "
                             f"({self.path.total_depth:g} m)")
        self.md = s
        self.position = self.path.position(s)
        self.frames = transport_frames(self.path.tangent(s))
        lengths = np.diff(s)
        # cos I averaged over each element: its TVD over its MD
        self.cos_inclination = np.diff(self.position[:, 2]) / lengths
        # the element's curvature dt/ds ≈ (t_j − t_i)/l, in the frames of its two nodes
        turn = (self.frames[1:, 0] - self.frames[:-1, 0]) / lengths[:, None]
        self.curvature_start = np.stack([np.einsum("ij,ij->i", turn, self.frames[:-1, k])
                                         for k in (1, 2)], axis=1)
        self.curvature_end = np.stack([np.einsum("ij,ij->i", turn, self.frames[1:, k])
                                       for k in (1, 2)], axis=1)
        self.lengths = lengths
        self.element_section = mesh.element_section

    def lateral_load(self, model, weight_per_length: np.ndarray) -> np.ndarray:
        """Free-DOF load (N) on each node's (v, w): its buoyed weight across the hole (w the
        whole buoyed weight per length of each element, lumped at the nodes as the stiff string
        lumps it) and the push P κ l/2 of each element's prestress towards the inside of the
        bend (the prestress part of the membrane strain u' − κ·d)."""
        n_nodes = len(self.md)
        node_weight = np.zeros(n_nodes)
        half = 0.5 * weight_per_length * self.lengths
        node_weight[:-1] += half
        node_weight[1:] += half
        down = np.array([0.0, 0.0, 1.0])
        t = self.frames[:, 0]
        across = down[None, :] - t[:, 2:3] * t
        force = np.stack([node_weight * np.einsum("ij,ij->i", across, self.frames[:, k])
                          for k in (1, 2)], axis=1)
        props = model.mesh.props
        prestress = 0.5 * (props[:, _P1] + props[:, _P2]) * self.lengths
        force[:-1] += 0.5 * prestress[:, None] * self.curvature_start
        force[1:] += 0.5 * prestress[:, None] * self.curvature_end
        out = np.zeros(model.n_dof)
        idx = np.arange(n_nodes) * DOFS_PER_NODE
        for col, name in ((0, _V), (1, _W)):
            dofs = model.free_index[idx + name]
            keep = dofs >= 0
            out[dofs[keep]] += force[keep, col]
        return out

    def curvature_band(self, model) -> np.ndarray:
        """The elastic part of ½ EA l ε² beyond the straight rod's ½ EA (Δu)²/l, ε = Δu/l −
        ½ (κ_i·d_i + κ_j·d_j), in the model's band storage (band[p + i − j, j])."""
        p, n = model.half_bandwidth, model.n_dof
        band = np.zeros((2 * p + 1, n))
        props = model.mesh.props
        ea = props[:, _E] * props[:, _A]
        for el in range(len(self.lengths)):
            l = self.lengths[el]
            coords, values = [], []
            for node, kappa in ((el, self.curvature_start[el]), (el + 1, self.curvature_end[el])):
                base = node * DOFS_PER_NODE
                coords += [base + _V, base + _W]
                values += [-0.5 * kappa[0], -0.5 * kappa[1]]
            u_coords = [el * DOFS_PER_NODE + _U, (el + 1) * DOFS_PER_NODE + _U]
            u_values = [-1.0 / l, 1.0 / l]
            # b bᵀ − b_u b_uᵀ = b_d b_dᵀ + b_u b_dᵀ + b_d b_uᵀ
            pairs = [(coords, values, coords, values), (u_coords, u_values, coords, values),
                     (coords, values, u_coords, u_values)]
            for ci, vi, cj, vj in pairs:
                for a, va in zip(ci, vi):
                    i = model.free_index[a]
                    if i < 0:
                        continue
                    for b, vb in zip(cj, vj):
                        j = model.free_index[b]
                        if j >= 0:
                            band[p + i - j, j] += ea[el] * l * va * vb
        return band

    def node_state(self, model, displacement: np.ndarray) -> np.ndarray:
        """Free-DOF vector of the model from global nodal displacements and rotations
        (n_nodes, 6) (north, east, down; the stiff string's d): (v, w, θy, θz) the projections
        on each node's (e2, e3); u and φ left at 0 (the prestressed state at rest)."""
        x = np.zeros(model.n_dof)
        d, r = displacement[:, :3], displacement[:, 3:]
        idx = np.arange(len(self.md)) * DOFS_PER_NODE
        for name, vec, k in ((_V, d, 1), (_W, d, 2), (_TY, r, 1), (_TZ, r, 2)):
            dofs = model.free_index[idx + name]
            keep = dofs >= 0
            x[dofs[keep]] = np.einsum("ij,ij->i", vec, self.frames[:, k])[keep]
        return x

    @cached_property
    def hole(self) -> dict:
        """Per node: clearance (m), contact radius (m), kinetic and static wall friction of the
        interval the node is in; the contact diameter is the tool joints' where a section has
        them (as in the stiff string)."""
        cfg = self.config
        secs = cfg.sections
        intervals = cfg.wellbore.intervals
        if not intervals:
            raise InputError("the full lateral model in a curved well needs the hole: give "
                             "[[wellbore.intervals]] (diameter and friction by depth)")
        section = np.concatenate([self.element_section, self.element_section[-1:]])
        contact_d = np.array([s.tool_joint_diameter or s.outer_diameter for s in secs])[section]
        which = interval_index(intervals, self.md)
        hole = np.array([iv.diameter for iv in intervals])[which]
        return {"clearance": 0.5 * (hole - contact_d), "radius": 0.5 * contact_d,
                "friction": np.array([iv.friction for iv in intervals])[which],
                "static_friction": np.array([iv.static_friction for iv in intervals])[which]}
