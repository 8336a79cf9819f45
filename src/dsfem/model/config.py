"""Run configuration: a TOML file parsed and validated into frozen dataclasses.

Units are SI throughout; the one exception is ``top.rpm`` (rev/min), exposed in rad/s as
``Top.omega``. The schema lives in the ``_F`` tables below: each field states its kind,
default, allowed range and unit, and one checker turns a violation into a one-line
``ConfigError`` naming the field path, the allowed range and the offending value.
Validation finishes before any object is returned. Physics behind the keys:
docs/theory/equations.md, bit.md and control.md. This module imports only the standard library and
numpy.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dsfem.errors import ConfigError, InputError  # noqa: F401  (raised here; importable from here)
from dsfem.model.options import (CONTROLLERS, FEEDS, FRICTION_LAWS, MAX_RPM, ROCK_LAWS, ROCK_PARAMS,
                                 RangeError, bound_violation, check_rock_params)
from dsfem.model.units import SIValue, si_config
from dsfem.model.well import HoleInterval, check_stations, interval_index, read_survey_csv

__all__ = [
    "InputError",
    "ConfigError", "Material", "Environment", "Section", "Controller", "Top", "Friction",
    "Bit", "Damping", "Config", "load_config", "config_from_dict",
    "Contact", "Wellbore", "Stabilizer", "Rock", "HoleInterval",
]


# ----------------------------------------------------------------------------- dataclasses


@dataclass(frozen=True)
class Material:
    density: float          # kg/m^3
    youngs_modulus: float   # Pa
    shear_modulus: float    # Pa


@dataclass(frozen=True)
class Environment:
    gravity: float          # m/s^2, 0 switches gravity (and the prestress it causes) off
    mud_density: float      # kg/m^3, buoyancy 1 - mud_density/density (docs/theory/energies.md)


@dataclass(frozen=True)
class Section:
    name: str
    length: float           # m
    outer_diameter: float   # m
    inner_diameter: float   # m
    elements: int
    material: Material      # resolved: the section's own table merged over [material]
    hole_diameter: float | None = None  # m; None: no borehole wall along this section
    imbalance: float = 0.0  # kg m, mass eccentricity turning with the string (dynamics)
    tool_joint_diameter: float | None = None  # m; None: the pipe body touches the wall

    @property
    def area(self) -> float:
        """Cross-section area A = pi/4 (OD^2 - ID^2), m^2."""
        return math.pi / 4 * (self.outer_diameter**2 - self.inner_diameter**2)

    @property
    def second_moment(self) -> float:
        """Diametral second moment of area I = pi/64 (OD^4 - ID^4), m^4."""
        return math.pi / 64 * (self.outer_diameter**4 - self.inner_diameter**4)

    @property
    def polar_moment(self) -> float:
        """Polar moment J = 2 I, m^4."""
        return 2 * self.second_moment


@dataclass(frozen=True)
class Controller:
    type: str               # "stiff" | "soft" | "torque_feedback" (docs/theory/control.md)
    kp: float | None        # N m s/rad; None: tuned by the runtime
    ki: float | None        # N m/rad; None: tuned by the runtime


@dataclass(frozen=True)
class Top:
    lateral: str            # "clamped" | "pinned" | "free"
    rpm: float              # rev/min, table / set-point speed
    model: str              # "constant_speed" | "drive"
    inertia: float | None   # kg m^2, top-drive inertia (required for "drive")
    torque_limit: float     # N m, motor torque saturation (inf: none)
    controller: Controller | None  # set exactly when model == "drive"
    feed: str | None = None  # "rate" | "weight" with [bit.rock] and bit.axial = "free", else None
    ramp_time: float = 5.0  # s, how long a start from standstill ramps the set speed from 0 to rpm

    @property
    def omega(self) -> float:
        """Table speed in rad/s (rpm * 2 pi / 60)."""
        return self.rpm * 2 * math.pi / 60


@dataclass(frozen=True)
class Friction:
    law: str                # "paper" | "karnopp" | "detournay"
    params: tuple[tuple[str, float], ...]  # every parameter of the law, in schema order

    def param(self, name: str) -> float:
        for key, value in self.params:
            if key == name:
                return value
        raise KeyError(f"friction law {self.law!r} has no parameter {name!r}")

    def as_dict(self) -> dict[str, float]:
        """The parameters (without ``law``) as a dict, e.g. for ``**kwargs``."""
        return dict(self.params)


@dataclass(frozen=True)
class Rock:
    """[bit.rock]: the regenerative bit law (Richard, Germay & Detournay 2007;
    docs/theory/regenerative_bit.md). Units SI; the schema is dsfem.model.options.ROCK_PARAMS."""

    law: str                         # "rgd"
    blades: int                      # n
    radius: float                    # a, m
    intrinsic_specific_energy: float  # ε, Pa
    cutting_ratio: float             # ζ
    contact_strength: float          # σ, Pa
    wear_flat_length: float          # l, m
    friction: float                  # μ
    geometry: float                  # γ

    def as_dict(self) -> dict[str, float]:
        """The parameters (without ``law``) in ROCK_PARAMS order."""
        return {p.name: getattr(self, p.name) for p in ROCK_PARAMS}

    @property
    def wear_flat_weight(self) -> float:
        """W_f = σ a l (N), the wear-flat contact force when fully mobilised."""
        return self.contact_strength * self.radius * self.wear_flat_length

    @property
    def wear_flat_torque(self) -> float:
        """T_f = ½ μ γ a W_f (N m)."""
        return 0.5 * self.friction * self.geometry * self.radius * self.wear_flat_weight


@dataclass(frozen=True)
class Bit:
    lateral: str            # "clamped" | "pinned" | "free"
    axial: str              # "free" | "fixed"
    wob: float              # W0, N
    formation_stiffness: float  # kf, N/m
    depth_of_cut: float     # x0, m
    friction: Friction      # the velocity-weakening law; unused (the default) when rock is set
    rock: Rock | None = None  # [bit.rock]: the regenerative bit law instead of [bit.friction]
    rop_m_per_h: float | None = None  # m/h, prescribed rate of penetration (see _regenerative)
    # false: the bit hangs free off bottom (no bit force or torque; the bit-law keys stay unused)
    on_bottom: bool = True

    @property
    def applied_wob(self) -> float:
        """The static weight on bit the model applies (N): wob on bottom, 0 off bottom."""
        return self.wob if self.on_bottom else 0.0

    @property
    def rop(self) -> float | None:
        """The prescribed rate of penetration in m/s (rop_m_per_h / 3600), or None."""
        return None if self.rop_m_per_h is None else self.rop_m_per_h / 3600.0


@dataclass(frozen=True)
class Damping:
    rayleigh_alpha: float   # 1/s (mass-proportional)
    rayleigh_beta: float    # s (stiffness-proportional)
    modal_ratio: float      # dimensionless, < 1
    mud_axial: float        # N s/m^2
    mud_lateral: float      # N s/m^2
    mud_torsional: float    # N m s/rad per m

    @property
    def any(self) -> bool:
        """True if any coefficient is nonzero (the paper case is undamped)."""
        return any(getattr(self, f.name) != 0 for f in dataclasses.fields(self))


@dataclass(frozen=True)
class Contact:
    """Node-to-wall contact law (docs/theory/borehole.md; derive/contact.py)."""

    stiffness: float        # N/m per contact node (penalty)
    damping: float          # N s/m, radial, only while in contact
    friction: float         # wall Coulomb coefficient μ (the kinetic one where an interval gives both)
    regularisation_speed: float  # m/s, sliding speed over which friction reaches μ N (tanh)
    static_speed: float = 0.1    # m/s, sliding speed below which the static coefficient holds


@dataclass(frozen=True)
class Wellbore:
    inclination_deg: float = 0.0  # straight hole, 0 = vertical
    # the defaults of the one schema, _CONTACT (defined below: read when a Wellbore is made)
    contact: Contact = dataclasses.field(
        default_factory=lambda: Contact(**{k: f.default for k, f in _CONTACT.items()}))
    # a real well (docs/guide/wells.md): survey stations (md m, inclination deg, azimuth deg)
    # and the hole by depth; () = the straight hole of inclination_deg
    stations: tuple[tuple[float, float, float], ...] = ()
    intervals: tuple[HoleInterval, ...] = ()

    @property
    def has_survey(self) -> bool:
        return bool(self.stations)

    @property
    def inclination(self) -> float:
        """Inclination α in rad."""
        return math.radians(self.inclination_deg)

    @property
    def axial_gravity_share(self) -> float:
        """cos α: the share of gravity along the hole axis (exactly 1.0 when vertical)."""
        return 1.0 if self.inclination_deg == 0.0 else math.cos(self.inclination)

    @property
    def lateral_gravity_share(self) -> float:
        """sin α: the share of gravity across the hole, towards the low side."""
        return 0.0 if self.inclination_deg == 0.0 else math.sin(self.inclination)


@dataclass(frozen=True)
class Stabilizer:
    distance_from_bit: float  # m
    diameter: float           # m, blade diameter


@dataclass(frozen=True)
class Output:
    """[output]: what the dynamics report beyond the bit. ``nodes``: paper node numbers
    (1 = top, n_elements + 1 = bit) whose orbit, whirl and wall contact are summarised; None =
    the default (the stabilizers and the lowest laterally free node of the string)."""

    nodes: tuple[int, ...] | None = None


#: [dynamics] lateral: how the dynamics treat the lateral DOFs (docs/guide/well_dynamics.md)
LATERAL_MODES = {
    "full": "every lateral DOF free, contact at the nodes (the borehole model)",
    "held": "the lateral DOFs held at the string's static state in the hole; the wall's static "
            "and kinetic friction acts on the axial and torsional DOFs with that state's normal "
            "forces",
    "none": "the lateral DOFs held at zero (a vertical string; as --no-lateral)",
}


@dataclass(frozen=True)
class DynamicsSettings:
    """[dynamics]: the lateral fidelity and the held model's wall friction law
    (docs/theory/well_dynamics.md)."""

    lateral: str = "full"
    #: m/s: sliding speed over which the wall's friction coefficient falls from the static
    #: to the kinetic one, μ(v) = μk + (μs − μk) exp(−(v/v_s)²)
    wall_stribeck_speed: float = 0.01
    #: m/s: the stick's regularisation, F = μ(v) N v/√(v² + v_reg²)
    wall_regularisation_speed: float = 1e-4
    #: m/s: the string's axial speed along the hole imposed on top of its vibration (tripping in
    #: or the rate of penetration: positive down), which the wall's axial friction opposes
    trip_speed: float = 0.0


#: the [dynamics] lateral values, in the order the docs list them
LATERAL_MODELS = tuple(LATERAL_MODES)
DynamicsConfig = DynamicsSettings  # the name the held model's code uses


@dataclass(frozen=True)
class Config:
    title: str
    material: Material | None   # the [material] table; None if every section has its own
    environment: Environment
    sections: tuple[Section, ...]  # rotary table first, bit last
    top: Top
    bit: Bit
    damping: Damping
    # default: vertical hole, no wall unless a section has one
    wellbore: Wellbore = dataclasses.field(default_factory=Wellbore)
    stabilizers: tuple[Stabilizer, ...] = ()
    output: Output = Output()
    source: str | None = None   # file the config came from, if any
    dynamics: DynamicsSettings = DynamicsSettings()

    @property
    def has_hole(self) -> bool:
        """True if the string has a wall to lie on: every section's hole_diameter, or the hole
        by depth of [[wellbore.intervals]]."""
        return bool(self.wellbore.intervals) or (
            bool(self.sections) and all(s.hole_diameter is not None for s in self.sections))

    @property
    def has_wall(self) -> bool:
        """True if any section has a hole_diameter (a borehole wall to touch)."""
        return any(s.hole_diameter is not None for s in self.sections)

    @property
    def total_length(self) -> float:
        """String length from the rotary table to the bit, m."""
        return sum(s.length for s in self.sections)

    @property
    def n_elements(self) -> int:
        return sum(s.elements for s in self.sections)

    def with_top(self, **changes: Any) -> Config:
        """Validated copy with fields of ``top`` replaced, e.g. ``cfg.with_top(rpm=60)``."""
        return self._with("top", changes)

    def with_bit(self, **changes: Any) -> Config:
        """Validated copy with fields of ``bit`` replaced, e.g. ``cfg.with_bit(wob=80e3)``."""
        return self._with("bit", changes)

    def with_damping(self, **changes: Any) -> Config:
        """Validated copy with fields of ``damping`` replaced."""
        return self._with("damping", changes)

    def _with(self, name: str, changes: dict[str, Any]) -> Config:
        part = getattr(self, name)
        names = [f.name for f in dataclasses.fields(part)]
        for key in changes:
            if key not in names:
                raise ConfigError(f"{name}.{key}: unknown key (allowed: {', '.join(sorted(names))})")
        updated = dataclasses.replace(self, **{name: dataclasses.replace(part, **changes)})
        return config_from_dict(updated.to_dict(), source=self.source)

    def to_dict(self) -> dict[str, Any]:
        """The config as a TOML-shaped dict; ``config_from_dict(cfg.to_dict()) == cfg``."""
        top = _table_of(self.top)
        if top.get("controller") is not None:
            top["controller"] = _table_of(top["controller"])
        if top.get("torque_limit") == math.inf:
            del top["torque_limit"]  # inf is only valid as the default
        bit = _table_of(self.bit)
        bit["friction"] = _table_of(bit["friction"])
        _regenerative_to_dict(bit)
        sections = []
        for s in self.sections:
            table = _table_of(s)
            if self.material is not None and s.material == self.material:
                del table["material"]
            else:
                table["material"] = _table_of(s.material)
            if table.get("imbalance") == 0.0:
                del table["imbalance"]  # the default: a wall-less config's dict stays as it was
            sections.append(table)
        out: dict[str, Any] = {"title": self.title}
        if self.material is not None:
            out["material"] = _table_of(self.material)
        out |= {"environment": _table_of(self.environment), "sections": sections,
                "top": top, "bit": bit, "damping": _table_of(self.damping)}
        if self.wellbore != Wellbore():
            wellbore = _table_of(self.wellbore)
            if "contact" in wellbore:
                wellbore["contact"] = _table_of(wellbore["contact"])
            _well_to_dict(wellbore)
            out["wellbore"] = wellbore
        if self.stabilizers:
            out["stabilizers"] = [_table_of(s) for s in self.stabilizers]
        if self.output.nodes is not None:
            out["output"] = {"nodes": list(self.output.nodes)}
        if self.dynamics != DynamicsSettings():
            out["dynamics"] = _table_of(self.dynamics)
        return out


def _table_of(obj: Any) -> dict[str, Any]:
    """Shallow dict of a dataclass (or mapping), dropping None values (= key absent)."""
    if isinstance(obj, Friction):
        table = {"law": obj.law, **dict(obj.params)}
    elif dataclasses.is_dataclass(obj):
        table = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
    else:
        table = dict(obj)
    return {k: v for k, v in table.items() if v is not None}


# ----------------------------------------------------------------------------- schema

_REQUIRED = object()


@dataclass(frozen=True)
class _F:
    """One field: kind ("num", "int", "str", "choice", "bool"), default, range [lo, hi) and unit."""

    kind: str
    default: Any = _REQUIRED
    lo: float = -math.inf
    lo_open: bool = False   # True: "> lo", False: ">= lo"
    hi: float = math.inf    # exclusive
    unit: str = ""
    choices: tuple[str, ...] = ()

    def describe(self, finite: bool = False) -> str:
        if self.kind == "choice":
            return "one of " + ", ".join(f'"{c}"' for c in self.choices)
        if self.kind == "str":
            return "a string"
        if self.kind == "bool":
            return "true or false"
        words = ["an integer" if self.kind == "int" else "a finite number" if finite else "a number"]
        if self.lo > -math.inf:
            words.append(f"{'>' if self.lo_open else '>='} {_num(self.lo)}")
        if self.hi < math.inf:
            words.append(f"{'and ' if self.lo > -math.inf else ''}< {_num(self.hi)}")
        return " ".join(words)


def _pos(unit: str, default: Any = _REQUIRED) -> _F:
    return _F("num", default, 0.0, True, unit=unit)


def _nonneg(unit: str, default: Any = _REQUIRED) -> _F:
    return _F("num", default, 0.0, False, unit=unit)


def _choice(*choices: str, default: Any = _REQUIRED) -> _F:
    return _F("choice", default, choices=choices)


_LATERAL = _choice("clamped", "pinned", "free", default="clamped")

#: moduli above this are no solid's (diamond: E ~1.2e12 Pa); larger ones overflow the element
#: matrices' products (E I / l^3 squared in the eigensolvers)
MAX_MODULUS = 1e13
#: contact penalties above this (N/m per node) are stiffer than the steel they press on (EA/l of
#: a 1 m collar element is ~1e10 N/m): the contact then only shortens the stable step and
#: spoils the Newton tangent, it models nothing more
MAX_CONTACT_STIFFNESS = 1e12
_MATERIAL = {"density": _pos("kg/m^3"),
             "youngs_modulus": _F("num", _REQUIRED, 0.0, True, MAX_MODULUS, unit="Pa"),
             "shear_modulus": _F("num", _REQUIRED, 0.0, True, MAX_MODULUS, unit="Pa")}
_ENVIRONMENT = {"gravity": _nonneg("m/s^2", 9.81), "mud_density": _nonneg("kg/m^3", 0.0)}
_SECTION = {
    "name": _F("str"),
    "length": _pos("m"),
    "outer_diameter": _pos("m"),
    "inner_diameter": _nonneg("m"),
    "elements": _F("int", lo=1),
    "hole_diameter": _pos("m", None),
    "imbalance": _nonneg("kg m", 0.0),
    "tool_joint_diameter": _pos("m", None),
}
_TOP = {
    "lateral": _LATERAL,
    "rpm": _F("num", 0.0, 0.0, False, MAX_RPM, unit="rev/min"),
    "model": _choice("constant_speed", "drive", default="constant_speed"),
    "inertia": _pos("kg m^2", None),
    "torque_limit": _pos("N m", math.inf),
    "ramp_time": _pos("s", 5.0),
}
_CONTROLLER = {
    "type": _choice(*CONTROLLERS, default=CONTROLLERS[0]),
    "kp": _nonneg("N m s/rad", None),
    "ki": _nonneg("N m/rad", None),
}
_BIT = {
    "lateral": _LATERAL,
    "axial": _choice("free", "fixed", default="free"),
    "wob": _nonneg("N", 0.0),
    "formation_stiffness": _nonneg("N/m", 0.0),
    "depth_of_cut": _nonneg("m", 0.0),
    "on_bottom": _F("bool", True),
}
_FRICTION_LAW = _choice(*FRICTION_LAWS, default="paper")
_FRICTION = {  # docs/theory/bit.md; the table is dsfem.model.options.FRICTION_LAWS
    law.name: {p.name: _F("num", p.default, p.lo, p.lo_open, unit=p.unit) for p in law.params}
    for law in FRICTION_LAWS.values()
}
_DAMPING = {
    "rayleigh_alpha": _nonneg("1/s", 0.0),
    "rayleigh_beta": _nonneg("s", 0.0),
    "modal_ratio": _F("num", 0.0, 0.0, False, 1.0),
    "mud_axial": _nonneg("N s/m^2", 0.0),
    "mud_lateral": _nonneg("N s/m^2", 0.0),
    "mud_torsional": _nonneg("N m s/rad per m", 0.0),
}
_TOP_LEVEL = ("title", "material", "environment", "sections", "top", "bit", "damping",
              "wellbore", "stabilizers", "output", "dynamics")
_DYNAMICS = {
    "lateral": _choice(*LATERAL_MODES, default="full"),
    "wall_stribeck_speed": _pos("m/s", DynamicsSettings.wall_stribeck_speed),
    "wall_regularisation_speed": _pos("m/s", DynamicsSettings.wall_regularisation_speed),
    "trip_speed": _F("num", 0.0, -100.0, True, 100.0, unit="m/s"),
}
_WELLBORE = {"inclination_deg": _nonneg("deg", 0.0)}  # and <= 90, checked in _borehole
_CONTACT = {  # defaults: a stiff steel-on-rock penalty, undamped, open-hole friction
    "stiffness": _F("num", 1e8, 0.0, True, MAX_CONTACT_STIFFNESS, unit="N/m"),
    "damping": _nonneg("N s/m", 0.0),
    "friction": _nonneg("", 0.3),
    "regularisation_speed": _pos("m/s", 0.01),
    "static_speed": _pos("m/s", 0.1),
}
_STABILIZER = {"distance_from_bit": _nonneg("m"), "diameter": _pos("m")}


# ----------------------------------------------------------------------------- checking


def _num(x: float) -> str:
    """A reference number for a message: repr without a trailing '.0'."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def _show(value: Any) -> str:
    """The offending value as the user wrote it (TOML spelling where possible)."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, str):
        text = json.dumps(value)
    elif isinstance(value, Mapping):
        return "{...}"
    elif isinstance(value, numbers.Integral):
        text = str(int(value))
    elif isinstance(value, numbers.Real):
        text = repr(float(value))
    else:
        text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _join(path: str, key: Any) -> str:
    return f"{path}.{key}" if path else str(key)


def _check(value: Any, spec: _F, path: str) -> Any:
    """Return the value converted (float / int / str) or raise the field's one-line error."""
    raw, finite = value, False
    if spec.kind == "str":
        ok = isinstance(value, str)
    elif spec.kind == "choice":
        ok = isinstance(value, str) and value in spec.choices
    elif spec.kind == "bool":
        ok = isinstance(value, (bool, np.bool_))
        value = bool(value) if ok else value
    elif isinstance(value, (bool, np.bool_)):
        ok = False  # TOML true is not a number
    elif spec.kind == "int":
        ok = isinstance(value, numbers.Integral) and value >= spec.lo and value < spec.hi
        value = int(value) if ok else value
    else:
        ok = isinstance(value, numbers.Real) and math.isfinite(value)
        finite = isinstance(value, numbers.Real) and not ok
        if ok:
            value = float(value)
            ok = (value > spec.lo if spec.lo_open else value >= spec.lo) and value < spec.hi
    if not ok:
        raise ConfigError(f"{path} = {_show(raw)}: must be {spec.describe(finite)}")
    return value


