# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# inputs sha256: da4d1a077ea4f0e2976e4cb752c7329929ed0d68cf425ea7dbe1bb4a0757a963
"""Generated numba element kernels (see manifest.json and derive/)."""

from .element_kernels import mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, lateral_load_unit  # noqa: F401
from .state_kernels import mass_coupling, coupling_force, coupling_force_tangent_rate, axial_bending_energy, axial_bending_force, axial_bending_tangent  # noqa: F401
from .element_kernels import DOF_NAMES, LINEAR_MATRICES, PROP_NAMES, linear_matrices  # noqa: F401

# kernels: mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, mass_coupling, coupling_force, coupling_force_tangent_rate, axial_bending_energy, axial_bending_force, axial_bending_tangent, lateral_load_unit
# contact kernels (node, not element): dsfem.generated.contact_kernels
