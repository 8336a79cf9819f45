# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# inputs sha256: c3a2b11e6322652e6aa9b7cf00fbade2832fec5688a4ec834592e51713da7946
"""Generated numba element kernels (see manifest.json and derive/)."""

from .element_kernels import mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force  # noqa: F401
from .state_kernels import mass_coupling, coupling_force, axial_bending_energy, axial_bending_force, axial_bending_tangent  # noqa: F401
from .element_kernels import DOF_NAMES, PROP_NAMES  # noqa: F401

# kernels: mass_translational, mass_rotary, mass_torsional, gyroscopic, stiffness_elastic, stiffness_geometric, damping_viscous, axial_load_unit, prestress_force, mass_coupling, coupling_force, axial_bending_energy, axial_bending_force, axial_bending_tangent
