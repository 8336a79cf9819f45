"""The regenerative bit law (Richard, Germay & Detournay 2007; docs/theory/regenerative_bit.md).

Each of the n blades cuts the rock surface left by the blade before it, so the depth of cut per
revolution is d = n (U(t) − U(t − t_n)) with Φ(t) − Φ(t − t_n) = 2π/n. Instead of a time-indexed
history (which grows without bound while the bit is stuck) the law keeps the rock surface over one
blade sector [0, 2π/n) of the bit's angle: all n blades sit at the same angle in sector
coordinates, so one surface serves them all.

Conventions (SI): U is the bit's absolute axial position (m, positive downward, the direction of
drilling: the steady advance V t plus the string's axial displacement at the bit); Φ the bit's
absolute angle (rad, the table's Ω t plus the bit's torsional DOF), positive in the drilling
direction. W (N) is the axial force of the rock on the bit, positive upward (it opposes U), T
(N m) the torque on bit, positive against a positive Φ̇: the signs of WOB and TOB in
dsfem.laws.bit.

The profile is one float64 array (:func:`new_profile`, :func:`steady_profile`): a header with the
committed state (Φ, U of the last accepted step), then the surface ``s`` at the cell nodes
θ_j = j h, h = 2π/(n m), and ``prev``, each node's value before the last blade passed it. A blade
at sector angle θ in cell j sees the surface the previous blade left: node j+1 ahead of it (s) and
node j behind it (prev, if the current blade has passed it in a committed step; else s), linearly
interpolated. :func:`rock_forces` only reads the profile (a rejected step leaves no trace);
:func:`commit` lowers the surface where the blades passed between the committed state and an
accepted one. The forces are linear in d, so their tangents are written out here (no SymPy
derivation is needed: ∂d/∂U = n, ∂d/∂Φ = −n ∂s/∂θ).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dsfem.errors import InputError
from dsfem.model.options import ROCK_PARAMS, check_rock_params

#: packed parameter array positions: ROCK_PARAMS order, then the two speed bands of pack_rock
(P_BLADES, P_RADIUS, P_EPSILON, P_ZETA, P_SIGMA, P_WEAR_FLAT, P_MU, P_GAMMA,
 P_STICK_BAND, P_LIFT_BAND) = range(len(ROCK_PARAMS) + 2)
N_PARAMS = len(ROCK_PARAMS) + 2

#: profile header: committed bit angle (rad) and axial position (m), number of cells
H_PHI, H_U, H_CELLS = 0, 1, 2
N_HEADER = 3

#: rock_forces output layout
(O_W, O_T, O_DW_DU, O_DW_DPHI, O_DT_DU, O_DT_DPHI, O_DEPTH, O_W_CUT, O_T_CUT, O_W_FLAT, O_T_FLAT,
 O_TORQUE_FORWARD, O_TORQUE_BACKWARD, O_WEIGHT_MIN, O_WEIGHT_MAX, O_STATE) = range(16)
N_OUT = 16
#: torsional state in out[O_STATE]: off the rock, sliding forward, stuck, sliding backward
STATE_OFF, STATE_FORWARD, STATE_STUCK, STATE_BACKWARD = 0.0, 1.0, 2.0, 3.0

#: default number of angular cells over one blade sector
DEFAULT_CELLS = 256


def pack_rock(rock, stick_band: float = 1e-3, lift_band: float = 1e-7) -> np.ndarray:
    """The law's packed parameter array from a config's ``Rock`` (or a dict of ROCK_PARAMS names).

    stick_band (rad/s): |Φ̇| at or below it counts as stuck in torsion (the torque is set-valued,
    :func:`torque_holds`); lift_band (m/s): |U̇| at or below it leaves the wear-flat force
    set-valued in [0, σ a l] (:func:`weight_holds`). Ranges are checked (one-line InputError)."""
    values = check_rock_params(rock.as_dict() if hasattr(rock, "as_dict") else dict(rock))
    for name, value in (("stick_band", stick_band), ("lift_band", lift_band)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{name} = {value!r}: must be a finite number > 0")
    return np.array([*values.values(), stick_band, lift_band], dtype=np.float64)


def new_profile(blades: int, cells: int = DEFAULT_CELLS, phi: float = 0.0, u: float = 0.0) -> np.ndarray:
    """A flat rock surface at depth ``u`` (m) under a bit at angle ``phi`` (rad): the bit just
    touches the rock (d = 0). ``cells`` angular cells over one blade sector (>= 2)."""
    if int(cells) != cells or cells < 2:
        raise InputError(f"cells = {cells!r}: must be an integer >= 2")
    if int(blades) != blades or blades < 1:
        raise InputError(f"blades = {blades!r}: must be an integer >= 1")
    profile = np.empty(N_HEADER + 2 * int(cells))
    profile[H_PHI], profile[H_U], profile[H_CELLS] = phi, u, cells
    profile[N_HEADER:] = u
    return profile


def steady_profile(blades: int, rop: float, omega: float, phi: float = 0.0, u: float = 0.0,
                   cells: int = DEFAULT_CELLS) -> np.ndarray:
    """The surface left by steady drilling at rate ``rop`` (m/s) and speed ``omega`` (rad/s > 0),
    the bit now at angle ``phi`` and position ``u``: each node holds U at the last time a blade
    passed it, and ``prev`` the pass before. The depth of cut is then d = 2π V/Ω."""
    if not (math.isfinite(omega) and omega > 0):
        raise InputError(f"omega = {omega!r}: must be a finite number > 0 rad/s")
    profile = new_profile(blades, cells, phi, u)
    sector = 2 * math.pi / blades
    h = sector / cells
    theta = np.arange(cells) * h
    lag = np.mod(np.mod(phi, sector) - theta, sector)  # angle since a blade last passed the node
    profile[N_HEADER:N_HEADER + cells] = u - rop * lag / omega
    profile[N_HEADER + cells:] = u - rop * (lag + sector) / omega
    return profile


@njit(cache=True)
def _seen_surface(phi, profile, blades):
    """(surface height the blade at angle phi meets, its slope ∂s/∂Φ) from the profile."""
    cells = int(profile[H_CELLS])
    sector = 2.0 * math.pi / blades
    h = sector / cells
    theta = phi - sector * math.floor(phi / sector)
    j = int(math.floor(theta / h))
    if j >= cells:  # round-off at the sector's end
        j = cells - 1
    w = theta / h - j
    node_behind = phi - w * h  # unwrapped angles of the cell's two nodes
    node_ahead = node_behind + h
    committed = profile[H_PHI]
    s = profile[N_HEADER:N_HEADER + cells]
    prev = profile[N_HEADER + cells:]
    k = j + 1 if j + 1 < cells else 0
    # a node the current blade passed in a committed step shows what the blade before it left
    s_behind = prev[j] if node_behind <= committed else s[j]
    s_ahead = prev[k] if node_ahead <= committed else s[k]
    return (1.0 - w) * s_behind + w * s_ahead, (s_ahead - s_behind) / h


@njit(cache=True)
def rock_forces(U, Phi, Udot, Phidot, profile, params, out):
    """Evaluate the regenerative law at a trial state; writes ``out`` (N_OUT), reads ``profile``.

    U (m), Phi (rad): the bit's absolute axial position and angle; Udot (m/s), Phidot (rad/s)
    their rates. Depth of cut per revolution d = n max(U − s(Φ), 0) (m), s the surface the blade
    meets. On the rock (d > 0):
      cutting, while the bit turns forward or is stuck: W_c = ζ ε a d, T_c = ½ ε a² d;
      wear flats: W_f = σ a l while the bit advances (U̇ > lift_band), 0 while it lifts off
      (U̇ < −lift_band), set-valued in [0, σ a l] in between (out[O_WEIGHT_MIN/MAX];
      W is reported with W_f full there); T_f = ½ μ γ a W_f;
      torsion: sliding forward (Φ̇ > stick_band) T = T_c + T_f; stuck (|Φ̇| ≤ stick_band) T
      anything in [−T_f, T_c + T_f] (out[O_TORQUE_BACKWARD], out[O_TORQUE_FORWARD];
      :func:`torque_holds`, T is reported as T_c + T_f); sliding backward the blades do not cut:
      W_c = T_c = 0 and T = −T_f.
    Off the rock (d = 0): every force vanishes (bit bounce).
    out: W, T (N, N m); ∂W/∂U, ∂W/∂Φ, ∂T/∂U, ∂T/∂Φ (N/m, N/rad, N, N m/rad) at fixed rates and
    fixed wear-flat state; d; W_c, T_c, W_f, T_f; the torque bounds while stuck; the weight
    bounds while the axial motion is set-valued; the state (STATE_*)."""
    n = params[P_BLADES]
    a = params[P_RADIUS]
    eps = params[P_EPSILON]
    zeta = params[P_ZETA]
    flat_full = params[P_SIGMA] * a * params[P_WEAR_FLAT]
    k_flat = 0.5 * params[P_MU] * params[P_GAMMA] * a
    for i in range(N_OUT):
        out[i] = 0.0
    s, slope = _seen_surface(Phi, profile, n)
    cut = U - s
    if cut <= 0.0:
        out[O_STATE] = STATE_OFF
        return
    d = n * cut
    out[O_DEPTH] = d
    if Udot > params[P_LIFT_BAND]:
        w_flat = flat_full
        w_min = flat_full
    elif Udot < -params[P_LIFT_BAND]:
        w_flat = 0.0
        w_min = 0.0
        flat_full = 0.0
    else:
        w_flat = flat_full
        w_min = 0.0
    t_flat = k_flat * w_flat
    if Phidot < -params[P_STICK_BAND]:
        out[O_STATE] = STATE_BACKWARD
        out[O_W] = w_flat
        out[O_T] = -t_flat
        out[O_W_FLAT], out[O_T_FLAT] = w_flat, t_flat
        out[O_TORQUE_FORWARD], out[O_TORQUE_BACKWARD] = -t_flat, -t_flat
        out[O_WEIGHT_MIN], out[O_WEIGHT_MAX] = w_min, flat_full
        return
    w_cut = zeta * eps * a * d
    t_cut = 0.5 * eps * a * a * d
    dw = zeta * eps * a * n  # ∂W_c/∂U; ∂d/∂Φ = −n ∂s/∂Φ
    dt = 0.5 * eps * a * a * n
    out[O_W] = w_cut + w_flat
    out[O_T] = t_cut + t_flat
    out[O_DW_DU] = dw
    out[O_DW_DPHI] = -dw * slope
    out[O_DT_DU] = dt
    out[O_DT_DPHI] = -dt * slope
    out[O_W_CUT], out[O_T_CUT], out[O_W_FLAT], out[O_T_FLAT] = w_cut, t_cut, w_flat, t_flat
    out[O_TORQUE_FORWARD] = t_cut + t_flat
    out[O_TORQUE_BACKWARD] = -t_flat
    out[O_WEIGHT_MIN] = w_cut + w_min
    out[O_WEIGHT_MAX] = w_cut + flat_full
    out[O_STATE] = STATE_FORWARD if Phidot > params[P_STICK_BAND] else STATE_STUCK


@njit(cache=True)
def torque_holds(out, hold_torque):
    """True while the bit stays stuck: rock_forces found it stuck (|Φ̇| within the stick band)
    and the rock can supply the torque that holds it, T_hold in [−T_f, T_c + T_f]."""
    return (out[O_STATE] == STATE_STUCK and out[O_TORQUE_BACKWARD] <= hold_torque
            <= out[O_TORQUE_FORWARD])


@njit(cache=True)
def stuck_torque(out, hold_torque):
    """The torque on a stuck bit: the hold torque clipped to [−T_f, T_c + T_f] (breakaway
    beyond it), as dsfem.laws.bit's Karnopp law does."""
    return min(max(hold_torque, out[O_TORQUE_BACKWARD]), out[O_TORQUE_FORWARD])


