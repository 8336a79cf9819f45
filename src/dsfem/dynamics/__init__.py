"""Layer 4: time integration. The compiled system and its layouts (system: built by one
function, read by name), the right-hand side and explicit DOPRI5 (rhs), the implicit
generalized-α with its Newton tangents (implicit), reduced modal models and the ``Dynamics``
driver (integrate). Imports ``laws`` and ``model``."""