def _known(table: Mapping, allowed: Any, path: str, shown: Any = None) -> None:
    for key in table:
        if key not in allowed:
            raise ConfigError(f"{_join(path, key)}: unknown key (allowed: {', '.join(sorted(shown or allowed))})")


def _field(table: Mapping, key: str, spec: _F, path: str) -> Any:
    if key in table:
        return _check(table[key], spec, _join(path, key))
    if spec.default is _REQUIRED:
        unit = f", {spec.unit}" if spec.unit else ""
        raise ConfigError(f"{_join(path, key)}: required ({spec.describe()}{unit})")
    return spec.default


def _fields(table: Mapping, schema: dict[str, _F], path: str, subtables: tuple[str, ...] = ()) -> dict[str, Any]:
    _known(table, (*schema, *subtables), path)
    return {key: _field(table, key, spec, path) for key, spec in schema.items()}


def _table(parent: Mapping, key: str, path: str) -> Mapping:
    value = parent.get(key, {})
    if not isinstance(value, Mapping):
        raise ConfigError(f"{_join(path, key)} = {_show(value)}: must be a table")
    return value


# ----------------------------------------------------------------------------- building


def _build(data: Any, source: str | None = None) -> tuple:
    if not isinstance(data, Mapping):
        raise ConfigError(f"config = {_show(data)}: must be a table")
    _known(data, _TOP_LEVEL, "")
    title = _field(data, "title", _F("str", ""), "")
    base = Material(**_fields(_table(data, "material", ""), _MATERIAL, "material")) if "material" in data else None

    raw_sections = data.get("sections")
    if raw_sections is None:
        raise ConfigError("sections: required (a non-empty array of [[sections]] tables)")
    if not isinstance(raw_sections, (list, tuple)) or not raw_sections:
        raise ConfigError(f"sections = {_show(raw_sections)}: must be a non-empty array of [[sections]] tables")
    sections = []
    for i, raw in enumerate(raw_sections):
        path = f"sections[{i}]"
        if not isinstance(raw, Mapping):
            raise ConfigError(f"{path} = {_show(raw)}: must be a table")
        geometry = _fields(raw, _SECTION, path, subtables=("material",))
        if geometry["inner_diameter"] >= geometry["outer_diameter"]:
            raise ConfigError(
                f"{path}.inner_diameter = {_show(raw['inner_diameter'])}: must be >= 0 and below "
                f"outer_diameter ({_num(geometry['outer_diameter'])} m)")
        if "material" in raw:  # own table, missing keys taken from [material]
            schema = _MATERIAL if base is None else {
                k: dataclasses.replace(s, default=getattr(base, k)) for k, s in _MATERIAL.items()}
            material = Material(**_fields(_table(raw, "material", path), schema, f"{path}.material"))
        elif base is None:
            raise ConfigError(
                "material: required (a table with density, youngs_modulus, shear_modulus) "
                f"unless every section has its own [sections.material]; {path} has none")
        else:
            material = base
        joint = geometry["tool_joint_diameter"]
        if joint is not None and joint <= geometry["outer_diameter"]:
            raise ConfigError(
                f"{path}.tool_joint_diameter = {_show(raw['tool_joint_diameter'])}: must be > "
                f"outer_diameter ({_num(geometry['outer_diameter'])} m)")
        hole = geometry["hole_diameter"]
        if hole is not None and hole <= max(geometry["outer_diameter"], joint or 0.0):
            raise ConfigError(
                f"{path}.hole_diameter = {_show(raw['hole_diameter'])}: must be > outer_diameter "
                f"({_num(geometry['outer_diameter'])} m)")
        sections.append(Section(**geometry, material=material))

    environment = Environment(**_fields(_table(data, "environment", ""), _ENVIRONMENT, "environment"))
    lightest = min(s.material.density for s in sections)
    if environment.mud_density >= lightest:
        raise ConfigError(
            f"environment.mud_density = {_show(data['environment']['mud_density'])}: must be >= 0 "
            f"and below the string's material density ({_num(lightest)} kg/m^3)")

    top_table = _table(data, "top", "")
    top = _fields(top_table, _TOP, "top", subtables=("controller", *_REGENERATIVE_TOP_KEYS))
    drive = top["model"] == "drive"
    if "controller" in top_table and not drive:
        raise ConfigError(f'top.controller: only allowed when top.model = "drive" (top.model = "{top["model"]}")')
    if drive and top["inertia"] is None:
        raise ConfigError('top.inertia: required when top.model = "drive" (a number > 0, kg m^2)')
    controller = (Controller(**_fields(_table(top_table, "controller", "top"), _CONTROLLER, "top.controller"))
                  if drive else None)

    bit_table = _table(data, "bit", "")
    bit = _fields(bit_table, _BIT, "bit", subtables=("friction", *_REGENERATIVE_BIT_KEYS))
    friction_table = _table(bit_table, "friction", "bit")
    law = _field(friction_table, "law", _FRICTION_LAW, "bit.friction")
    schema = _FRICTION[law]
    for key in friction_table:
        if key != "law" and key not in schema:
            owner = next((f' ({key} belongs to law "{o}")' for o, s in _FRICTION.items() if key in s), "")
            raise ConfigError(f"bit.friction.{key}: unknown key (allowed: {', '.join(sorted(schema))}){owner}")
    params = {key: _field(friction_table, key, spec, "bit.friction") for key, spec in schema.items()}
    broken = bound_violation(law, params)
    if broken is not None:
        name, upper = broken
        raise ConfigError(
            f"bit.friction.{name} = {_show(params[name])}: must be {schema[name].describe()} "
            f"and <= {upper} ({_num(params[upper])} {schema[upper].unit})")

    rock, rop, feed = _regenerative(bit_table, top_table, bit["axial"], bit["wob"])
    if not bit["on_bottom"] and rock is not None:
        raise ConfigError("bit.on_bottom = false: not with [bit.rock] (the regenerative bit cuts "
                          "on bottom; remove [bit.rock] to hang the bit free)")

    damping = Damping(**_fields(_table(data, "damping", ""), _DAMPING, "damping"))
    wellbore, stabilizers = _borehole(data, sections, top["lateral"], bit["lateral"], source)
    output = _output(data, sum(s.elements for s in sections) + 1)
    dynamics = DynamicsSettings(**_fields(_table(data, "dynamics", ""), _DYNAMICS, "dynamics"))
    if dynamics.lateral == "held":
        check_held(wellbore, sections, "dynamics.lateral = \"held\"")
    return (title, base, environment, tuple(sections), Top(**top, controller=controller, feed=feed),
            Bit(**bit, friction=Friction(law, tuple(params.items())), rock=rock, rop_m_per_h=rop),
            damping, wellbore, stabilizers, output, dynamics)


