"""Kernel specs: which symbolic results become which generated numba kernel.

A spec names the kernel, its inputs (always `props`, optionally the local state `e`, `ed`), and
its output: a 12x12 matrix (symmetric or not) or a 12-vector or a scalar written to `out[0]`.
The print stage (generate.py) only sees these specs; templates only see strings.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

import contact as C
import symbolic as S
import wall as W


@dataclass(frozen=True)
class KernelSpec:
    name: str
    module: str  # generated module the kernel lives in
    doc: str
    expr: sp.Matrix  # 12x12, 12x1 or 1x1
    inputs: tuple[str, ...]  # subset of ("props", "e", "ed"), in signature order
    symmetric: bool = False
    #: the symbols behind each input name, when not the element's (PROPS, e, ed): node kernels
    arguments: tuple[tuple[str, tuple[sp.Symbol, ...]], ...] = ()
    #: expand before CSE; False keeps differences such as the penetration r − r_c intact
    #: (expanded, k(r − r_c)²/2s becomes k(r² − 2 r r_c + r_c²)/2s: cancellation near contact)
    expand: bool = True

    @property
    def shape(self):
        r, c = self.expr.shape
        if (r, c) == (1, 1):
            return (1,)
        return (r,) if c == 1 else (r, c)


def kernel_specs() -> list[KernelSpec]:
    m = S.element_matrices()
    sd = S.state_dependent_terms()
    lin = "element_kernels"
    nl = "state_kernels"
    return [
        KernelSpec("mass_translational", lin,
                   "Translational consistent mass Mt (docs/theory/energies.md).",
                   m["mass_translational"], ("props",), True),
        KernelSpec("mass_rotary", lin, "Rotary-inertia mass Mr from ½ρI(θ̇y²+θ̇z²).",
                   m["mass_rotary"], ("props",), True),
        KernelSpec("mass_torsional", lin, "Torsional mass Mφ from ½ρJφ̇².",
                   m["mass_torsional"], ("props",), True),
        KernelSpec("gyroscopic", lin, "Gyroscopic matrix per unit Ω (skew), from −ρJΩθyθ̇z.",
                   m["gyroscopic"], ("props",)),
        KernelSpec("stiffness_elastic", lin, "Elastic stiffness: axial, both bending planes, torsion.",
                   m["stiffness_elastic"], ("props",), True),
        KernelSpec("stiffness_geometric", lin,
                   "Geometric (gravity/WOB prestress) stiffness for tension P1 -> P2 linear along the element.",
                   m["stiffness_geometric"], ("props",), True),
        KernelSpec("damping_viscous", lin,
                   "Viscous mud damping: c_axial, c_lateral, c_torsional per unit length.",
                   m["damping_viscous"], ("props",), True),
        KernelSpec("axial_load_unit", lin, "Consistent nodal load of a unit axial load per unit length.",
                   m["axial_load_unit"], ("props",)),
        KernelSpec("prestress_force", lin, "Internal force of the static tension, δ∫Pũ′dx.",
                   m["prestress_force"], ("props",)),
        KernelSpec("mass_coupling", nl,
                   "State-dependent mass −2Me(e) of the torsional-transverse inertia coupling.",
                   sd["mass_coupling"], ("props", "e"), True),
        KernelSpec("coupling_force", nl,
                   "Velocity-dependent force of the torsional-transverse inertia coupling (right-hand side).",
                   sd["coupling_force"], ("props", "e", "ed")),
        KernelSpec("coupling_force_tangent_rate", nl,
                   "Newton tangent ∂f_c/∂ė of the inertia-coupling force (dsfem.dynamics.implicit); "
                   "∂f_c/∂e ≡ 0.",
                   sd["coupling_force_tangent_rate"], ("props", "e", "ed")),
        KernelSpec("axial_bending_energy", nl,
                   "Nonlinear axial-bending strain energy ∫½EAũ′(v′²+w′²)+⅛EA(v′²+w′²)² dx.",
                   sp.Matrix([[sd["axial_bending_energy"]]]), ("props", "e")),
        KernelSpec("axial_bending_force", nl, "Internal force ∂U_nl/∂e of the axial-bending coupling.",
                   sd["axial_bending_force"], ("props", "e")),
        KernelSpec("axial_bending_tangent", nl, "Tangent stiffness ∂²U_nl/∂e² of the axial-bending coupling.",
                   sd["axial_bending_tangent"], ("props", "e"), True),
        KernelSpec("lateral_load_unit", lin,
                   "Consistent nodal load of a unit lateral load per unit length along v (low side).",
                   C.lateral_load_unit(), ("props",)),
    ]


def linear_matrix_names(specs: list[KernelSpec]) -> tuple[str, ...]:
    """The constant element matrices: the kernels of the element's props alone with a 12x12
    output, in spec order. The runtime assembles them as one stack in this order
    (dsfem.model.assembly.assemble_linear), from the generated LINEAR_MATRICES and
    linear_matrices."""
    return tuple(s.name for s in specs if s.inputs == ("props",) and s.shape == (12, 12))


def contact_kernel_specs() -> list[KernelSpec]:
    """Node-to-wall contact kernels (derive/contact.py): props = CONTACT_PROPS, e = (v, w, φ, u)
    of the node, ed = their rates."""
    law = C.contact_law()
    mod = "contact_kernels"
    args = (("props", C.CONTACT_PROPS), ("e", tuple(C.q)), ("ed", tuple(C.qd)))
    return [
        KernelSpec("contact_force", mod,
                   "Generalised wall-contact force on (v, w, φ, u): penalty normal force with "
                   "damping, regularised static/kinetic friction against the whole sliding "
                   "velocity, its torque and its axial drag.",
                   law["force"], ("props", "e", "ed"), arguments=args, expand=False),
        KernelSpec("contact_stiffness", mod, "Tangent ∂Q/∂(v, w, φ, u) of the contact force.",
                   law["stiffness"], ("props", "e", "ed"), arguments=args, expand=False),
        KernelSpec("contact_damping", mod, "Tangent ∂Q/∂(v̇, ẇ, φ̇, u̇) of the contact force.",
                   law["damping"], ("props", "e", "ed"), arguments=args, expand=False),
        KernelSpec("contact_energy", mod, "Elastic energy of the penalty normal force, ∫N_el dδ.",
                   sp.Matrix([[law["energy"]]]), ("props", "e"), arguments=args, expand=False),
        KernelSpec("contact_normal_force", mod, "Normal force N ≥ 0 (the side force of this node).",
                   sp.Matrix([[law["normal_force"]]]), ("props", "e", "ed"), arguments=args, expand=False),
    ]


def wall_kernel_specs() -> list[KernelSpec]:
    """The held-lateral model's wall friction kernels (derive/wall.py): props = WALL_PROPS, ed =
    (u̇, φ̇) of the node."""
    law = W.wall_friction_law()
    mod = "wall_kernels"
    args = (("props", W.WALL_PROPS), ("ed", tuple(W.qd)))
    return [
        KernelSpec("wall_friction_force", mod,
                   "Wall friction on (u, φ) of a node held on the wall: static and kinetic "
                   "coefficients against the whole sliding velocity, regularised stick.",
                   law["force"], ("props", "ed"), arguments=args, expand=False),
        KernelSpec("wall_friction_damping", mod,
                   "Tangent ∂Q/∂(u̇, φ̇) of the wall friction (2 x 2, row-major).",
                   law["damping"], ("props", "ed"), arguments=args, expand=False),
    ]
