"""Layer 4: time integration. The compiled system (packing, right-hand side, Newton tangents),
the explicit DOPRI5 and implicit generalized-α integrators, reduced modal models, and the
``Dynamics`` driver. Imports ``laws`` and ``model``."""
