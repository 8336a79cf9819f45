"""Bit-rock interaction: weight on bit and torque-on-bit laws (docs/theory/bit.md).

The laws are evaluated inside the numba-compiled time integrator, so each one is selected by an
integer id and reads its constants from a float64 array whose layout is fixed per law; the
table of laws (name, id, parameters in array order with defaults, bounds and units) is
dsfem.model.options.FRICTION_LAWS. Build the pair with :func:`pack_law`; it fills defaults and
validates ranges. Units are SI: speeds in rad/s, torques in N m, forces in N, lengths in m,
energies in Pa (J/m^3).

Sign convention: ``omega`` is the absolute bit speed (table speed plus torsional rate of the
bit), positive in the drilling direction; a positive TOB opposes a positive ``omega``.
"""

import math

import numpy as np
from numba import njit

from dsfem.errors import InputError
from dsfem.model.options import FRICTION_LAWS, bound_violation

LAW_PAPER = FRICTION_LAWS["paper"].law_id
LAW_KARNOPP = FRICTION_LAWS["karnopp"].law_id
LAW_DETOURNAY = FRICTION_LAWS["detournay"].law_id
_LAW_NAMES = {law.law_id: name for name, law in FRICTION_LAWS.items()}


def _law(law):
    """The FRICTION_LAWS entry of ``law`` (name or id)."""
    name = _LAW_NAMES.get(law, law) if isinstance(law, (int, np.integer)) else str(law).strip().lower()
    if name not in FRICTION_LAWS:
        raise InputError(f"unknown bit law {law!r}; allowed: {', '.join(FRICTION_LAWS)}")
    return FRICTION_LAWS[name]


def param_names(law):
    """Parameter names of ``law`` (name or id) in array order."""
    return _law(law).names


def pack_law(law: str, params: dict | None = None) -> tuple[int, np.ndarray]:
    """Return ``(law_id, params_array)`` for the integrator; missing names take the defaults.

    Raises ValueError for an unknown law or parameter name, a non-finite value, a value out of
    its range (dsfem.model.options.FRICTION_LAWS: all must be > 0, except the paper's alpha1,
    alpha2 >= 0), and for Karnopp a kinetic coefficient above the static one (the Stribeck
    curve must decay: options.PARAMETER_BOUNDS).
    """
    spec = _law(str(law))
    name = spec.name
    given = dict(params or {})
    allowed = list(spec.names)
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise InputError(f"unknown parameter(s) {unknown} for bit law {name!r}; allowed: {allowed}")
    values = {}
    for p in spec.params:
        value = float(given.get(p.name, p.default))
        bound = f"> {p.lo:g}" if p.lo_open else f">= {p.lo:g}"
        if not math.isfinite(value) or value < p.lo or (value == p.lo and p.lo_open):
            raise InputError(f"bit law {name!r}: {p.name} = {value!r} out of range; must be finite and {bound}")
        values[p.name] = value
    broken = bound_violation(name, values)
    if broken is not None:
        low, high = broken
        raise InputError(f"bit law {name!r}: {low} = {values[low]!r} out of range; must be in "
                         f"(0, {high} = {values[high]!r}]")
    return spec.law_id, np.array(list(values.values()), dtype=np.float64)


def describe_law(law_id, params) -> dict:
    """Names and values of a packed law, e.g. ``{"law": "paper", "law_id": 0, "params": {...}}``."""
    law_id = int(law_id)
    if law_id not in _LAW_NAMES:
        raise InputError(f"unknown bit law id {law_id}; allowed: {sorted(_LAW_NAMES)}")
    names = param_names(law_id)
    values = np.asarray(params, dtype=np.float64).ravel()
    if values.size != len(names):
        raise InputError(f"params: bit law {_LAW_NAMES[law_id]!r} expects {len(names)} values {names}, got {values.size}")
    return {"law": _LAW_NAMES[law_id], "law_id": law_id,
            "params": {n: float(v) for n, v in zip(names, values)}}


@njit(cache=True)
def weight_on_bit(w0, kf, x0, phi_bit_abs):
    """WOB = W0 + kf*x0*sin(phi_b), phi_b the absolute bit angle in rad (docs/theory/bit.md)."""
    return w0 + kf * x0 * math.sin(phi_bit_abs)


