"""The runtime's option tables and the checks that go with them, one home for each fact.

Read by the config schema (dsfem.model.config), the bit laws (dsfem.laws.bit), the control laws,
the analyses and the CLI's parser alike. This module imports only the standard library and
numpy (and dsfem.errors), so that building the CLI parser never loads numba or scipy.

- FRICTION_LAWS: each bit-rock friction law's name, kernel law id and parameters in kernel
  (packed array) order, with default, lower bound and unit; PARAMETER_BOUNDS and
  :func:`bound_violation` the rules between parameters (Karnopp: mu_kinetic <= mu_static).
- START_MODES: how a stick-slip simulation starts; :func:`check_start`.
- CONTROLLERS / ALL_CONTROLLERS: the top-drive controllers; TRANSIENT_CASES: the lateral
  excitations of the transient analysis.
- :func:`check_grid`: the WOB x RPM grid of stability maps and sweeps.
- :func:`check_times`: duration, metrics window and output step of a time integration.

The checks raise :class:`~dsfem.errors.RangeError`, a ValueError (an InputError) that names the field and the
allowed range, and carries them as attributes so that the CLI can word the same rule for its
``--option``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from dsfem.errors import InputError, RangeError  # noqa: F401  (RangeError: public here)

#: table speeds are bounded (rev/min, exclusive) so that Ω and Ω G never overflow
MAX_RPM = 1e5


# ----------------------------------------------------------------------------- friction laws


@dataclass(frozen=True)
class Param:
    """A friction-law parameter: default, lower bound (``lo_open``: > lo, else >= lo), unit."""

    name: str
    default: float
    lo: float = 0.0
    lo_open: bool = True
    unit: str = ""


@dataclass(frozen=True)
class FrictionLaw:
    name: str
    law_id: int                # the kernel's law id (dsfem.laws.bit.torque_on_bit)
    params: tuple[Param, ...]  # in the kernel's array order

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)


#: docs/theory/bit.md; the ids and orders are the kernels' (dsfem.laws.bit)
FRICTION_LAWS: dict[str, FrictionLaw] = {law.name: law for law in (
    FrictionLaw("paper", 0, (
        Param("mu_k", 0.04, unit="m"),
        Param("alpha1", 2.0, lo_open=False, unit="s/rad"),
        Param("alpha2", 1.0, lo_open=False, unit="s^2/rad^2"),
    )),
    FrictionLaw("karnopp", 1, (
        Param("mu_static", 0.06, unit="m"),
        Param("mu_kinetic", 0.04, unit="m"),
        Param("stribeck_speed", 1.0, unit="rad/s"),
        Param("stick_band", 1e-3, unit="rad/s"),
    )),
    FrictionLaw("detournay", 2, (
        Param("bit_radius", 0.108, unit="m"),
        Param("intrinsic_energy", 60e6, unit="Pa"),
        Param("friction_coefficient", 0.6),
        Param("contact_factor", 1.0),
        Param("bit_constant", 0.6),
        Param("rate_of_penetration", 0.01, unit="m/s"),
        Param("max_depth_of_cut", 0.005, unit="m"),
        Param("regularization_speed", 0.1, unit="rad/s"),
    )),
)}

#: law -> {parameter: the parameter it must not exceed}: the Stribeck curve must decay
PARAMETER_BOUNDS: dict[str, dict[str, str]] = {"karnopp": {"mu_kinetic": "mu_static"}}


def bound_violation(law: str, values: Mapping[str, float]) -> tuple[str, str] | None:
    """The first ``(parameter, upper bound parameter)`` of PARAMETER_BOUNDS that ``values``
    (every parameter of ``law``) violates, or None."""
    for name, upper in PARAMETER_BOUNDS.get(law, {}).items():
        if values[name] > values[upper]:
            return name, upper
    return None


# ----------------------------------------------------------------------------- choices

#: how a stick-slip simulation starts (dsfem.analysis.stickslip.simulate)
START_MODES: dict[str, str] = {
    "rest": "the paper's start, turning untwisted at the table speed",
    "steady": "steady drilling at W0",
    "standstill": "the string at rest in the hole, the top drive ramping its set speed over "
                  "top.ramp_time",
}

#: top-drive controllers (dsfem.laws.control, docs/theory/control.md); ALL_CONTROLLERS adds the
#: table
CONTROLLERS = ("stiff", "soft", "torque_feedback")
ALL_CONTROLLERS = ("constant_speed",) + CONTROLLERS

#: lateral excitations of the transient analysis (dsfem.analysis.transient, the paper's §4.1-4.2)
TRANSIENT_CASES = ("initial-displacement", "initial-velocity", "constant-force")


def _alternatives(choices) -> str:
    quoted = [repr(c) for c in choices]
    return " or ".join(quoted) if len(quoted) <= 2 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def check_start(start) -> str:
    if start not in START_MODES:
        raise RangeError(f"start = {start!r}: must be {_alternatives(START_MODES)}", "start", start)
    return start


# ----------------------------------------------------------------------------- grids


def check_grid(wob, rpm, unique: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """WOB (N, >= 0) and RPM (rev/min, > 0 and < MAX_RPM) of a stability map or a sweep: 1-D,
    non-empty, finite, and with ``unique`` free of repeats. Returns float arrays as given."""
    try:
        wob = np.asarray(wob, dtype=float)
        rpm = np.asarray(rpm, dtype=float)
    except (TypeError, ValueError):
        raise RangeError("wob, rpm: must be lists of numbers (N, rev/min)", "wob, rpm") from None
    wob, rpm = (np.atleast_1d(x) if x.ndim == 0 else x for x in (wob, rpm))
    for name, values, unit in (("wob", wob, "N"), ("rpm", rpm, "rev/min")):
        if values.ndim != 1 or values.size < 1:
            raise RangeError(f"{name}: must be one or more numbers ({unit})", name)
        if not np.all(np.isfinite(values)):
            raise RangeError(f"{name}: values must be finite numbers ({unit})", name, rule="finite")
    if np.any(wob < 0):
        raise RangeError("wob: values must be >= 0 N", "wob", rule="minimum", bound=0.0, unit="N")
    if np.any(rpm <= 0):
        raise RangeError("rpm: values must be > 0 rev/min", "rpm", rule="positive", unit="rev/min")
    if np.any(rpm >= MAX_RPM):
        raise RangeError(f"rpm: values must be < {MAX_RPM:g} rev/min", "rpm", rule="below",
                         bound=MAX_RPM, unit="rev/min")
    if unique:
        for name, values in (("wob", wob), ("rpm", rpm)):
            if np.unique(values).size != values.size:
                raise RangeError(f"{name}: values must not repeat", name, rule="unique")
    return wob, rpm


# ----------------------------------------------------------------------------- times


def _seconds(value, name: str) -> float:
    """A finite number of seconds > 0 (TypeError for a value that is not a number at all)."""
    number = (int, float, np.integer, np.floating)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, number):
        raise TypeError(f"{name}: expected a number of seconds, got {type(value).__name__}")
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise RangeError(f"{name} = {value}: must be a finite number of seconds > 0", name, value,
                         "positive", unit="s")
    return value


def check_times(duration: float | None = None, window: float | None = None,
                dt_out: float | None = None, *, window_within_duration: bool = False,
                names: tuple[str, str, str] = ("duration", "window_s", "dt_out"),
                ) -> tuple[float | None, float | None, float | None]:
    """The times of a time integration, each a finite number of seconds > 0 when given: the
    simulated ``duration``, the metrics ``window`` over its end and the output step ``dt_out``;
    the duration holds at least one output step, and with ``window_within_duration`` the window
    does not exceed the duration. ``names`` are the three fields' names in the messages.
    Returns the three as floats (None where not given)."""
    d_name, w_name, s_name = names
    duration = None if duration is None else _seconds(duration, d_name)
    window = None if window is None else _seconds(window, w_name)
    dt_out = None if dt_out is None else _seconds(dt_out, s_name)
    if duration is not None and dt_out is not None and dt_out > duration:
        raise RangeError(f"{d_name} = {duration:g}: must be at least {s_name} = {dt_out:g} s (the "
                         "output step)", d_name, duration, "at least", dt_out, s_name, "s")
    if window_within_duration and duration is not None and window is not None and window > duration:
        raise RangeError(f"{w_name} = {window:g}: must not exceed {d_name} = {duration:g} s",
                         w_name, window, "at most", duration, d_name, "s")
    return duration, window, dt_out


# ----------------------------------------------------------------------------- regenerative bit
# The regenerative (RGD) bit law's parameters and the feed choices ([bit.rock], [bit] axial and
# rop_m_per_h, [top] feed); kept apart from the friction laws above (docs/theory/regenerative_bit.md).


@dataclass(frozen=True)
class RockParam:
    """A [bit.rock] parameter: kind ("int" or "num"), default, lower bound (``lo_open``: > lo,
    else >= lo), unit and meaning."""

    name: str
    kind: str
    default: float
    lo: float
    lo_open: bool
    unit: str
    meaning: str


#: [bit.rock] with law = "rgd", in the packed array order of dsfem.laws.rock (Richard, Germay &
#: Detournay 2007); defaults: the PDC bit of examples/rgd_pdc.toml
ROCK_PARAMS: tuple[RockParam, ...] = (
    RockParam("blades", "int", 4, 1, False, "", "number of blades n"),
    RockParam("radius", "num", 0.108, 0.0, True, "m", "bit radius a"),
    RockParam("intrinsic_specific_energy", "num", 60e6, 0.0, True, "Pa", "ε"),
    RockParam("cutting_ratio", "num", 0.6, 0.0, True, "", "ζ = W_c / (ε a d)"),
    RockParam("contact_strength", "num", 60e6, 0.0, False, "Pa", "σ"),
    RockParam("wear_flat_length", "num", 1e-3, 0.0, False, "m", "l, total over the blades"),
    RockParam("friction", "num", 0.6, 0.0, False, "", "μ of the wear flats"),
    RockParam("geometry", "num", 1.0, 0.0, True, "", "γ, bit geometry factor"),
)
ROCK_LAWS = ("rgd",)
#: how the axially free string is fed at the top: the top lowered at rop_m_per_h, or held by a
#: constant hook load (the one that gives bit.wob at steady drilling)
FEEDS = ("rate", "weight")


def check_rock_params(values: Mapping[str, float], path: str = "bit.rock") -> dict[str, float]:
    """Every ROCK_PARAMS entry of ``values`` (missing ones: the default) checked against its lower
    bound; returns {name: value} in ROCK_PARAMS order. Raises RangeError naming ``path.name`` and
    the range, in one line; unknown names are an error too."""
    names = [p.name for p in ROCK_PARAMS]
    for key in values:
        if key not in names:
            raise RangeError(f"{path}.{key}: unknown key (allowed: law, {', '.join(sorted(names))})",
                             f"{path}.{key}")
    out = {}
    for p in ROCK_PARAMS:
        value = values.get(p.name, p.default)
        field = f"{path}.{p.name}"
        bound = f"{'>' if p.lo_open else '>='} {p.lo:g}"
        number = (int, float, np.integer, np.floating)
        is_int = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
        if p.kind == "int":
            ok = is_int and value >= p.lo
            what = f"an integer {bound}"
        else:
            ok = (isinstance(value, number) and not isinstance(value, (bool, np.bool_))
                  and math.isfinite(value) and (value > p.lo if p.lo_open else value >= p.lo))
            what = f"a finite number {bound}{' ' + p.unit if p.unit else ''}"
        if not ok:
            raise RangeError(f"{field} = {value!r}: must be {what}", field, value,
                             "positive" if p.lo_open else "minimum", p.lo, unit=p.unit)
        out[p.name] = int(value) if p.kind == "int" else float(value)
    return out
