"""The drill-string model: mesh, static tension, DOF numbering, boundary conditions, assembly.

    model = dsfem.load("examples/khulief2007.toml")
    model.n_dof                 # 140 free DOF for the paper case
    dsfem.modes(model, rpm=110) # modal analysis (dsfem.analysis.modes)

Nodes are numbered as in the paper: 1 at the rotary table, n_elements + 1 at the bit. Each node
has the six coordinates u, v, w, θy, θz, φ (docs/theory/kinematics.md); u is measured from the
static equilibrium under gravity and W0, φ relative to the table's rigid rotation Ωt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.linalg import eigh

from dsfem.model import assembly
from dsfem.model.assembly import DOFS_PER_NODE, ELEMENT_DOFS, NODE_DOFS
from dsfem.generated import PROP_NAMES
from dsfem.errors import BucklingError, MemoryLimitError  # noqa: F401  (public here too)
from dsfem.model.config import Config, ConfigError, InputError, load_config
from dsfem.model.curved import CurvedReference
from dsfem.model.well import path_of

FAMILY_OF_DOF = {"u": "axial", "v": "lateral", "w": "lateral", "theta_y": "lateral",
                 "theta_z": "lateral", "phi": "torsional"}
#: lateral DOFs fixed by each lateral boundary option (docs/theory/equations.md)
LATERAL_FIXED = {"clamped": assembly.BENDING_DOFS, "pinned": ("v", "w"), "free": ()}
#: largest length ratio of neighbouring elements: the bending stiffness scales as 1/l³, so a ratio
#: r mixes terms r³ apart; past 1e3 (1e9 in K) the lowest eigenvalues are round-off
MAX_ELEMENT_LENGTH_RATIO = 1e3
#: relative accuracy of the buckling WOB found by bisection
BUCKLING_RTOL = 1e-7


def available_memory() -> float:
    """Bytes of memory available to a new allocation (MemAvailable on Linux), inf if unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        import os

        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return math.inf


def check_dense_memory(n: int, copies: float, what: str, instead: str) -> None:
    """Refuse (one line) a dense computation on n x n float64 matrices, `copies` of them, that
    would not fit in 80 % of the available memory."""
    need = 8.0 * copies * float(n) * float(n)
    have = available_memory()
    if need > 0.8 * have:
        raise MemoryLimitError(
            f"{what} of {n} x {n} needs about {need / 2**30:.1f} GiB of memory, "
            f"{have / 2**30:.1f} GiB are available; {instead}")


#: float64 copies of the stored time history (outputs x states) a time integration holds at
#: its peak: the integrator's rows, their physical copy and the series and CSV built from them
HISTORY_COPIES = 3.0


def check_history_memory(n_out: int, n_state: int, what: str, instead: str) -> float:
    """Refuse (one line, MemoryLimitError) a time integration whose stored history, n_out
    output times of n_state values (HISTORY_COPIES copies of it), would not fit in 80 % of the
    available memory. Returns the bytes it needs."""
    need = 8.0 * HISTORY_COPIES * float(n_out) * float(n_state)
    have = available_memory()
    if need > 0.8 * have:
        raise MemoryLimitError(
            f"{what}: storing {n_out:.4g} output times of {n_state} states needs about "
            f"{need / 2**30:.3g} GiB of memory, {have / 2**30:.1f} GiB are available; {instead}")
    return need


#: bytes a Model holds per free DOF (mesh, numbering, banded matrices and their dense copies
#: made on demand); measured 1.3 kB at 200 000 elements
MODEL_BYTES_PER_DOF = 1.5e3


def estimated_dof(config: Config) -> int:
    """An upper bound of the model's free DOF from its config alone (six per node), to refuse
    work before the model is built."""
    return DOFS_PER_NODE * (sum(s.elements for s in config.sections) + 1)


def check_model_memory(config: Config, per_dof: float = 0.0, what: str = "the model",
                       instead: str = "use fewer elements") -> None:
    """Refuse (one line, MemoryLimitError) a model whose build, plus ``per_dof`` bytes per DOF
    of the work asked of it, would not fit in 80 % of the available memory."""
    n = estimated_dof(config)
    need = (MODEL_BYTES_PER_DOF + per_dof) * n
    have = available_memory()
    if need > 0.8 * have:
        raise MemoryLimitError(
            f"{what} of {sum(s.elements for s in config.sections)} elements (about {n} DOF) "
            f"needs about {need / 2**30:.3g} GiB of memory, {have / 2**30:.1f} GiB are "
            f"available; {instead}")