def check_held(wellbore: Wellbore, sections, what: str) -> None:
    """Refuse (one line) the held-lateral model of a string without a wall to hold it: it needs
    [[wellbore.intervals]] or every section's hole_diameter."""
    if not (wellbore.intervals or all(s.hole_diameter is not None for s in sections)):
        raise ConfigError(f"{what}: needs a wall (give [[wellbore.intervals]] with the hole's "
                          "diameter and friction by depth, or every section's hole_diameter)")


# ----------------------------------------------------------------------------- regenerative bit
# [bit.rock], [bit] rop_m_per_h and [top] feed (docs/guide/regenerative_bit.md), read apart from
# the other tables: _build passes the raw [bit] and [top] tables here and lets these keys through.

_REGENERATIVE_BIT_KEYS = ("rock", "rop_m_per_h")
_REGENERATIVE_TOP_KEYS = ("feed",)
_ROP = _F("num", None, 0.0, True, 1e4, unit="m/h")  # 1e4 m/h: a bound far above any drilling rate


def _regenerative(bit_table: Mapping, top_table: Mapping, axial: str, wob: float
                  ) -> tuple[Rock | None, float | None, str | None]:
    """(Rock, rop_m_per_h, feed) of [bit.rock], bit.rop_m_per_h and top.feed, or Nones.

    With [bit.rock] ([bit.friction] then is an error): bit.axial = "fixed" needs rop_m_per_h (the
    bit advances at that rate, the torsional-only case); bit.axial = "free" needs top.feed:
    "rate" (the top lowered at rop_m_per_h) or "weight" (a constant hook load; bit.wob is the
    weight on bit at steady drilling and must exceed the wear-flat force σ a l, or the bit does
    not cut). Without [bit.rock], rop_m_per_h and feed are errors."""
    rop = _field(bit_table, "rop_m_per_h", _ROP, "bit")
    feed = _field(top_table, "feed", _choice(*FEEDS, default=None), "top")
    if "rock" not in bit_table:
        if rop is not None:
            raise ConfigError("bit.rop_m_per_h: only allowed with a [bit.rock] table (the regenerative bit)")
        if feed is not None:
            raise ConfigError("top.feed: only allowed with a [bit.rock] table (the regenerative bit)")
        return None, None, None
    if "friction" in bit_table:
        raise ConfigError("bit.rock and bit.friction: give one bit law, not both "
                          "([bit.rock] is the regenerative law, [bit.friction] a velocity-weakening one)")
    table = _table(bit_table, "rock", "bit")
    law = _field(table, "law", _choice(*ROCK_LAWS), "bit.rock")
    try:
        values = check_rock_params({k: v for k, v in table.items() if k != "law"})
    except RangeError as err:
        raise ConfigError(str(err)) from None
    rock = Rock(law=law, **values)
    if axial == "fixed":
        if feed is not None:
            raise ConfigError('top.feed: only allowed with bit.axial = "free" (bit.axial = "fixed": '
                              "the bit advances at bit.rop_m_per_h)")
        if rop is None:
            raise ConfigError('bit.rop_m_per_h: required with [bit.rock] and bit.axial = "fixed" '
                              f"(a number {_ROP.describe()}, m/h)")
        return rock, rop, None
    if feed is None:
        raise ConfigError('top.feed: required with [bit.rock] and bit.axial = "free" '
                          '("rate": the top lowered at bit.rop_m_per_h, "weight": a constant hook load)')
    if feed == "rate" and rop is None:
        raise ConfigError('bit.rop_m_per_h: required with top.feed = "rate" '
                          f"(a number {_ROP.describe()}, m/h)")
    if feed == "weight":
        if rop is not None:
            raise ConfigError('bit.rop_m_per_h: not allowed with top.feed = "weight" (the rate '
                              "follows from bit.wob at steady drilling)")
        if not wob > rock.wear_flat_weight:
            raise ConfigError(f'bit.wob = {_show(wob)}: must be > the wear-flat force sigma a l = '
                              f'{rock.wear_flat_weight:.6g} N with top.feed = "weight" (else the bit does not cut)')
    return rock, rop, feed


