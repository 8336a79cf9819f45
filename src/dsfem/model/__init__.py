"""Layer 2: the drill string. Config validation, mesh and assembly of the generated element
kernels, the static state, buckling, the borehole and the linear subsystems (eigenproblems, the
torsional subsystem) that the layers above read. Imports ``dsfem.io`` at most."""
