# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# inputs sha256: 4e402c52a14d8ea5e0c46e1a17a181f13ebd5995e5ee515ee486901099f98ac6
"""Generated numba element kernels (see manifest.json and derive/)."""

from .element_kernels import mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force  # noqa: F401
from .state_kernels import mass_coupling, coupling_force, coupling_force_tangent_rate, axial_bending_energy, axial_bending_force, axial_bending_tangent  # noqa: F401
from .element_kernels import DOF_NAMES, PROP_NAMES  # noqa: F401

# kernels: mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, mass_coupling, coupling_force, coupling_force_tangent_rate, axial_bending_energy, axial_bending_force, axial_bending_tangent