def _regenerative_to_dict(bit: dict) -> None:
    """Shape the regenerative keys of a [bit] dict for TOML: [bit.rock] replaces [bit.friction]."""
    rock = bit.pop("rock", None)
    if rock is not None:
        del bit["friction"]
        bit["rock"] = _table_of(rock)


def _output(data: Mapping, n_nodes: int) -> Output:
    """[output] nodes = [...]: distinct paper node numbers 1..n_nodes."""
    table = _table(data, "output", "")
    for key in table:
        if key != "nodes":
            raise ConfigError(f"output.{key}: unknown key (allowed: nodes)")
    if "nodes" not in table:
        return Output()
    raw = table["nodes"]
    ok = (isinstance(raw, (list, tuple)) and raw
          and all(isinstance(k, int) and not isinstance(k, bool) and 1 <= k <= n_nodes for k in raw)
          and len(set(raw)) == len(raw))
    if not ok:
        raise ConfigError(f"output.nodes = {_show(raw)}: must be a non-empty array of distinct "
                          f"node numbers from 1 (top) to {n_nodes} (bit)")
    return Output(tuple(raw))


def _stabilizer_node(sections: list[Section], distance: float, top_lateral: str,
                     bit_lateral: str, path: str, value: Any) -> int:
    """The mesh node a stabilizer acts at (the nearest one, as dsfem.model.borehole places it),
    refused in one line naming ``path`` when the boundary conditions hold that node laterally
    (the stabilizer would do nothing there)."""
    node_x = np.concatenate([[0.0], np.cumsum(np.concatenate(
        [np.full(s.elements, s.length / s.elements) for s in sections]))])
    depth = node_x[-1] - distance
    node = int(np.argmin(np.abs(node_x - depth)))
    ends = {0: ("top", top_lateral, sections[0]), node_x.size - 1: ("bit", bit_lateral, sections[-1])}
    if node in ends and ends[node][1] != "free":
        end, lateral, section = ends[node]
        half = 0.5 * section.length / section.elements
        bound = (f">= {_num(half)} m (half the bottom element: the nearest node the bit's "
                 "boundary conditions leave free)" if end == "bit" else
                 f"<= {_num(node_x[-1] - half)} m (the nearest node below the top)")
        raise ConfigError(f"{path}.distance_from_bit = {_show(value)}: the nearest node is the "
                          f'{end}, held laterally by {end}.lateral = "{lateral}", so the stabilizer '
                          f"would do nothing; must be {bound}")
    return node