def load(path: str | Path) -> "Model":
    """Read a TOML config and build the model."""
    return Model(load_config(path))


@dataclass(frozen=True)
class Mesh:
    node_x: np.ndarray  # (N+1,) depth of each node below the table, m
    element_section: np.ndarray  # (N,) section index of each element
    props: np.ndarray  # (N, len(PROP_NAMES)) kernel props (dsfem.generated.PROP_NAMES order)
    load_intensity: np.ndarray  # (N,) buoyed weight per unit length, N/m
    tension: np.ndarray  # (N+1,) static tension at the nodes, N (negative = compression)


class Model:
    """Finite-element model of a drill string built from a validated Config."""

    def __init__(self, config: Config, lateral: bool = True):
        """lateral=False holds every lateral DOF (v, w, θy, θz at all nodes): the axial and
        torsional model. Exact for motions that start with no lateral displacement or velocity
        and have no lateral load, such as stick-slip of the vertical string: that subspace is
        invariant (the couplings are quadratic in the lateral motion), so the lateral DOFs would
        stay zero anyway (tests/test_stickslip.py compares both)."""
        if not isinstance(config, Config):
            raise TypeError(f"config: expected a dsfem Config (dsfem.load_config), got "
                            f"{type(config).__name__}")
        self.config = config
        # [dynamics] lateral = "held": the lateral DOFs are held at the static state in the hole
        # (dsfem.laws.wall), the held wall's friction acts on the axial and torsional DOFs
        self.held = config.dynamics.lateral == "held"
        self.lateral = bool(lateral) and config.dynamics.lateral == "full"
        check_model_memory(config)
        check_element_lengths(config)
        self.mesh = build_mesh(config)
        # a survey: the full lateral model's reference configuration follows the path
        # (dsfem.model.curved); build_mesh already hangs the prestress along it (w cos I)
        self.curve = None
        if config.wellbore.has_survey and self.lateral:
            self.curve = CurvedReference(config, self.mesh)
        fixed = boundary_fixed(config, self.n_nodes, lateral=self.lateral)
        self.fixed = fixed
        free_index, self.dofmap = _numbering(fixed, self.n_elements)
        self.free_index = free_index
        self.n_dof = int((~fixed).sum())
        self.half_bandwidth = assembly.half_bandwidth(self.dofmap)
        self._linear = assembly.assemble_linear(self.mesh.props, self.dofmap, self.n_dof,
                                                self.half_bandwidth)

    # ------------------------------------------------------------------ sizes and numbering
    @property
    def n_elements(self) -> int:
        return int(self.mesh.props.shape[0])

    @property
    def n_nodes(self) -> int:
        return self.n_elements + 1

    @property
    def omega(self) -> float:
        """Table speed, rad/s."""
        return self.config.top.omega

    def dof(self, node: int, name: str) -> int:
        """Free DOF index of coordinate `name` at paper node `node` (1 = table); −1 if fixed."""
        if not 1 <= node <= self.n_nodes:
            raise InputError(f"node = {node}: must be between 1 (table) and {self.n_nodes} (bit)")
        if name not in NODE_DOFS:
            raise InputError(f"dof name = {name!r}: must be one of {', '.join(NODE_DOFS)}")
        return int(self.free_index[DOFS_PER_NODE * (node - 1) + NODE_DOFS.index(name)])

    def node_at_depth(self, depth: float) -> int:
        """Paper node number nearest to `depth` m below the table."""
        return int(np.argmin(np.abs(self.mesh.node_x - depth))) + 1

    @cached_property
    def dof_names(self) -> np.ndarray:
        names = np.array(NODE_DOFS * self.n_nodes)
        return names[self.free_index >= 0]

    @cached_property
    def dof_family(self) -> np.ndarray:
        return np.array([FAMILY_OF_DOF[n] for n in self.dof_names])

    @cached_property
    def dof_node(self) -> np.ndarray:
        nodes = np.repeat(np.arange(1, self.n_nodes + 1), DOFS_PER_NODE)
        return nodes[self.free_index >= 0]

    # ------------------------------------------------------------------ matrices (band storage)
    def band(self, name: str) -> np.ndarray:
        return self._linear[LINEAR_MATRICES_INDEX[name]]

    @cached_property
    def mass_band(self) -> np.ndarray:
        """M0 = Mt + Mr + Mφ (docs/theory/equations.md), plus the top drive's inertia J_td on the
        top's torsional DOF when top.model = "drive" (docs/theory/control.md)."""
        m = self.band("mass_translational") + self.band("mass_rotary") + self.band("mass_torsional")
        if self.top_torsion_dof >= 0:
            m[self.half_bandwidth, self.top_torsion_dof] += self.config.top.inertia
        return m

    @cached_property
    def stiffness_band(self) -> np.ndarray:
        """K = Ke + Kg (Kg is zero when gravity and WOB are off), plus in a curved well the
        curved rod's membrane coupling (dsfem.model.curved)."""
        k = self.band("stiffness_elastic") + self.band("stiffness_geometric")
        if self.curve is not None:
            k = k + self.curve.curvature_band(self)
        return k

    @cached_property
    def damping_band(self) -> np.ndarray:
        """Viscous mud damping plus Rayleigh damping α M0 + β K (all zero by default)."""
        d = self.config.damping
        return (self.band("damping_viscous") + d.rayleigh_alpha * self.mass_band
                + d.rayleigh_beta * self.stiffness_band)

    def _dense(self, band: np.ndarray, copies: float = 1.0) -> np.ndarray:
        check_dense_memory(self.n_dof, copies, "a dense matrix", "use fewer elements")
        return assembly.band_to_dense(band)

    @cached_property
    def mass(self) -> np.ndarray:
        return self._dense(self.mass_band)

    @cached_property
    def stiffness(self) -> np.ndarray:
        return self._dense(self.stiffness_band)

    @cached_property
    def gyroscopic(self) -> np.ndarray:
        """G per unit Ω (skew-symmetric)."""
        return self._dense(self.band("gyroscopic"))

    def sparse(self, band: np.ndarray):
        """A band matrix as scipy.sparse CSC (for large meshes, where dense n x n is too big)."""
        import scipy.sparse as sp

        p = (band.shape[0] - 1) // 2
        n = band.shape[1]
        offsets = np.arange(p, -p - 1, -1)  # row r of the band holds diagonal j - i = p - r
        # the band layout is dia_matrix's: data[r, j] = A[j − offsets[r], j]
        return sp.dia_matrix((band, offsets), shape=(n, n)).tocsc()

    @cached_property
    def damping(self) -> np.ndarray:
        """Full damping matrix: band part plus modal damping (dense) when modal_ratio > 0."""
        modal = self.config.damping.modal_ratio > 0
        c = self._dense(self.damping_band, copies=4.0 if modal else 1.0)
        zeta = self.config.damping.modal_ratio
        if zeta > 0:
            w2, phi = eigh(self.stiffness, self.mass)
            mphi = self.mass @ phi  # mass-normalised modes: C = M Φ diag(2ζω) Φᵀ M
            c = c + (mphi * (2 * zeta * np.sqrt(np.maximum(w2, 0.0)))) @ mphi.T
        return c

    @property
    def damped(self) -> bool:
        return self.config.damping.any

    # ------------------------------------------------------------------ static state
    @cached_property
    def static_loads(self) -> tuple[np.ndarray, np.ndarray]:
        """(gravity load, prestress internal force) on the free DOFs."""
        return assembly.assemble_static_loads(self.mesh.props, self.mesh.load_intensity,
                                              self.dofmap, self.n_dof)

    @cached_property
    def bit_axial_dof(self) -> int:
        return self.dof(self.n_nodes, "u")

    @cached_property
    def bit_torsion_dof(self) -> int:
        return self.dof(self.n_nodes, "phi")

    @cached_property
    def top_torsion_dof(self) -> int:
        """The top's torsional DOF: free (≥ 0) only with a top drive, −1 for the constant-speed table."""
        return self.dof(1, "phi")

    @property
    def has_top_drive(self) -> bool:
        return self.top_torsion_dof >= 0

    @cached_property
    def top_axial_dof(self) -> int:
        """The top's axial DOF: free (≥ 0) only under a constant hook load (top.feed = "weight",
        the regenerative bit), −1 where the hook holds the string axially."""
        return self.dof(1, "u")

    @property
    def floating(self) -> bool:
        """True when K is singular: the string can move as a whole (a top drive's free rotation,
        a constant hook load's free axial drift), so K alone cannot be factored."""
        return self.has_top_drive or self.top_axial_dof >= 0

    @cached_property
    def hook_force(self) -> np.ndarray:
        """The constant hook load on the free DOFs (N, positive down the string): −(buoyed weight
        − W0) on the top's axial DOF when top.feed = "weight", so that the static state is a rest
        state with W0 at the bit; zero where the hook holds the top."""
        f = np.zeros(self.n_dof)
        if self.top_axial_dof >= 0:
            f[self.top_axial_dof] = -self.hook_load
        return f

    def static_residual(self) -> np.ndarray:
        """Gravity − prestress − W0 at the bit: zero to round-off when P(x) is the exact static
        tension (docs/theory/energies.md, Decision). Any non-zero entry is a double-counted static
        load."""
        grav, pre = self.static_loads
        r = grav - pre + self.hook_force
        if self.bit_axial_dof >= 0:
            r[self.bit_axial_dof] -= self.config.bit.applied_wob
        return r

    @property
    def hook_load(self) -> float:
        """Static tension at the top (N): buoyed weight − W0."""
        return float(self.mesh.tension[0])

    @property
    def neutral_point_height(self) -> float:
        """Height of the zero-tension point above the bit (m); 0 if the string is all in tension."""
        x, p = self.mesh.node_x, self.mesh.tension
        if p[-1] >= 0:
            return 0.0
        k = int(np.nonzero(p >= 0)[0][-1]) if (p >= 0).any() else 0
        x0 = x[k] + (x[k + 1] - x[k]) * p[k] / (p[k] - p[k + 1])
        return float(x[-1] - x0)

    # ------------------------------------------------------------------ buckling
    # (docs/theory/borehole.md)
    @cached_property
    def _lateral_pencil(self):
        """Lateral stiffness in band storage, K(W0) = K_weight − W0·K_unit over the lateral DOFs
        (with the config's lateral boundary conditions, also for a lateral=False model): K_weight
        = Ke + Kg with the tension of the string's weight alone, K_unit = Kg of a unit tension
        (Kg is linear in the tension, so this is exact)."""
        cfg = self.config
        fixed = boundary_fixed(cfg, self.n_nodes, lateral=True)
        for name in ("u", "phi"):
            fixed[:, NODE_DOFS.index(name)] = True
        _, dofmap = _numbering(fixed, self.n_elements)
        n = int((~fixed).sum())
        p = assembly.half_bandwidth(dofmap)
        props = self.mesh.props.copy()
        weight = self.mesh.tension + cfg.bit.applied_wob  # tension at W0 = 0
        props[:, PROP_TENSION_1], props[:, PROP_TENSION_2] = weight[:-1], weight[1:]
        lin = assembly.assemble_linear(props, dofmap, n, p)
        k_weight = (lin[LINEAR_MATRICES_INDEX["stiffness_elastic"]]
                    + lin[LINEAR_MATRICES_INDEX["stiffness_geometric"]])
        return k_weight, unit_tension_geometric_band(props, dofmap, n, p), p

    @cached_property
    def geometric_stiffness_unit_band(self) -> np.ndarray:
        """Kg of a unit uniform tension on this model's free DOFs (band): K(W) = K(W0) − (W −
        W0)·this, since a change of WOB shifts the tension uniformly."""
        return unit_tension_geometric_band(self.mesh.props, self.dofmap, self.n_dof,
                                           self.half_bandwidth)

    def lateral_stable(self, wob: float) -> bool:
        """True if the lateral stiffness at W0 = `wob` (N) is positive definite (not buckled)."""
        k_weight, k_unit, p = self._lateral_pencil
        if k_weight.shape[1] == 0:
            return True
        work = np.zeros((p + 1, k_weight.shape[1]))
        return bool(assembly.band_cholesky(k_weight - wob * k_unit, p, work))

    @cached_property
    def buckling_wob(self) -> float:
        """WOB (N) at which the lowest eigenvalue of the lateral stiffness with the static
        tension reaches zero, found by bisection on positive definiteness (band Cholesky); 0 if
        the string buckles under its own weight (mud denser than steel), inf if it never does."""
        k_weight, _, _ = self._lateral_pencil
        if k_weight.shape[1] == 0 or not self.lateral_stable(0.0):
            return 0.0 if k_weight.shape[1] else math.inf
        bracket = first_unstable(self.lateral_stable,
                                 max(1e3, abs(float(self.mesh.tension[0] + self.config.bit.applied_wob))),
                                 1e15, BUCKLING_RTOL)
        return math.inf if bracket is None else 0.5 * (bracket[0] + bracket[1])

    @property
    def buckled(self) -> bool:
        """True if the string buckles under W0 and its weight (the model has no valid state)."""
        return not self.lateral_stable(self.config.bit.applied_wob)

    def compression_start(self) -> str:
        """Where the compressed part of the string begins at W0, in words (for messages)."""
        x, p = self.mesh.node_x, self.mesh.tension
        if p[-1] >= 0:
            return "no part of the string is in compression"
        if p[0] <= 0:
            return f"the whole string is in compression (hook load {p[0] / 1e3:.0f} kN)"
        height = self.neutral_point_height
        depth = x[-1] - height
        el = min(int(np.searchsorted(x, depth, side="right")) - 1, self.n_elements - 1)
        name = self.config.sections[int(self.mesh.element_section[el])].name
        return f"compression starts {height:.1f} m above the bit, in section {name!r}"

    def check_buckling(self) -> None:
        """Raise BucklingError (one line) if the string buckles at its W0: every analysis calls
        this (modes, simulate, transient, stability; sweeps record such points as buckled)."""
        if not self.buckled:
            return
        wob, crit = self.config.bit.applied_wob, self.buckling_wob
        raise BucklingError(
            f"bit.wob = {wob:g} N: the string buckles (buckling WOB {crit / 1e3:.1f} kN for these "
            f"sections, mud and boundary conditions; {self.compression_start()}); the model has "
            f"no valid state past buckling: lower the WOB below {crit / 1e3:.1f} kN or use "
            "stiffer collars")

    def __repr__(self) -> str:
        kind = "" if self.lateral else " (axial and torsional only)"
        return (f"Model({self.config.title!r}: {self.n_elements} elements, {self.n_dof} free DOF{kind}, "
                f"{self.config.total_length:g} m, hook load {self.hook_load / 1e3:.1f} kN)")


