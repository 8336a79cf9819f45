"""The time-stepping schemes, each its tables (or update formulas), error estimate and order;
what they share is dsfem.dynamics.stepping, and dsfem.dynamics.registry names them.

    dopri5             Dormand-Prince 5(4), explicit, 4th-order dense output
    dop853             Dormand-Prince 8(5,3), explicit, 7th-order dense output
    generalized_alpha  Chung & Hulbert's generalized-α with banded Newton (full models)
    exponential        exponential Adams-Moulton of order 3 (reduced stick-slip models)

Every one is called as ``scheme(sys, y0, t_out, rtol, atol, h0, max_step, max_steps, ws, ...)``
and returns ``(Y, stats, status)`` with the stats layout dsfem.dynamics.system.STATS
(docs/theory/integrators.md).
"""
