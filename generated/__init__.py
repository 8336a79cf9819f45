# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# inputs sha256: b010de39b44175d1525e7a2ca7bcb100ce2f883f4a9f86bf52b31c15e780ae97
"""Generated numba element kernels (see manifest.json and derive/)."""

from .element_kernels import mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, lateral_load_unit  # noqa: F401
from .state_kernels import mass_coupling, coupling_force, axial_bending_energy, axial_bending_force, axial_bending_tangent  # noqa: F401
from .element_kernels import DOF_NAMES, PROP_NAMES  # noqa: F401

# kernels: mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, mass_coupling, coupling_force, axial_bending_energy, axial_bending_force, axial_bending_tangent, lateral_load_unit
# contact kernels (node, not element): dsfem.generated.contact_kernels
