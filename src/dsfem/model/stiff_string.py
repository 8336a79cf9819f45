"""The finite-element string at rest in a curved hole: the stiff-string torque and drag
(docs/theory/wells.md).

    res = stiff_string(config, "pick_up")     # nodal contact forces, element tensions, hook load

The reference configuration follows the well path: node j sits on the path at its MD s_j, each
element is the chord between its nodes, and its frame (x along the chord, y and z carried from
element to element by parallel transport, i.e. the smallest rotation from one chord direction
to the next, so the frame does not spin) rotates its 12 coordinates (u, v, w, θy, θz, φ at both
nodes) into the global (north, east, down) displacements and rotations for assembly. The
generated elastic and geometric stiffnesses of each element (the tension of the last iterate in
the geometric one) make the global stiffness; the small kinks between chords carry the T κ side
force of the tension by themselves. Loads: the buoyed weight lumped at the nodes, the force on
the bit (−WOB along the hole drilling, none off bottom), and, tripping, the wall's axial
friction ±μ N at each contact node along the hole. The wall acts at the nodes: a penalty
k (ρ − c) once the node's distance ρ from the hole axis (in the plane normal to the path) passes
the clearance c = (D_hole − D_contact)/2 (the tool joint's diameter where a section has joints,
a stabilizer's blades at its node). The top node is held (hook and table).

The unknowns are solved by Newton on the contact (a line search on the residual), inside a
fixed point on the element tensions and the friction loads, which start from the soft string.
Hook load: the top element's tension plus the weight lumped at the top node along the hole;
surface torque rotating: the bit torque plus Σ μ N_j r_j.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded

from dsfem.errors import InputError
from dsfem.generated.element_kernels import PROP_NAMES, stiffness_elastic, stiffness_geometric
from dsfem.model.borehole import buoyed_weight_per_length
from dsfem.model.drillstring import build_mesh
from dsfem.model.well import WellPath, interval_index, path_of

#: operation -> (axial friction sign a: +1 pulling out, −1 running in, 0 rotating; rotating)
OPERATIONS = {"pick_up": (1.0, False), "slack_off": (-1.0, False),
              "rotating_off_bottom": (0.0, True), "drilling": (0.0, True)}
DOFS = 6          # per node: displacement (north, east, down), rotation about the same axes
P1, P2 = PROP_NAMES.index("P1"), PROP_NAMES.index("P2")
#: the fixed point on tensions and friction stops when the tensions change below this share
#: of the largest tension
TENSION_RTOL = 1e-8
MAX_OUTER = 200
MAX_NEWTON = 60


class StiffStringError(InputError):
    """No equilibrium of the stiff string in the hole was found (one line)."""


def _transport(directions: np.ndarray) -> np.ndarray:
    """Frames (n, 3, 3), rows (e1, e2, e3), of chords with unit directions (n, 3): e1 the
    chord, e2 and e3 carried along by the smallest rotation between successive chords."""
    n = len(directions)
    frames = np.zeros((n, 3, 3))
    d0 = directions[0]
    ref = np.array([1.0, 0.0, 0.0]) if abs(d0[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e2 = ref - (ref @ d0) * d0
    e2 /= np.linalg.norm(e2)
    frames[0] = [d0, e2, np.cross(d0, e2)]
    for i in range(1, n):
        a, b = directions[i - 1], directions[i]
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


def _element_rotation(frames: np.ndarray) -> np.ndarray:
    """12 × 12 maps global → local per element: local (u, v, w) = R d and
    (θy, θz, φ) = (e2·r, e3·r, e1·r) at each node."""
    n = len(frames)
    T = np.zeros((n, 12, 12))
    rot = frames[:, [1, 2, 0], :]
    for node in (0, 6):
        T[:, node:node + 3, node:node + 3] = frames
        T[:, node + 3:node + 6, node + 3:node + 6] = rot
    return T


@dataclass
class StiffString:
    """The stiff string at rest for one operation: node MDs s (m), positions on the path,
    displacements d (n_nodes, 6), element tensions (N, negative compression), contact force
    per node (N), hook load (N) and surface torque (N m)."""

    operation: str
    md: np.ndarray
    tension: np.ndarray
    contact_force: np.ndarray
    tributary: np.ndarray
    hook_load: float
    surface_torque: float
    torque: np.ndarray
    displacement: np.ndarray
    iterations: int

    @property
    def side_force_per_length(self) -> np.ndarray:
        return self.contact_force / self.tributary

    @property
    def node_tension(self) -> np.ndarray:
        """Tension at the nodes (N): the mean of the elements on either side (the ends: their
        element's)."""
        t = self.tension
        return np.concatenate([[t[0]], 0.5 * (t[:-1] + t[1:]), [t[-1]]])


class StiffSetup:
    """Mesh along the path, element frames and constant matrices (shared by the operations)."""

    def __init__(self, config, path: WellPath | None = None, friction: float | None = None):
        self.config = config
        self.path = path or path_of(config)
        mesh = build_mesh(config)
        s = mesh.node_x
        if s[-1] > self.path.total_depth * (1 + 1e-12):
            raise InputError(f"the string ({s[-1]:g} m) is longer than the well ({self.path.total_depth:g} m)")
        self.md = s
        self.x = self.path.position(s)
        chords = np.diff(self.x, axis=0)
        self.length = np.linalg.norm(chords, axis=1)
        self.frames = _transport(chords / self.length[:, None])
        self.T = _element_rotation(self.frames)
        self.props = mesh.props.copy()
        self.props[:, PROP_NAMES.index("l")] = self.length
        self.section = mesh.element_section
        n_el = len(self.length)
        self.n = (n_el + 1) * DOFS
        self.ke = np.zeros((n_el, 12, 12))
        self.kg1 = np.zeros((n_el, 12, 12))   # geometric stiffness of a unit P1 (P2 = 0)
        self.kg2 = np.zeros((n_el, 12, 12))
        out = np.zeros((12, 12))
        for e in range(n_el):
            pr = self.props[e].copy()
            stiffness_elastic(pr, out)
            self.ke[e] = self.T[e].T @ out @ self.T[e]
            pr[P1], pr[P2] = 1.0, 0.0
            stiffness_geometric(pr, out)
            self.kg1[e] = self.T[e].T @ out @ self.T[e]
            pr[P1], pr[P2] = 0.0, 1.0
            stiffness_geometric(pr, out)
            self.kg2[e] = self.T[e].T @ out @ self.T[e]
        self.ea_over_l = self.props[:, PROP_NAMES.index("E")] * self.props[:, PROP_NAMES.index("A")] / self.length
        w = buoyed_weight_per_length(config)[self.section]
        self.weight = w
        node_load = np.zeros(n_el + 1)
        np.add.at(node_load, np.arange(n_el), 0.5 * w * self.length)
        np.add.at(node_load, np.arange(1, n_el + 1), 0.5 * w * self.length)
        self.node_weight = node_load
        self.tangent = self.path.tangent(s)
        self.tributary = np.zeros(n_el + 1)
        np.add.at(self.tributary, np.arange(n_el), 0.5 * self.length)
        np.add.at(self.tributary, np.arange(1, n_el + 1), 0.5 * self.length)
        # the wall at the nodes: hole diameter of the interval, contact diameter of the section
        secs = config.sections
        node_section = np.concatenate([self.section, [self.section[-1]]])
        contact_d = np.array([s.tool_joint_diameter or s.outer_diameter for s in secs])[node_section]
        intervals = config.wellbore.intervals
        if not intervals:
            raise InputError("the stiff string needs the hole: give [[wellbore.intervals]] "
                             "(diameter and friction by depth)")
        hole = np.array([iv.diameter for iv in intervals])[interval_index(intervals, s)]
        for stab in config.stabilizers:
            j = int(np.argmin(np.abs(s - (s[-1] - stab.distance_from_bit))))
            contact_d[j] = stab.diameter
        self.clearance = 0.5 * (hole - contact_d)
        self.contact_radius = 0.5 * contact_d
        self.mu = (np.full(len(s), float(friction)) if friction is not None else
                   np.array([iv.friction for iv in intervals])[interval_index(intervals, s)])
        self.k_wall = config.wellbore.contact.stiffness
        self.free = np.arange(DOFS, self.n)   # the top node is held
        self.p = 2 * DOFS - 1                   # half-bandwidth, node-major numbering

        # band positions of every element entry (free DOFs; the top node's are dropped)
        base = (np.arange(n_el) * DOFS - DOFS)[:, None, None]
        i = base + np.arange(12)[None, :, None]
        j = base + np.arange(12)[None, None, :]
        i, j = np.broadcast_arrays(i, j)
        keep = (i >= 0) & (j >= 0)
        self._scatter = (keep, self.p + i[keep] - j[keep], j[keep])

    def stiffness(self, tension: np.ndarray) -> np.ndarray:
        """Global K(T) of the free DOFs in band storage, band[p + i − j, j] = K[i, j]."""
        k = self.ke + tension[:, None, None] * (self.kg1 + self.kg2)
        keep, rows, cols = self._scatter
        band = np.zeros((2 * self.p + 1, self.n - DOFS))
        np.add.at(band, (rows, cols), k[keep])
        return band


def _contact(setup: StiffSetup, d: np.ndarray, tangent_band: np.ndarray | None):
    """Wall forces on the nodes (n_nodes, 3) for displacements d (n_nodes, 6); adds the
    penalty's tangent to the band (free DOFs) if given; returns (forces, normal force per node)."""
    t = setup.tangent
    u = d[:, :3]
    lateral = u - np.sum(u * t, axis=1)[:, None] * t
    rho = np.linalg.norm(lateral, axis=1)
    c = setup.clearance
    touching = rho > c
    force = np.zeros_like(u)
    normal = np.zeros(len(rho))
    k = setup.k_wall
    idx = np.flatnonzero(touching)
    if len(idx):
        n_hat = lateral[idx] / rho[idx, None]
        normal[idx] = k * (rho[idx] - c[idx])
        force[idx] = -normal[idx, None] * n_hat
        if tangent_band is not None:
            p = setup.p
            for m, j in enumerate(idx):
                if j == 0:
                    continue
                tj = t[j]
                proj = np.eye(3) - np.outer(tj, tj)
                nn = np.outer(n_hat[m], n_hat[m])
                kc = k * (proj - (c[j] / rho[j]) * (proj - nn))
                base = j * DOFS - DOFS
                for a in range(3):
                    for b in range(3):
                        tangent_band[p + a - b, base + b] += kc[a, b]
    return force, normal


def _band_matvec(band, x, p):
    n = len(x)
    out = np.zeros(n)
    for k in range(-p, p + 1):  # band[p + i - j, j] = A[i, j], j = i - k... A[i, i + k]
        i = np.arange(max(0, -k), min(n, n - k))
        out[i] += band[p - k, i + k] * x[i + k]
    return out


def stiff_string(config, operation: str, friction: float | None = None, bit_torque: float = 0.0,
                 setup: StiffSetup | None = None, tension_start: np.ndarray | None = None) -> StiffString:
    """Equilibrium of the finite-element string at rest in the curved hole for one operation
    (OPERATIONS), the bit at the end of the string (module doc). ``bit_torque`` (N m): the
    torque on bit while drilling (the bit law's, from the caller)."""
    if operation not in OPERATIONS:
        raise InputError(f"operation {operation!r}: must be one of {', '.join(OPERATIONS)}")
    st = setup or StiffSetup(config, friction=friction)
    a, rotating = OPERATIONS[operation]
    n_nodes = len(st.md)
    wob = config.bit.wob if operation == "drilling" else 0.0
    f_ext = np.zeros((n_nodes, 6))
    f_ext[:, 2] = st.node_weight
    f_ext[-1, :3] += -wob * st.tangent[-1]
    # start: the tension of the string hanging along the path, without friction
    if tension_start is None:
        below = np.concatenate([np.cumsum((st.weight * (st.x[1:, 2] - st.x[:-1, 2]))[::-1])[::-1]])
        tension = below - 0.5 * st.weight * (st.x[1:, 2] - st.x[:-1, 2]) - wob
    else:
        tension = tension_start.copy()
    d = np.zeros((n_nodes, 6))
    normal = np.zeros(n_nodes)
    p = st.p
    scale = float(np.max(np.abs(st.node_weight)) + abs(wob) + 1.0)
    for outer in range(MAX_OUTER):
        band_k = st.stiffness(tension)
        friction_load = np.zeros((n_nodes, 6))
        friction_load[:, :3] = (a * st.mu * normal)[:, None] * st.tangent
        load = (f_ext + friction_load).reshape(-1)[DOFS:]
        x = d.reshape(-1)[DOFS:].copy()
        for it in range(MAX_NEWTON):
            full = np.concatenate([np.zeros(DOFS), x]).reshape(n_nodes, 6)
            tb = band_k.copy()
            fc, _ = _contact(st, full, tb)
            res = _band_matvec(band_k, x, p) - load - np.concatenate([fc, np.zeros((n_nodes, 3))], axis=1).reshape(-1)[DOFS:]
            r0 = float(np.max(np.abs(res)))
            if r0 <= 1e-9 * scale:
                break
            try:
                dx = -solve_banded((p, p), tb, res, check_finite=False)
            except (np.linalg.LinAlgError, ValueError):
                raise StiffStringError(f"stiff string, {operation}: singular tangent (the string "
                                       "buckles in the hole)") from None
            step = 1.0
            while step > 1e-6:
                trial = x + step * dx
                ft, _ = _contact(st, np.concatenate([np.zeros(DOFS), trial]).reshape(n_nodes, 6), None)
                rt = (_band_matvec(band_k, trial, p) - load
                      - np.concatenate([ft, np.zeros((n_nodes, 3))], axis=1).reshape(-1)[DOFS:])
                if float(np.max(np.abs(rt))) < (1.0 - 1e-4 * step) * r0 or r0 < 1e-6 * scale:
                    break
                step *= 0.5
            x = trial
        else:
            raise StiffStringError(f"stiff string, {operation}: the contact Newton did not converge "
                                   f"(largest residual {r0:.3g} N)")
        d = np.concatenate([np.zeros(DOFS), x]).reshape(n_nodes, 6)
        _, new_normal = _contact(st, d, None)
        # element tensions: EA/l times the chord's elongation along its own axis
        du = d[1:, :3] - d[:-1, :3]
        new_tension = st.ea_over_l * np.einsum("ij,ij->i", du, st.frames[:, 0, :])
        change = float(np.max(np.abs(new_tension - tension)))
        tension, normal = new_tension, new_normal
        if change <= TENSION_RTOL * max(float(np.max(np.abs(tension))), scale) and outer > 0:
            break
    else:
        raise StiffStringError(f"stiff string, {operation}: the tensions did not settle in "
                               f"{MAX_OUTER} iterations")
    hook = float(tension[0] + st.node_weight[0] * st.tangent[0, 2])
    torque = np.zeros(n_nodes)
    if rotating:  # the bit's torque plus the wall friction of every node below
        per_node = st.mu * normal * st.contact_radius
        torque = (bit_torque if operation == "drilling" else 0.0) + np.cumsum(per_node[::-1])[::-1]
    surface = float(torque[0]) if rotating else 0.0
    return StiffString(operation, st.md, tension, normal, st.tributary, hook, surface, torque,
                       d, outer + 1)