def _borehole(data: Mapping, sections: list[Section], top_lateral: str = "clamped",
              bit_lateral: str = "clamped",
              source: str | None = None) -> tuple[Wellbore, tuple[Stabilizer, ...]]:
    """[wellbore], [wellbore.contact] and [[stabilizers]] (docs/theory/borehole.md)."""
    table = _table(data, "wellbore", "")
    inclination = _fields(table, _WELLBORE, "wellbore", subtables=("contact", *_WELL_KEYS))["inclination_deg"]
    if inclination > 90.0:
        raise ConfigError(f"wellbore.inclination_deg = {_show(table['inclination_deg'])}: "
                          "must be a number >= 0 and <= 90")
    contact = Contact(**_fields(_table(table, "contact", "wellbore"), _CONTACT, "wellbore.contact"))
    stations, intervals = _well(table, sections, source)
    if stations and "inclination_deg" in table:
        raise ConfigError("wellbore.inclination_deg: give either the straight-hole inclination_deg "
                          "or a survey (survey / stations), not both")
    raw = data.get("stabilizers", [])
    if not isinstance(raw, (list, tuple)):
        raise ConfigError(f"stabilizers = {_show(raw)}: must be an array of [[stabilizers]] tables")
    length = sum(s.length for s in sections)
    stabilizers, nodes = [], {}
    for i, entry in enumerate(raw):
        path = f"stabilizers[{i}]"
        if not isinstance(entry, Mapping):
            raise ConfigError(f"{path} = {_show(entry)}: must be a table")
        stab = Stabilizer(**_fields(entry, _STABILIZER, path))
        if stab.distance_from_bit > length:
            raise ConfigError(f"{path}.distance_from_bit = {_show(entry['distance_from_bit'])}: "
                              f"must be >= 0 and <= the string length ({_num(length)} m)")
        depth, below = length - stab.distance_from_bit, 0.0
        section = sections[-1]
        for s in reversed(sections):  # the section the stabilizer sits in, counted from the bit
            section = s
            if stab.distance_from_bit <= below + s.length:
                break
            below += s.length
        if intervals:
            hole = intervals[int(interval_index(intervals, depth))].diameter
            where = "the hole diameter there"
        elif section.hole_diameter is None:
            raise ConfigError(f"{path}: section {section.name!r} at {_num(depth)} m depth has no "
                              "hole_diameter (a stabilizer needs a wall)")
        else:
            hole, where = section.hole_diameter, "its hole_diameter"
        if not section.outer_diameter < stab.diameter < hole:
            raise ConfigError(
                f"{path}.diameter = {_show(entry['diameter'])}: must be > the section's "
                f"outer_diameter ({_num(section.outer_diameter)} m) and < {where} ({_num(hole)} m)")
        node = _stabilizer_node(sections, stab.distance_from_bit, top_lateral, bit_lateral, path,
                                entry["distance_from_bit"])
        if node in nodes:
            raise ConfigError(f"{path}.distance_from_bit = {_show(entry['distance_from_bit'])}: "
                              f"its nearest node already carries stabilizers[{nodes[node]}]; give "
                              "that section more elements")
        nodes[node] = i
        stabilizers.append(stab)
    return Wellbore(inclination, contact, stations, intervals), tuple(stabilizers)