LINEAR_MATRICES_INDEX = {name: k for k, name in enumerate(assembly.LINEAR_MATRICES)}
#: columns of the kernel props holding an element's end tensions (generated contract)
PROP_TENSION_1, PROP_TENSION_2 = PROP_NAMES.index("P1"), PROP_NAMES.index("P2")


def unit_tension_geometric_band(props: np.ndarray, dofmap: np.ndarray, n: int, p: int) -> np.ndarray:
    """Kg of a unit uniform tension (band): Kg is linear in the tension, so the geometric
    stiffness of any uniform change of tension ΔP is ΔP times this."""
    props = props.copy()
    props[:, PROP_TENSION_1] = props[:, PROP_TENSION_2] = 1.0
    return assembly.assemble_linear(props, dofmap, n, p)[LINEAR_MATRICES_INDEX["stiffness_geometric"]]


def boundary_fixed(config: Config, n_nodes: int, lateral: bool = True) -> np.ndarray:
    """(n_nodes, DOFS_PER_NODE) mask of the DOFs held by the boundary conditions
    (docs/theory/equations.md)."""
    fixed = np.zeros((n_nodes, DOFS_PER_NODE), dtype=bool)
    top, bit = config.top, config.bit
    # the hook holds the string axially, except under a constant hook load (top.feed = "weight",
    # the regenerative bit: docs/theory/regenerative_bit.md), where the top moves axially
    fixed[0, NODE_DOFS.index("u")] = getattr(top, "feed", None) != "weight"
    fixed[0, NODE_DOFS.index("phi")] = True  # constant-speed table: relative twist 0
    for name in LATERAL_FIXED[top.lateral]:
        fixed[0, NODE_DOFS.index(name)] = True
    for name in LATERAL_FIXED[bit.lateral]:
        fixed[-1, NODE_DOFS.index(name)] = True
    if bit.axial == "fixed":
        fixed[-1, NODE_DOFS.index("u")] = True
    if top.model == "drive":  # the top drive's own inertia carries the top twist (dsfem.laws.control)
        fixed[0, NODE_DOFS.index("phi")] = False
    if not lateral:
        for name in LATERAL_FIXED["clamped"]:
            fixed[:, NODE_DOFS.index(name)] = True
    return fixed


