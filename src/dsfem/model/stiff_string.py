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
from scipy.linalg import cholesky_banded, eig_banded, solve_banded

from dsfem.errors import InputError, StiffStringError  # noqa: F401
from dsfem.generated.element_kernels import PROP_NAMES, stiffness_elastic, stiffness_geometric
from dsfem.model.borehole import buoyed_weight_per_length
from dsfem.model.drillstring import build_mesh, first_unstable
from dsfem.model.well import WellPath, interval_index, path_of, transport_frames

#: operation -> (axial friction sign a: +1 pulling out, −1 running in, 0 rotating; rotating)
OPERATIONS = {"pick_up": (1.0, False), "slack_off": (-1.0, False),
              "rotating_off_bottom": (0.0, True), "drilling": (0.0, True)}
DOFS = 6          # per node: displacement (north, east, down), rotation about the same axes
P1, P2 = PROP_NAMES.index("P1"), PROP_NAMES.index("P2")
#: the fixed point on tensions and friction stops when the tensions change below this share
#: of the largest tension
TENSION_RTOL = 1e-8
MAX_OUTER = 200
#: the bit's held directions: a spring this many times the largest diagonal of K
BIT_HOLD = 1e2
MAX_NEWTON = 60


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
        self.frames = transport_frames(chords / self.length[:, None])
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
        if intervals:
            hole = np.array([iv.diameter for iv in intervals])[interval_index(intervals, s)]
        elif all(sec.hole_diameter is not None for sec in secs):  # a straight hole's wall
            hole = np.array([sec.hole_diameter for sec in secs])[node_section]
        else:
            raise InputError("the stiff string needs the hole: give [[wellbore.intervals]] "
                             "(diameter and friction by depth)")
        for stab in config.stabilizers:
            j = int(np.argmin(np.abs(s - (s[-1] - stab.distance_from_bit))))
            contact_d[j] = stab.diameter
        self.clearance = 0.5 * (hole - contact_d)
        self.contact_radius = 0.5 * contact_d
        if friction is not None:
            self.mu = np.full(len(s), float(friction))
        elif intervals:
            self.mu = np.array([iv.friction for iv in intervals])[interval_index(intervals, s)]
        else:
            self.mu = np.full(len(s), config.wellbore.contact.friction)
        self.k_wall = config.wellbore.contact.stiffness
        self.reach = 2.0 * float(np.max(self.clearance))
        self.free = np.arange(DOFS, self.n)   # the top node is held
        self.p = 2 * DOFS - 1                   # half-bandwidth, node-major numbering

        # band positions of every element entry (free DOFs; the top node's are dropped)
        base = (np.arange(n_el) * DOFS - DOFS)[:, None, None]
        i = base + np.arange(12)[None, :, None]
        j = base + np.arange(12)[None, None, :]
        i, j = np.broadcast_arrays(i, j)
        keep = (i >= 0) & (j >= 0)
        self._scatter = (keep, self.p + i[keep] - j[keep], j[keep])

    def stiffness(self, tension: np.ndarray, hold_bit: bool = False) -> np.ndarray:
        """Global K(T) of the free DOFs in band storage, band[p + i − j, j] = K[i, j]; with
        ``hold_bit`` (the bit on bottom) the bit's lateral condition of the config (bit.lateral:
        "clamped" holds its displacement across the hole and its bending rotations, "pinned" the
        displacement, "free" neither: the wall alone); off bottom the bit is free in the hole."""
        k = self.ke + tension[:, None, None] * (self.kg1 + self.kg2)
        keep, rows, cols = self._scatter
        band = np.zeros((2 * self.p + 1, self.n - DOFS))
        np.add.at(band, (rows, cols), k[keep])
        lateral = self.config.bit.lateral
        if hold_bit and lateral != "free":
            t = self.tangent[-1]
            across = np.eye(3) - np.outer(t, t)
            hold = BIT_HOLD * float(np.max(np.abs(band[self.p])))
            blocks = [0, 3] if lateral == "clamped" else [0]
            base = self.n - DOFS - DOFS
            for off in blocks:
                for a in range(3):
                    for b in range(3):
                        band[self.p + a - b, base + off + b] += hold * across[a, b]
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