# ----------------------------------------------------------------------------- the real well
# [wellbore] survey / survey_depth_unit / stations and [[wellbore.intervals]]; tool joints
# (docs/guide/wells.md). Quantity strings are already SI here (dsfem.model.units.si_config).

_WELL_KEYS = ("survey", "survey_depth_unit", "stations", "intervals")
_DEPTH_UNITS = {"m": 1.0, "ft": 0.3048}
_INTERVAL = {"to_md": _pos("m"), "diameter": _pos("m"), "friction": _nonneg(""),
             "static_friction": _nonneg("", None)}


def _well(table: Mapping, sections: list[Section], source: str | None):
    """(stations, intervals) of [wellbore]; checks the string against the survey's length and
    every section's pipe and tool joints against the hole diameter along it."""
    unit = table.get("survey_depth_unit", "m")
    if unit not in _DEPTH_UNITS:
        raise ConfigError(f"wellbore.survey_depth_unit = {_show(unit)}: must be one of \"m\", \"ft\"")
    factor = _DEPTH_UNITS[unit]
    if "survey" in table and "stations" in table:
        raise ConfigError("wellbore.survey: give either a survey file or inline stations, not both")
    rows, where = None, "wellbore.stations"
    if "survey" in table:
        name = table["survey"]
        if not isinstance(name, str) or not name:
            raise ConfigError(f"wellbore.survey = {_show(name)}: must be a CSV file name")
        file = Path(name) if source is None or Path(name).is_absolute() else Path(source).parent / name
        try:
            rows = read_survey_csv(file, factor)
        except OSError as err:
            raise ConfigError(f"wellbore.survey = {_show(name)}: cannot read {file} "
                              f"({err.strerror or err})") from None
        except ValueError as err:
            raise ConfigError(f"wellbore.survey: {err}") from None
        where = f"wellbore.survey ({file})"
    elif "stations" in table:
        raw = table["stations"]
        if not isinstance(raw, (list, tuple)):
            raise ConfigError(f"wellbore.stations = {_show(raw)}: must be an array of "
                              "[md, inclination_deg, azimuth_deg]")
        rows = []
        for i, row in enumerate(raw):
            ok = isinstance(row, (list, tuple)) and len(row) == 3 and all(
                isinstance(v, numbers.Real) and not isinstance(v, bool) for v in row)
            if not ok:
                raise ConfigError(f"wellbore.stations[{i}] = {_show(row)}: must be "
                                  "[md, inclination_deg, azimuth_deg] (numbers; md may be a quantity)")
            # a plain-number md is in survey_depth_unit; a quantity string is already SI
            plain = not isinstance(row[0], SIValue)
            rows.append((float(row[0]) * (factor if plain else 1.0), float(row[1]), float(row[2])))
    stations = ()
    if rows is not None:
        try:
            stations = check_stations(rows, where)
        except ValueError as err:
            raise ConfigError(str(err)) from None
        length = sum(s.length for s in sections)
        if length > stations[-1][0] * (1.0 + 1e-12):
            raise ConfigError(f"{where}: the string ({_num(length)} m) is longer than the last "
                              f"station's md ({_num(stations[-1][0])} m)")
    intervals = _intervals(table, sections)
    if stations or intervals:
        for i, s in enumerate(sections):
            if s.hole_diameter is not None:
                raise ConfigError(f"sections[{i}].hole_diameter: a well with a survey or "
                                  "[[wellbore.intervals]] gives the hole by depth; set diameter in "
                                  "[[wellbore.intervals]] instead")
    return stations, intervals


