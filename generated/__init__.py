# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# inputs sha256: cae2a7e59d59eef2245a4c66f8176c941383aa8ba954b5a97e50bd1b175b0954
"""Generated numba element kernels (see manifest.json and derive/)."""

from .element_kernels import mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, lateral_load_unit  # noqa: F401
from .state_kernels import mass_coupling, coupling_force, coupling_force_tangent_rate, axial_bending_energy, axial_bending_force, axial_bending_tangent  # noqa: F401
from .element_kernels import DOF_NAMES, LINEAR_MATRICES, PROP_NAMES, linear_matrices  # noqa: F401

# kernels: mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, mass_coupling, coupling_force, coupling_force_tangent_rate, axial_bending_energy, axial_bending_force, axial_bending_tangent, lateral_load_unit
# contact kernels (node, not element): dsfem.generated.contact_kernels