def _potential(st: StiffSetup, band: np.ndarray, load: np.ndarray, x: np.ndarray) -> float:
    """Π(x) of the free DOFs: strain and geometric energy, minus the loads' work, plus the wall's
    penalty energy."""
    n_nodes = len(st.md)
    u = np.concatenate([np.zeros(DOFS), x]).reshape(n_nodes, 6)[:, :3]
    t = st.tangent
    rho = np.linalg.norm(u - np.sum(u * t, axis=1)[:, None] * t, axis=1)
    pen = np.maximum(rho - st.clearance, 0.0)
    return float(0.5 * x @ _band_matvec(band, x, st.p) - load @ x + 0.5 * st.k_wall * pen @ pen)


def _band_matvec(band, x, p):
    n = len(x)
    out = np.zeros(n)
    for k in range(-p, p + 1):  # band[p + i - j, j] = A[i, j], j = i - k... A[i, i + k]
        i = np.arange(max(0, -k), min(n, n - k))
        out[i] += band[p - k, i + k] * x[i + k]
    return out


def stiff_string(config, operation: str, friction: float | None = None, bit_torque: float = 0.0,
                 setup: StiffSetup | None = None, start: StiffString | None = None,
                 wob: float | None = None) -> StiffString:
    """Equilibrium of the finite-element string at rest in the curved hole for one operation
    (OPERATIONS), the bit at the end of the string (module doc). ``bit_torque`` (N m): the
    torque on bit while drilling (the bit law's, from the caller)."""
    if operation not in OPERATIONS:
        raise InputError(f"operation {operation!r}: must be one of {', '.join(OPERATIONS)}")
    st = setup or StiffSetup(config, friction=friction)
    a, rotating = OPERATIONS[operation]
    n_nodes = len(st.md)
    if wob is None:
        wob = config.bit.applied_wob if operation == "drilling" else 0.0
    f_ext = np.zeros((n_nodes, 6))
    f_ext[:, 2] = st.node_weight
    f_ext[-1, :3] += -wob * st.tangent[-1]
    # start: the tension of the string hanging along the path, without friction
    if start is None:
        below = np.concatenate([np.cumsum((st.weight * (st.x[1:, 2] - st.x[:-1, 2]))[::-1])[::-1]])
        tension = below - 0.5 * st.weight * (st.x[1:, 2] - st.x[:-1, 2]) - wob
        d = _lying(st)
        normal = np.zeros(n_nodes)
    else:  # warm start from a neighbouring equilibrium (same setup)
        tension, d, normal = start.tension.copy(), start.displacement.copy(), start.contact_force.copy()
    p = st.p
    scale = float(np.max(np.abs(st.node_weight)) + abs(wob) + 1.0)
    for outer in range(MAX_OUTER):
        band_k = st.stiffness(tension, hold_bit=operation == "drilling")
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
            # the residual's round-off: K's largest entries times the displacements
            floor = 1e-14 * float(np.max(np.abs(band_k[p]))) * float(np.max(np.abs(x)) + 1e-30)
            if r0 <= 1e-9 * scale + floor:
                break
            try:
                dx = -solve_banded((p, p), tb, res, check_finite=False)
            except (np.linalg.LinAlgError, ValueError):
                raise StiffStringError(f"stiff string, {operation}: singular tangent (the string "
                                       "buckles in the hole)") from None
            # a step moves no node across more than the hole: Newton from a string off the wall
            # would otherwise see no wall and sag it by kilometres
            move = np.concatenate([np.zeros(DOFS), dx]).reshape(n_nodes, 6)[:, :3]
            move -= np.sum(move * st.tangent, axis=1)[:, None] * st.tangent  # across the hole only
            moves = np.linalg.norm(move, axis=1)
            step = min(1.0, st.reach / max(float(np.max(moves)), 1e-300))
            # line search on the potential Π = ½ xᵀKx − loadᵀx + Σ k/2 (ρ − c)²₊ (the loads
            # are fixed inside the fixed point, K symmetric): a descent direction while K(T)
            # with the wall is positive definite, where the residual alone can cycle between
            # contact states
            e0, slope = _potential(st, band_k, load, x), float(res @ dx)
            if r0 < 1e-3 * scale:  # near the solution Π changes below its round-off: plain Newton
                slope = 0.0
            while step > 1e-10:
                trial = x + step * dx
                if slope >= 0.0 or _potential(st, band_k, load, trial) <= e0 + 1e-4 * step * slope:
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
        change_normal = float(np.max(np.abs(new_normal - normal))) if a else 0.0
        tension, normal = new_tension, new_normal
        if (change <= TENSION_RTOL * max(float(np.max(np.abs(tension))), scale)
                and change_normal <= TENSION_RTOL * scale and outer > 0):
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


