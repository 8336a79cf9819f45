# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# inputs sha256: a32638cbe081374dc7a2cda0acf9f50361ac8e74125bcadaf55b1fc1ca6a6db9
"""Generated numba element kernels (see manifest.json and derive/)."""

from .element_kernels import mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, lateral_load_unit  # noqa: F401
from .state_kernels import mass_coupling, coupling_force, coupling_force_tangent_rate, axial_bending_energy, axial_bending_force, axial_bending_tangent  # noqa: F401
from .element_kernels import DOF_NAMES, LINEAR_MATRICES, PROP_NAMES, linear_matrices  # noqa: F401

# kernels: mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, mass_coupling, coupling_force, coupling_force_tangent_rate, axial_bending_energy, axial_bending_force, axial_bending_tangent, lateral_load_unit
# contact kernels (node, not element): dsfem.generated.contact_kernels
# wall friction kernels (node, held lateral): dsfem.generated.wall_kernels