@njit(cache=True)
def weight_holds(out, hold_force):
    """True while the wear-flat contact is set-valued (|U̇| within the lift band, on the rock)
    and W in [W_c, W_c + σ a l] can hold the bit axially (W_hold between the bounds)."""
    return out[O_STATE] != STATE_OFF and out[O_WEIGHT_MIN] <= hold_force <= out[O_WEIGHT_MAX] \
        and out[O_WEIGHT_MIN] < out[O_WEIGHT_MAX]


@njit(cache=True)
def commit(U, Phi, profile, params):
    """Lower the surface where the blades passed from the committed state (profile header) to
    the accepted state (U, Phi) and make that the committed state. Call once per ACCEPTED step,
    with the step's end state (absolute U in m, Φ in rad) and the packed parameters.

    Each node whose angle the blades crossed going forward (committed Φ < node angle <= Phi)
    keeps its old value in ``prev`` and takes max(s, U at the crossing), U linear in Φ over the
    step: the surface never rises above the deepest position a blade reached there. Backward
    rotation cuts nothing. Cost: one update per node crossed; the profile never grows (a stuck
    bit crosses no node)."""
    cells = int(profile[H_CELLS])
    phi0 = profile[H_PHI]
    u0 = profile[H_U]
    if Phi > phi0:
        h = 2.0 * math.pi / (params[P_BLADES] * cells)
        first = math.floor(phi0 / h) + 1.0  # the first node angle (in units of h) above phi0
        last = math.floor(Phi / h)
        span = Phi - phi0
        k = first
        while k <= last:
            node = int(k - cells * math.floor(k / cells))
            u_cross = u0 + (k * h - phi0) / span * (U - u0)
            old = profile[N_HEADER + node]
            profile[N_HEADER + cells + node] = old
            if u_cross > old:
                profile[N_HEADER + node] = u_cross
            k += 1.0
    profile[H_PHI] = Phi
    profile[H_U] = U


def check_not_regenerative(config, what: str) -> None:
    """Refuse a [bit.rock] config in an analysis that does not take the regenerative bit (the
    transient with the bit law on), one-line InputError naming ``what``."""
    if getattr(getattr(config, "bit", None), "rock", None) is not None:
        raise InputError(f"{what}: the [bit.rock] regenerative law is not in this analysis "
                         "(dsfem simulate runs it, dsfem stability maps it, dsfem sweep and "
                         "recommend map its severity); use a [bit.friction] law here")