def _intervals(table: Mapping, sections: list[Section]) -> tuple[HoleInterval, ...]:
    raw = table.get("intervals", [])
    if not isinstance(raw, (list, tuple)):
        raise ConfigError(f"wellbore.intervals = {_show(raw)}: must be an array of "
                          "[[wellbore.intervals]] tables")
    out: list[HoleInterval] = []
    for i, entry in enumerate(raw):
        path = f"wellbore.intervals[{i}]"
        if not isinstance(entry, Mapping):
            raise ConfigError(f"{path} = {_show(entry)}: must be a table")
        f = _fields(entry, _INTERVAL, path)
        if out and f["to_md"] <= out[-1].to_md:
            raise ConfigError(f"{path}.to_md = {_show(entry['to_md'])}: must be greater than the "
                              f"interval above ({_num(out[-1].to_md)} m): intervals go from the top down")
        static = f["friction"] if f["static_friction"] is None else f["static_friction"]
        if static < f["friction"]:
            raise ConfigError(f"{path}.static_friction = {_show(entry['static_friction'])}: must be "
                              f">= friction ({_num(f['friction'])})")
        out.append(HoleInterval(f["to_md"], f["diameter"], f["friction"], static))
    if not out:
        return ()
    length = sum(s.length for s in sections)
    if out[-1].to_md < length * (1.0 - 1e-12):
        raise ConfigError(f"wellbore.intervals[{len(out) - 1}].to_md = {_num(out[-1].to_md)}: the "
                          f"intervals must reach the bit ({_num(length)} m)")
    top = 0.0
    for i, s in enumerate(sections):  # the pipe and its joints fit the hole all along
        widest = max(s.outer_diameter, s.tool_joint_diameter or 0.0)
        bottom = top + s.length
        for iv_index, iv in enumerate(out):
            above = out[iv_index - 1].to_md if iv_index else 0.0
            if above < bottom and iv.to_md > top and iv.diameter <= widest:
                raise ConfigError(f"wellbore.intervals[{iv_index}].diameter = {_num(iv.diameter)}: "
                                  f"must be > the widest diameter of sections[{i}] "
                                  f"({s.name!r}, {_num(widest)} m) that runs through it")
        top = bottom
    return tuple(out)


