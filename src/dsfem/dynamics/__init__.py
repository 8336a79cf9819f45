"""Layer 4: time integration. The compiled system, its workspace and layouts (system, layout:
built by one function, read by name), the right-hand side (rhs), the schemes (schemes/: dopri5,
dop853, generalized_alpha, exponential) and what they share (stepping), the integrators by name
(registry) and the ``Dynamics`` driver (integrate). Imports ``laws``, ``model`` and
``dsfem.reduction``. docs/theory/integrators.md describes the contract."""