@njit(cache=True)
def _paper(params, wob, omega):
    """(TOB, dTOB/dω, dTOB/dWOB); TOB = mu_k*WOB*f(omega), f = tanh(omega) +
    alpha1*omega/(1 + alpha2*omega^2). Each law's private function returns this triple."""
    mu_k, alpha1, alpha2 = params[0], params[1], params[2]
    th = math.tanh(omega)
    den = 1.0 + alpha2 * omega * omega
    f = th + alpha1 * omega / den
    df = (1.0 - th * th) + alpha1 * (1.0 - alpha2 * omega * omega) / (den * den)
    return mu_k * wob * f, mu_k * wob * df, mu_k * f


#: positions of the Karnopp law's parameters in its packed array (the order of FRICTION_LAWS)
KARNOPP_MU_S, KARNOPP_MU_C, KARNOPP_STRIBECK, KARNOPP_BAND = (
    FRICTION_LAWS["karnopp"].names.index(n)
    for n in ("mu_static", "mu_kinetic", "stribeck_speed", "stick_band"))


@njit(cache=True)
def karnopp_holds(params, wob, omega, hold_torque):
    """True while the Karnopp bit is stuck (|ω| inside the stick band) and static friction can
    supply the torque that holds it (|hold| ≤ μs·WOB)."""
    return (abs(omega) <= params[KARNOPP_BAND]
            and abs(hold_torque) <= params[KARNOPP_MU_S] * max(wob, 0.0))


@njit(cache=True)
def karnopp_sliding(params, wob, sgn, omega):
    """(TOB, dTOB/dω, dTOB/dWOB) of the Karnopp law's Stribeck branch of direction sgn (±1):
    TOB = max(WOB, 0)·sgn·(mu_kinetic + (mu_static − mu_kinetic)·exp(−sgn·ω/stribeck_speed)).
    For sgn = sign(ω) outside the stick band this is the sliding law; the exponential integrator
    (dsfem.dynamics.schemes.exponential) also evaluates it past the band, one smooth branch for its Newton."""
    mu_s, mu_c, v_s = params[KARNOPP_MU_S], params[KARNOPP_MU_C], params[KARNOPP_STRIBECK]
    contact = max(wob, 0.0)  # a lifted bit (WOB < 0) carries no friction
    decay = math.exp(-(sgn * omega) / v_s)
    mu = mu_c + (mu_s - mu_c) * decay
    return contact * sgn * mu, -contact * (mu_s - mu_c) * decay / v_s, sgn * mu if wob > 0.0 else 0.0


@njit(cache=True)
def _karnopp(params, wob, omega, hold_torque):
    if abs(omega) <= params[KARNOPP_BAND]:  # stuck: friction supplies whatever holds the bit, up to breakaway
        if karnopp_holds(params, wob, omega, hold_torque):
            return hold_torque, 0.0
        return math.copysign(params[KARNOPP_MU_S] * max(wob, 0.0), hold_torque), 0.0
    tob, slope, _ = karnopp_sliding(params, wob, 1.0 if omega > 0.0 else -1.0, omega)
    return tob, slope


@njit(cache=True)
def _detournay(params, wob, omega):
    a, eps, mu, gamma, zeta = params[0], params[1], params[2], params[3], params[4]
    rop, d_max, v_reg = params[5], params[6], params[7]
    speed = abs(omega)
    # depth of cut per revolution d = 2*pi*V/|omega|, capped at d_max (also at omega = 0)
    if speed > 0.0 and 2.0 * math.pi * rop < d_max * speed:
        d = 2.0 * math.pi * rop / speed
        dd = -d / omega  # d(2 pi V/|omega|)/d omega = -2 pi V sign(omega)/omega^2
    else:
        d, dd = d_max, 0.0
    t_cut = 0.5 * a * a * eps * d
    w_cut = a * zeta * eps * d
    w_fric = wob - w_cut
    dw_fric = -a * zeta * eps * dd
    if w_fric <= 0.0:
        w_fric, dw_fric = 0.0, 0.0
    k_fric = 0.5 * a * mu * gamma
    mag = t_cut + k_fric * w_fric
    dmag = 0.5 * a * a * eps * dd + k_fric * dw_fric
    s = math.tanh(omega / v_reg)
    return mag * s, dmag * s + mag * (1.0 - s * s) / v_reg, (k_fric * s if w_fric > 0.0 else 0.0)


