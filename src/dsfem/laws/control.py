"""Top drive and its speed controllers (docs/theory/control.md).

With ``[top] model = "drive"`` the top of the string is not held at constant speed: a top drive
of inertia J_td (added to the mass at the top's torsional DOF) is turned by a motor torque

    J_td ω̇_td = T_motor − T_string,   T_motor = sat(kp ε + ki ∫ε dt),   ε = ω_cmd − ω_td

limited to ± ``torque_limit``. The controllers differ in their gains and set point:

=================  ==========================================  ===================================
controller         gains (tuned when not given)                set point ω_cmd
=================  ==========================================  ===================================
stiff              kp = 20 ζ, ki = kp ω_s                      ω_ref
soft               kp = ζ, ki = ω_s² J_td                      ω_ref
torque_feedback    kp = 20 ζ, ki = kp ω_s (a stiff speed loop) ω_ref − (T_s − T_lp)/ζ
=================  ==========================================  ===================================

ζ = J_pipe √(G ρ) is the characteristic torsional impedance of the top section (the drill pipe):
a top whose speed yields by T/ζ to an arriving torque wave absorbs it instead of reflecting it.
ω_s is the stick-slip frequency, taken as the first torsional natural frequency of the string
with its top held (the paper's boundary condition, 0.271 Hz for the paper's string).

Choices the references leave open, stated here and reported with the tuned gains:
- "stiff" is kp = 20 ζ: the top reflects torsional waves almost fully (reflection coefficient
  (ζ − kp)/(ζ + kp) = −0.90), like the paper's constant-speed table; ki puts the PI's corner at ω_s.
- torque feedback uses the string torque measured at the top, high-passed with a first-order
  filter of time constant τ = 5/ω_s (corner a fifth of the stick-slip frequency): without it the
  steady drilling torque alone (about 4.5 kN m here against ζ ≈ 430 N m s/rad) would pull the
  set point down by 10 rad/s.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import scipy.linalg as sla

from dsfem.errors import InputError
from dsfem.model.subsystems import torsional_subsystem

from dsfem.model.options import CONTROLLERS  # noqa: F401  (the controllers' names; importable from here)

STIFF_FACTOR = 20.0  # kp = STIFF_FACTOR ζ for the stiff speed loops
FILTER_PERIODS = 5.0  # torque-feedback high-pass time constant τ = FILTER_PERIODS / ω_s


@dataclass(frozen=True)
class ControllerGains:
    """The gains a top-drive run uses, with what they were derived from."""

    type: str
    kp: float  # N m s/rad
    ki: float  # N m/rad
    feedback_gain: float  # rad/s per N m: 1/ζ for torque feedback, 0 otherwise
    filter_time_s: float  # τ of the torque-feedback high-pass (0: none)
    impedance: float  # ζ = J_pipe √(G ρ) of the top section, N m s/rad
    stick_slip_frequency: float  # ω_s, rad/s
    inertia: float  # J_td, kg m^2
    torque_limit: float  # N m (inf: none)
    kp_tuned: bool
    ki_tuned: bool

    def to_dict(self) -> dict:
        d = asdict(self)
        d["torque_limit"] = None if math.isinf(self.torque_limit) else self.torque_limit
        d["stick_slip_frequency_hz"] = self.stick_slip_frequency / (2 * math.pi)
        return d

    def describe(self) -> str:
        tuned = lambda flag: " (tuned)" if flag else " (given)"  # noqa: E731
        text = (f"{self.type}: kp = {self.kp:.4g} N m s/rad{tuned(self.kp_tuned)}, "
                f"ki = {self.ki:.4g} N m/rad{tuned(self.ki_tuned)}")
        if self.feedback_gain > 0:
            text += f", torque feedback 1/ζ = {self.feedback_gain:.4g} rad/(N m s), τ = {self.filter_time_s:.3g} s"
        return text + f"; ζ = {self.impedance:.4g} N m s/rad, ω_s = {self.stick_slip_frequency:.4g} rad/s"


def pipe_impedance(model) -> float:
    """ζ = J √(G ρ) of the top section (N m s/rad): its characteristic torsional impedance."""
    s = model.config.sections[0]
    return s.polar_moment * math.sqrt(s.material.shear_modulus * s.material.density)


def first_torsional_frequency(model) -> float:
    """ω_s (rad/s): the lowest torsional natural frequency with the top held, no top drive."""
    M, K, _, _, top = torsional_subsystem(model)
    if top >= 0:  # drop the top DOF (it carries J_td): what is left is the string, top held
        keep = np.arange(M.shape[0]) != top
        M, K = M[np.ix_(keep, keep)], K[np.ix_(keep, keep)]
    w2 = sla.eigh(K, M, eigvals_only=True, subset_by_index=[0, 0])
    if not (np.isfinite(w2[0]) and w2[0] > 0):  # tune() divides by it
        raise InputError("the lowest torsional eigenvalue with the top held is "
                         f"ω² = {w2[0]:.3g}: the torsional model is numerically singular "
                         "(check the sections' lengths and elements); no controller can be tuned")
    return float(np.sqrt(w2[0]))


def tune(model) -> ControllerGains:
    """Gains for the config's top-drive controller; given kp/ki are kept, missing ones tuned."""
    top = model.config.top
    if top.model != "drive":
        raise InputError('top.model: the controller exists only with top.model = "drive"')
    ctrl = top.controller
    zeta = pipe_impedance(model)
    ws = first_torsional_frequency(model)
    if ctrl.type == "soft":
        kp0, ki0 = zeta, ws**2 * top.inertia
    else:
        kp0 = STIFF_FACTOR * zeta
        ki0 = kp0 * ws
    kp = kp0 if ctrl.kp is None else ctrl.kp
    ki = ki0 if ctrl.ki is None else ctrl.ki
    fb = 1.0 / zeta if ctrl.type == "torque_feedback" else 0.0
    tau = FILTER_PERIODS / ws if ctrl.type == "torque_feedback" else 0.0
    return ControllerGains(type=ctrl.type, kp=float(kp), ki=float(ki), feedback_gain=fb,
                           filter_time_s=tau, impedance=zeta, stick_slip_frequency=ws,
                           inertia=float(top.inertia), torque_limit=float(top.torque_limit),
                           kp_tuned=ctrl.kp is None, ki_tuned=ctrl.ki is None)


#: default top-drive inertia (kg m^2) when a sweep or recommendation asks for a controller on a
#: config that has a constant-speed table: a typical top drive (motor and gearbox at the quill)
DEFAULT_INERTIA = 500.0


def with_controller(config, controller: str):
    """The config turned by `controller`: "constant_speed" (the paper's table) or one of
    CONTROLLERS with tuned gains. A constant-speed config gets a top drive of DEFAULT_INERTIA.
    Gains given in the config are kept only when its controller type is the same."""
    if controller == "constant_speed":
        return config.with_top(model="constant_speed", controller=None, inertia=None)
    if controller not in CONTROLLERS:
        raise InputError(f"controller = {controller!r}: must be one of constant_speed, "
                         + ", ".join(CONTROLLERS))
    top = config.top
    inertia = top.inertia if top.inertia is not None else DEFAULT_INERTIA
    same = top.controller is not None and top.controller.type == controller
    ctrl = {"type": controller}
    if same:
        ctrl.update({k: v for k, v in (("kp", top.controller.kp), ("ki", top.controller.ki))
                     if v is not None})
    return config.with_top(model="drive", inertia=inertia, controller=ctrl)