def _lying(st: StiffSetup) -> np.ndarray:
    """Start: every node off the vertical resting on the low side of the hole (the clearance
    plus the penetration of its buoyed weight across the hole); the top node held."""
    d = np.zeros((len(st.md), DOFS))
    t = st.tangent
    low = np.array([0.0, 0.0, 1.0])[None, :] - t[:, 2:3] * t
    size = np.linalg.norm(low, axis=1)
    on = size > 1e-6
    depth = st.clearance + st.node_weight * size / st.k_wall
    d[on, :3] = (depth[on] / size[on])[:, None] * low[on]
    d[0] = 0.0
    return d


def tangent_band(setup: StiffSetup, state: StiffString) -> np.ndarray:
    """The tangent stiffness K(T) + the wall's penalty tangent at an equilibrium (band)."""
    band = setup.stiffness(state.tension, hold_bit=state.operation == "drilling")
    _contact(setup, state.displacement, band)
    return band


def _positive_definite(band: np.ndarray, p: int) -> bool:
    try:
        cholesky_banded(band[: p + 1], lower=False, check_finite=False)  # rows i <= j: upper form
    except np.linalg.LinAlgError:
        return False
    return True


#: relative accuracy of the stiff string's buckling WOB
BUCKLING_RTOL = 1e-4