def _numbering(fixed: np.ndarray, n_elements: int) -> tuple[np.ndarray, np.ndarray]:
    """(free index of every global DOF, −1 if fixed; element dofmap over the free DOFs)."""
    free_index = -np.ones(fixed.size, dtype=np.int64)
    free_index[~fixed.ravel()] = np.arange(int((~fixed).sum()))
    return free_index, free_index[_element_dofs(n_elements)]


def _element_dofs(n_elements: int) -> np.ndarray:
    """(n_elements, ELEMENT_DOFS) global DOF of each element coordinate (DOF_NAMES order): the
    element's two nodes' coordinates, one after the other."""
    first = DOFS_PER_NODE * np.arange(n_elements)[:, None]
    return (first + np.arange(ELEMENT_DOFS)[None, :]).astype(np.int64)


def check_element_lengths(config: Config) -> None:
    """Refuse neighbouring elements whose lengths differ by more than MAX_ELEMENT_LENGTH_RATIO,
    naming the sections: past it the stiffness mixes terms too far apart for double precision."""
    secs = config.sections
    lengths = [s.length / s.elements for s in secs]
    for a, b, la, lb in zip(secs[:-1], secs[1:], lengths[:-1], lengths[1:]):
        ratio = max(la, lb) / min(la, lb)
        if ratio > MAX_ELEMENT_LENGTH_RATIO:
            short = a if la < lb else b
            raise ConfigError(
                f"sections {short.name!r}: its elements ({min(la, lb):.3g} m) and those of "
                f"{(b if short is a else a).name!r} ({max(la, lb):.3g} m) differ by a factor "
                f"{ratio:.3g} (at most {MAX_ELEMENT_LENGTH_RATIO:g}: the stiffness would be "
                "round-off); change the section's length or the elements of either section")