@njit(cache=True)
def torque_on_bit(law, params, wob, omega, hold_torque):
    """Torque on bit (N m) and its partial derivative d TOB / d omega.

    law, params : from :func:`pack_law`. wob : weight on bit, N. omega : absolute bit speed,
    rad/s. hold_torque : the TOB (same sign convention) that would keep the bit's angular
    acceleration zero; only the Karnopp law uses it.

    paper (Khulief et al. 2007):
        TOB = mu_k*WOB*f(omega),  f = tanh(omega) + alpha1*omega/(1 + alpha2*omega^2),
        dTOB/domega = mu_k*WOB*(sech^2(omega) + alpha1*(1 - alpha2*omega^2)/(1 + alpha2*omega^2)^2).
    karnopp with Stribeck decay (WOB < 0 is taken as 0, no contact):
        |omega| > stick_band: TOB = WOB*sign(omega)*(mu_kinetic + (mu_static - mu_kinetic)*exp(-|omega|/stribeck_speed)),
            slope -WOB*(mu_static - mu_kinetic)/stribeck_speed*exp(-|omega|/stribeck_speed);
        |omega| <= stick_band (stuck): TOB = hold_torque if |hold_torque| <= mu_static*WOB, else
            mu_static*WOB*sign(hold_torque) (breakaway); slope 0.
    detournay (Detournay & Defourny 1992; Richard, Germay & Detournay 2007), a = bit_radius,
    eps = intrinsic_energy, mu = friction_coefficient, gamma = contact_factor, zeta = bit_constant,
    V = rate_of_penetration:
        d  = min(2*pi*V/|omega|, max_depth_of_cut)      depth of cut per revolution
        Tc = a^2*eps*d/2,   Wc = a*zeta*eps*d            cutting torque and weight
        Wf = max(WOB - Wc, 0),   Tf = a*mu*gamma*Wf/2    frictional weight and torque
        TOB = (Tc + Tf)*tanh(omega/regularization_speed)
        slope analytic, piecewise: dd/domega = -2*pi*V*sign(omega)/omega^2 where d is not capped,
        0 where it is; dWf/domega = 0 where Wf is clipped.
    """
    if law == LAW_PAPER:
        tob, slope, _ = _paper(params, wob, omega)
        return tob, slope
    if law == LAW_KARNOPP:
        return _karnopp(params, wob, omega, hold_torque)
    if law == LAW_DETOURNAY:
        tob, slope, _ = _detournay(params, wob, omega)
        return tob, slope
    raise ValueError("torque_on_bit: unknown bit law id")


@njit(cache=True)
def friction_slope(law, params, wob, omega):
    """d TOB / d omega in steady sliding at bit speed omega (the bit damping of
    docs/theory/control.md).

    For the paper law this is mu_k*W0*f'(omega), negative where f falls (velocity weakening).
    The Karnopp law returns 0 inside its stick band.
    """
    return torque_on_bit(law, params, wob, omega, 0.0)[1]


@njit(cache=True)
def torque_on_bit_wob_slope(law, params, wob, omega):
    """d TOB / d WOB at fixed bit speed omega, in sliding (the Karnopp law outside its stick
    band; inside it the torque is the hold torque, which does not depend on WOB this way).

    paper: mu_k*f(omega) (TOB is linear in WOB); karnopp: sign(omega)*(mu_kinetic +
    (mu_static - mu_kinetic)*exp(-|omega|/stribeck_speed)) for WOB > 0, else 0; detournay:
    a*mu*gamma/2*tanh(omega/regularization_speed) while the frictional weight WOB - Wc is
    positive, else 0. The exponential integrator of the reduced model (dsfem.dynamics.schemes.exponential)
    uses it in its Newton iteration on (WOB, TOB).
    """
    if law == LAW_PAPER:
        return _paper(params, wob, omega)[2]
    if law == LAW_KARNOPP:
        if abs(omega) <= params[KARNOPP_BAND]:
            return 0.0
        return karnopp_sliding(params, wob, 1.0 if omega > 0.0 else -1.0, omega)[2]
    if law == LAW_DETOURNAY:
        return _detournay(params, wob, omega)[2]
    raise ValueError("torque_on_bit_wob_slope: unknown bit law id")
