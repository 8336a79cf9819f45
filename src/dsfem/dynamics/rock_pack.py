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


def pack_rock_system(model, rock, omega: float, cells: int = DEFAULT_CELLS) -> np.ndarray:
    """law_params of a model with [bit.rock] turned at ``omega`` (rad/s): pack_rock(rock), then
    RB_ROP, RB_Z_AXIAL (filled by build_system), RB_CELLS.

    RB_ROP is the rate of steady drilling: bit.rop_m_per_h with bit.axial = "fixed" or
    top.feed = "rate"; under a constant hook load (top.feed = "weight") the rate at which the
    bit cuts bit.wob at this speed, V0 = Ω d0/(2π) with d0 = (W0 − σ a l)/(ζ ε a), and the
    string's DOFs are measured in the frame lowered at V0 (docs/theory/regenerative_bit.md)."""
    cfg = model.config
    if cfg.bit.axial == "free" and getattr(cfg.top, "feed", None) == "weight":
        rop = steady_rate(rock, cfg.bit.applied_wob, omega)
    else:
        rop = cfg.bit.rop
        if rop is None or not (math.isfinite(rop) and rop > 0):
            raise InputError(f"bit.rop_m_per_h = {cfg.bit.rop_m_per_h!r}: must be a finite number "
                             "> 0 m/h with [bit.rock]")
    out = np.zeros(N_ROCK_SYSTEM)
    out[:N_PARAMS] = pack_rock(rock)
    out[RB_ROP] = rop
    out[RB_CELLS] = cells
    return out


def steady_rate(rock, wob: float, omega: float) -> float:
    """The rate of penetration (m/s) of steady drilling at weight on bit ``wob`` (N) and speed
    ``omega`` (rad/s): W0 = ζ ε a d0 + σ a l with d0 = 2π V/Ω, so V = Ω (W0 − σ a l)/(2π ζ ε a).
    One-line InputError when W0 <= σ a l (the wear flats carry it all: the bit does not cut)."""
    flat = rock.wear_flat_weight
    if not (math.isfinite(wob) and wob > flat):
        raise InputError(f"bit.wob = {wob!r}: must be > the wear-flat force sigma a l = {flat:.6g} N "
                         'with top.feed = "weight" (else the bit does not cut)')
    if not (math.isfinite(omega) and omega > 0):
        raise InputError(f"rpm = {omega * 30 / math.pi!r}: must be > 0 rev/min with [bit.rock]")
    depth = (wob - flat) / (rock.cutting_ratio * rock.intrinsic_specific_energy * rock.radius)
    return float(omega * depth / (2 * math.pi))


def rock_workspace_width(law_params: np.ndarray) -> int:
    """The workspace values the regenerative bit's block needs: RT_SIZE, then its profile."""
    return RT_SIZE + N_HEADER + 2 * int(law_params[RB_CELLS])


def blades(law_params: np.ndarray) -> int:
    """The bit's number of blades n."""
    return int(law_params[P_BLADES])
