"""The integrators by name: what each one is, its compiled function, the counters it reports
from the shared stats layout and the history (aux) it carries between chunks.

    SCHEMES["dop853"].function(sys, y0, t_out, rtol, atol, h0, max_step, max_steps, ws)
    resolve("implicit", reduced=True, exponential=False)   # -> "dop853"

Dynamics.run(method=...) takes a scheme's name or an alias (ALIASES); Dynamics.scheme says which
scheme an alias runs for its model. docs/theory/integrators.md describes the schemes and the
contract they share (dsfem.dynamics.system: System, workspace, layouts; dsfem.dynamics.stepping).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from dsfem.dynamics.schemes import dop853, dopri5, exponential, generalized_alpha
from dsfem.dynamics.system import S_JACOBIANS, S_NEWTON, S_NFEV, S_REJECTED, S_STEPS
from dsfem.errors import InputError

#: the counters every compiled scheme reports (Response.stats key, STATS slot)
COMMON_STATS = (("steps", S_STEPS), ("rejected", S_REJECTED), ("rhs_evaluations", S_NFEV))


@dataclass(frozen=True)
class Scheme:
    """One integrator: name, what it is, its compiled function (None: SciPy's solve_ivp), the
    Response.stats counters it reports ((key, STATS slot), in order), the size of the history it
    carries between chunks (aux_size(n) for n DOF; None: none), and which models it runs."""

    name: str
    description: str
    function: Callable | None
    stats: tuple[tuple[str, int], ...]
    aux_size: Callable[[int], int] | None
    full: bool
    reduced: bool


SCHEMES: dict[str, Scheme] = {s.name: s for s in (
    Scheme("dopri5", "Dormand-Prince 5(4), explicit, in numba", dopri5.dopri5, COMMON_STATS, None,
           full=True, reduced=True),
    Scheme("dop853", "Dormand-Prince 8(5,3), explicit, in numba", dop853.dop853, COMMON_STATS,
           None, full=True, reduced=True),
    Scheme("generalized_alpha", "generalized-α with banded Newton, in numba",
           generalized_alpha.generalized_alpha,
           COMMON_STATS + (("newton_iterations", S_NEWTON), ("newton_matrices", S_JACOBIANS)),
           generalized_alpha.aux_size, full=True, reduced=False),
    Scheme("exponential", "exponential Adams-Moulton of order 3 for the reduced stick-slip "
           "model, in numba", exponential.exponential,
           COMMON_STATS + (("newton_iterations", S_NEWTON), ("coefficient_sets", S_JACOBIANS)),
           lambda n: exponential.aux_size(), full=False, reduced=True),
    Scheme("scipy", "scipy.integrate.solve_ivp (DOP853 by default) on the compiled right-hand "
           "side: the reference", None, (), None, full=True, reduced=True),
)}

#: names kept for what they run: "fast" is DOPRI5; "implicit" is generalized-α on a full model
#: and, on a reduced one, the exponential integrator where it applies
#: (dsfem.dynamics.schemes.exponential.applies), else DOP853
ALIASES = {"fast": "dopri5 (every model)",
           "implicit": "generalized_alpha (full model); exponential or dop853 (reduced model)"}

#: what Dynamics.run(method=...) accepts
METHODS = tuple(SCHEMES) + tuple(ALIASES)


def resolve(method: str, reduced: bool, exponential: bool) -> str:
    """The scheme that `method` (a name or an alias) runs on a full or reduced model
    (exponential: the exponential integrator applies to it)."""
    if method == "fast":
        return "dopri5"
    if method == "implicit":
        if not reduced:
            return "generalized_alpha"
        return "exponential" if exponential else "dop853"
    if method not in SCHEMES:
        raise InputError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    if method == "exponential":  # Dynamics.run says where it applies
        return method
    scheme = SCHEMES[method]
    if reduced and not scheme.reduced:
        raise InputError(f"method = {method!r}: only for the full model (modes = None); a "
                         "reduced model runs dopri5, dop853, exponential or scipy")
    return method
