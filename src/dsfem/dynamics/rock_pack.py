"""The regenerative bit's packed parameters in the compiled system (docs/theory/regenerative_bit.md).

With ``[bit.rock]`` the System's ``law_params`` is the law's own packed array
(dsfem.laws.rock.pack_rock, positions P_*) followed by what the integrators add (RB_* below),
and ``iflags[F_ROCK] = 1``. Kept apart from dsfem.dynamics.rock_bit (the compiled forces) so
that dsfem.dynamics.system can build it without importing the right-hand side.
"""

from __future__ import annotations

import math

import numpy as np

from dsfem.errors import InputError
from dsfem.laws.rock import DEFAULT_CELLS, N_HEADER, N_OUT, N_PARAMS, P_BLADES, pack_rock

#: after the law's N_PARAMS values: the bit's prescribed advance rate V (m/s; the feed rate of a
#: rate-fed string, the bit's own rate with bit.axial = "fixed"), the bit's entry of M0⁻¹ e_u
#: (1/kg: the axial hold force's compliance, 0 when the bit is held axially), the profile's cells
RB_ROP, RB_Z_AXIAL, RB_CELLS = N_PARAMS, N_PARAMS + 1, N_PARAMS + 2
N_ROCK_SYSTEM = N_PARAMS + 3

#: the block in the workspace (its flattened offset ws[W_SCALARS, WS_ROCK]): the absolute U (m) and Φ (rad) of the last evaluation, the hold
#: torque (N m) and the hold force (N) computed there, 1 where the stuck bit's torque held and
#: 1 where the wear flats held it axially, 1 when the row is in use (commit_step's switch),
#: rock_forces' output (N_OUT), a copy of law_params (N_ROCK_SYSTEM), then the rock profile
#: (dsfem.laws.rock) as of the last accepted step
RT_U, RT_PHI, RT_HOLD_T, RT_HOLD_W, RT_HELD_T, RT_HELD_W, RT_ACTIVE = range(7)
RT_OUT = 7
RT_PARAMS = RT_OUT + N_OUT
RT_SIZE = RT_PARAMS + N_ROCK_SYSTEM


def pack_rock_system(model, rock, cells: int = DEFAULT_CELLS) -> np.ndarray:
    """law_params of a model with [bit.rock]: pack_rock(rock), then RB_ROP, RB_Z_AXIAL (filled by
    build_system), RB_CELLS. A constant-hook-load feed (top.feed = "weight") is refused in one
    line: the full model holds the top axially (only the stability analysis frees it)."""
    cfg = model.config
    if cfg.bit.axial == "free" and getattr(cfg.top, "feed", None) == "weight":
        raise InputError('top.feed = "weight": the time integrators hold the top axially; use '
                         'feed = "rate" (dsfem stability maps the weight-fed string)')
    rop = cfg.bit.rop
    if rop is None or not (math.isfinite(rop) and rop > 0):
        raise InputError(f"bit.rop_m_per_h = {cfg.bit.rop_m_per_h!r}: must be a finite number > 0 "
                         "m/h with [bit.rock]")
    out = np.zeros(N_ROCK_SYSTEM)
    out[:N_PARAMS] = pack_rock(rock)
    out[RB_ROP] = rop
    out[RB_CELLS] = cells
    return out


def rock_workspace_width(law_params: np.ndarray) -> int:
    """The workspace values the regenerative bit's block needs: RT_SIZE, then its profile."""
    return RT_SIZE + N_HEADER + 2 * int(law_params[RB_CELLS])


def blades(law_params: np.ndarray) -> int:
    """The bit's number of blades n."""
    return int(law_params[P_BLADES])