def buckling_wob(config, setup: StiffSetup | None = None, w_max: float = 1e8) -> dict | None:
    """The WOB (N) at which the string lying in the curved hole, drilling (rotation aside, at
    rest), first buckles: the smallest W whose equilibrium has a tangent that is not positive
    definite (bisection; a W without equilibrium counts as buckled). Returns {"wob_n", "md_m",
    "section", "node"} of where the lowest mode is largest, or None below w_max."""
    st = setup or StiffSetup(config)
    p = st.p

    def stable(w):
        try:
            state = stiff_string(config, "drilling", setup=st, wob=w)
        except StiffStringError:
            return False, None
        return _positive_definite(tangent_band(st, state), p), state

    last = [None]
    unstable = {}

    def stable(w):  # noqa: F811 - warm-started from the last stable equilibrium
        try:
            state = stiff_string(config, "drilling", setup=st, wob=w, start=last[0])
        except StiffStringError:
            return False, None
        ok = _positive_definite(tangent_band(st, state), p)
        if ok:
            last[0] = state
        else:
            unstable[w] = state
        return ok, state

    ok, _ = stable(0.0)
    if not ok:
        return {"wob_n": 0.0, "md_m": float(st.md[-1]), "section": config.sections[-1].name, "node": len(st.md) - 1}
    bracket = first_unstable(lambda w: stable(w)[0], 1e4, w_max, BUCKLING_RTOL)
    if bracket is None:
        return None
    lo, hi = bracket
    # where it starts: the lowest (negative) mode of the tangent just past the critical WOB (the
    # softest mode below it may sit elsewhere); without an equilibrium there, the last stable one
    state = unstable.get(hi) or last[0] or stable(lo)[1]

    band = tangent_band(st, state)
    lower = np.zeros((p + 1, band.shape[1]))
    for k in range(p + 1):
        lower[k, : band.shape[1] - k] = band[p + k, : band.shape[1] - k]
    _, vec = eig_banded(lower, lower=True, select="i", select_range=(0, 0))
    lateral = vec[:, 0].reshape(-1, DOFS)[:, :3]
    t = st.tangent[1:]
    lateral = lateral - np.sum(lateral * t, axis=1)[:, None] * t
    node = int(np.argmax(np.linalg.norm(lateral, axis=1))) + 1
    el = min(node, len(st.section)) - 1
    sec = config.sections[int(st.section[el])]
    ei = sec.material.youngs_modulus * sec.second_moment
    t_node = st.tangent[node]
    w_across = st.weight[el] * (np.array([0.0, 0.0, 1.0]) - t_node[2] * t_node)
    kappa = st.path.curvature(st.md[node])[0]
    crit_local = float(curved_hole_buckling(ei, w_across, kappa, st.clearance[node]))
    press = float(np.linalg.norm(w_across - crit_local * kappa))
    # the sinusoidal buckle's half-wavelength π (E I r_c / q)^¼ under the wall load q: an element
    # longer than it cannot carry the buckle on its nodal contacts (the J-well's drill pipe gives
    # the same buckling WOB with 10 m and 5 m elements, and far less with 20 m: half-wave 14.5 m)
    half_wave = float(np.pi * (ei * st.clearance[node] / max(press, 1e-12)) ** 0.25)
    return {"wob_n": 0.5 * (lo + hi), "md_m": float(st.md[node]),
            "element_length_m": float(st.length[el]), "half_wavelength_m": half_wave,
            "resolved": bool(st.length[el] <= half_wave),
            "section": sec.name, "node": node,
            "compression_n": float(-state.node_tension[node]),
            "inclination_deg": float(np.degrees(np.arccos(np.clip(t_node[2], -1, 1)))),
            "curvature_deg_per_30m": float(np.degrees(np.linalg.norm(kappa)) * 30.0),
            "dawson_paslay_n": float(2.0 * np.sqrt(ei * np.linalg.norm(w_across) / st.clearance[node])),
            "curved_hole_n": float(curved_hole_buckling(ei, w_across, kappa, st.clearance[node]))}


def dawson_paslay(ei: float, w: float, inclination: float, clearance: float) -> float:
    """Sinusoidal buckling force of a string lying in a straight inclined hole (N; Dawson &
    Paslay 1984): 2 √(E I w sin I / r_c)."""
    return 2.0 * np.sqrt(ei * w * np.sin(inclination) / clearance)


def curved_hole_buckling(ei: float, weight_across, curvature_vector, clearance: float) -> float:
    """Sinusoidal buckling force in a curved hole (N): Dawson–Paslay with the weight across the
    hole replaced by the whole load that presses the pipe on the wall, weight plus the push of
    the compression F along the curve, |w_⊥ − F κ| (κ the curvature vector, pointing to the
    centre): the smallest F with F² = (4 E I / r_c) |w_⊥ − F κ|. In a build (κ and w_⊥ opposite)
    F = (2 E I κ / r_c)(1 + √(1 + r_c w sin I / (E I κ²))); as κ → 0 it is Dawson–Paslay, with
    no weight 4 E I κ / r_c (docs/theory/wells.md)."""
    w = np.asarray(weight_across, float)
    k = np.asarray(curvature_vector, float)
    c = 4.0 * ei / clearance

    def excess(f):
        return f * f - c * float(np.linalg.norm(w - f * k))

    hi = max(1.0, 2.0 * np.sqrt(c * float(np.linalg.norm(w))), 2.0 * c * float(np.linalg.norm(k)))
    while excess(hi) < 0.0:
        hi *= 2.0
    lo = 0.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) < 0.0 else (lo, mid)
        if hi - lo <= 1e-12 * hi:
            break
    return 0.5 * (lo + hi)