def _well_to_dict(wellbore: dict) -> None:
    """The TOML shape of the well fields of a Wellbore table (in place)."""
    if wellbore.get("stations"):
        wellbore["stations"] = [list(row) for row in wellbore["stations"]]
        wellbore.pop("inclination_deg", None)
    else:
        wellbore.pop("stations", None)
    if wellbore.get("intervals"):
        wellbore["intervals"] = [_table_of(iv) for iv in wellbore["intervals"]]
    else:
        wellbore.pop("intervals", None)


def config_from_dict(data: Mapping[str, Any], source: str | None = None) -> Config:
    """Validate a TOML-shaped dict into a Config; errors are prefixed with ``source`` if given.
    Quantity strings ("5 in", "10 ppg") of known keys are converted to SI first."""
    try:
        parts = _build(si_config(data) if isinstance(data, Mapping) else data, source)
    except ConfigError as err:
        if source is None:
            raise
        raise ConfigError(f"{source}: {err}") from None
    *parts, dynamics = parts
    return Config(*parts, source=source, dynamics=dynamics)


def load_config(path: str | Path) -> Config:
    """Read and validate a TOML config file. Unreadable files and TOML syntax errors raise ConfigError."""
    if not isinstance(path, (str, Path)):
        raise TypeError("path: expected a file name (str or pathlib.Path), got "
                        f"{type(path).__name__}")
    path = Path(path)
    try:
        raw = path.read_bytes()
        if raw.startswith(b"\xef\xbb\xbf"):  # a UTF-8 byte-order mark (Windows editors): not TOML
            raw = raw[3:]
        data = tomllib.loads(raw.decode("utf-8"))
    except OSError as err:
        raise ConfigError(f"{path}: cannot read config file ({err.strerror or err})") from err
    except UnicodeDecodeError as err:
        raise ConfigError(f"{path}: not a UTF-8 text file ({err.reason})") from err
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{path}: TOML syntax error: {err}") from err
    return config_from_dict(data, source=str(path))