def build_mesh(config: Config) -> Mesh:
    """Elements of each section (equal lengths), properties and the static tension P(x).

    P is the buoyed weight of the string below x minus W0 (docs/theory/energies.md); it is linear
    within an element, so the nodal values define it exactly.
    """
    g, rho_mud = config.environment.gravity, config.environment.mud_density
    # cos α: only gravity along the hole loads P (docs/theory/borehole.md)
    g *= config.wellbore.axial_gravity_share
    rows, sec_index, lengths, load = [], [], [], []
    for k, s in enumerate(config.sections):
        m = s.material
        le = s.length / s.elements
        w = m.density * s.area * g * (1.0 - rho_mud / m.density)
        d = config.damping
        values = {"l": le, "rho": m.density, "A": s.area, "I": s.second_moment,
                  "J": s.polar_moment, "E": m.youngs_modulus, "G": m.shear_modulus,
                  "P1": 0.0, "P2": 0.0,  # the tension, set below
                  "c_axial": d.mud_axial, "c_lateral": d.mud_lateral,
                  "c_torsional": d.mud_torsional}
        for _ in range(s.elements):
            rows.append([values[name] for name in PROP_NAMES])
            sec_index.append(k)
            lengths.append(le)
            load.append(w)
    props = np.array(rows, dtype=np.float64)
    lengths = np.array(lengths)
    load = np.array(load)
    node_x = np.concatenate([[0.0], np.cumsum(lengths)])
    if config.wellbore.stations:  # along a surveyed path: w cos I, each element's mean cos I
        path = path_of(config)
        tvd = path.position(np.minimum(node_x, path.total_depth))[:, 2]
        load = load * (np.diff(tvd) / lengths)
    # tension from the bit up: P(L) = −W0, dP/dx = −w
    below = np.concatenate([np.cumsum((load * lengths)[::-1])[::-1], [0.0]])
    tension = below - config.bit.applied_wob
    props[:, PROP_TENSION_1] = tension[:-1]
    props[:, PROP_TENSION_2] = tension[1:]
    return Mesh(node_x=node_x, element_section=np.array(sec_index), props=props,
                load_intensity=load, tension=tension)


def first_unstable(stable, start: float, limit: float, rtol: float) -> tuple[float, float] | None:
    """(lo, hi): a bracket, hi − lo <= rtol·hi, of the first load W (N) at which ``stable(W)`` is
    False, given that it is True at 0: doubled from ``start`` until it fails, then bisected. None
    when it still holds past ``limit``. ``stable`` may keep state between calls (a solve continued
    from the last stable one): it is called with the loads in this order, and no other."""
    lo, w = 0.0, start
    while stable(w):
        lo, w = w, 2.0 * w
        if w > limit:
            return None
    hi = w
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo, hi
