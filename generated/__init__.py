# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# inputs sha256: 8478f6079a696033040e9a91c7a7e52c5ff29adf89336d153d8e8763cb667aa9
"""Generated numba element kernels (see manifest.json and derive/)."""

from .element_kernels import mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force  # noqa: F401
from .state_kernels import mass_coupling, coupling_force, axial_bending_energy, axial_bending_force, axial_bending_tangent  # noqa: F401
from .element_kernels import DOF_NAMES, PROP_NAMES  # noqa: F401

# kernels: mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, mass_coupling, coupling_force, axial_bending_energy, axial_bending_force, axial_bending_tangent
