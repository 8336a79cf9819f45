"""Quantities a drilling engineer types, parsed at the config edge into SI (docs/guide/wells.md).

A config value may be a plain number (SI) or a quantity string: ``"5 in"``, ``"3000 ft"``,
``"19.5 lb/ft"``, ``"10 ppg"`` (pound per US gallon), ``"25 klbf"``, ``"207 GPa"``,
``"15 kft*lbf"``. :func:`to_si` turns one into the SI float of its kind or raises a one-line
ConfigError naming the key. :func:`si_config` walks a TOML-shaped dict and converts every key
whose kind is known (:data:`KEY_KINDS`), so the rest of the config reader sees only numbers.
The field units of ``--units field`` are :data:`FIELD_UNITS`, and :func:`display_factor` converts to them.

pint is loaded on the first quantity string, so a config of plain numbers never imports it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import lru_cache
from typing import Any

from dsfem.errors import ConfigError

#: kind -> (SI unit in pint spelling, SI unit as shown in messages)
KINDS = {
    "length": ("m", "m"),
    "force": ("N", "N"),
    "torque": ("N*m", "N m"),
    "density": ("kg/m**3", "kg/m^3"),
    "pressure": ("Pa", "Pa"),
    "mass_per_length": ("kg/m", "kg/m"),
    "stiffness": ("N/m", "N/m"),
    "mass_moment": ("kg*m", "kg m"),
    "inertia": ("kg*m**2", "kg m^2"),
}

#: config key (the last part of its path) -> kind; every other key stays a plain number
KEY_KINDS = {
    # lengths and diameters
    "length": "length", "outer_diameter": "length", "inner_diameter": "length",
    "hole_diameter": "length", "tool_joint_diameter": "length", "diameter": "length",
    "distance_from_bit": "length", "depth_of_cut": "length", "to_md": "length",
    "bit_radius": "length", "max_depth_of_cut": "length",
    # forces, torques
    "wob": "force", "torque_limit": "torque",
    # densities, moduli
    "density": "density", "mud_density": "density",
    "youngs_modulus": "pressure", "shear_modulus": "pressure", "intrinsic_energy": "pressure",
    # stiffness, mass moments (the kind "mass_per_length", e.g. "19.5 lb/ft", is ready for the
    # first key of that kind: the config has none yet)
    "formation_stiffness": "stiffness", "stiffness": "stiffness",
    "imbalance": "mass_moment", "inertia": "inertia",
}

#: field units of ``--units field``: kind -> (pint unit, label)
FIELD_UNITS = {
    "length": ("ft", "ft"),
    "diameter": ("in", "in"),
    "force": ("klbf", "klbf"),
    "torque": ("kft*lbf", "kft·lbf"),
    "density": ("ppg", "ppg"),
    "force_per_length": ("lbf/ft", "lbf/ft"),
    "dls": ("", "°/100 ft"),
}
#: SI units of the same kinds (labels of ``--units si``)
SI_UNITS = {
    "length": ("m", "m"), "diameter": ("m", "m"), "force": ("kN", "kN"), "torque": ("kN*m", "kN·m"),
    "density": ("kg/m**3", "kg/m³"), "force_per_length": ("N/m", "N/m"),
    "dls": ("", "°/30 m"),
}
_SI_OF_DISPLAY = {"length": "m", "diameter": "m", "force": "N", "torque": "N*m", "density": "kg/m**3",
                  "force_per_length": "N/m"}


@lru_cache(maxsize=1)
def registry():
    """The pint registry with the oilfield units pint lacks (ppg, klbf, kft)."""
    import pint

    ureg = pint.UnitRegistry()
    ureg.define("ppg = pound / gallon")          # pint's gallon is the US liquid gallon
    ureg.define("klbf = 1000 * force_pound")
    ureg.define("kft = 1000 * foot")
    return ureg


def to_si(value: Any, kind: str, path: str) -> Any:
    """A plain number unchanged; a quantity string in SI units of ``kind`` (float). A string
    that is no quantity, or one of another dimension, raises ConfigError naming ``path``."""
    if not isinstance(value, str):
        return value
    si, shown = KINDS[kind]
    ureg = registry()
    try:
        quantity = ureg.Quantity(value)
    except Exception:  # noqa: BLE001 - pint raises many types for bad text; all mean the same
        raise ConfigError(f'{path} = "{value}": not a quantity (write e.g. a number in {shown} '
                          f'or a string such as "5 in", "3000 ft", "10 ppg")') from None
    if not hasattr(quantity, "to") or quantity.dimensionless:  # "3": a number in quotes
        raise ConfigError(f'{path} = "{value}": a quantity string needs its unit (e.g. "{value} '
                          f'{shown}"), or write the plain number in {shown}')
    else:
        try:
            magnitude = float(quantity.to(si).magnitude)
        except Exception:  # noqa: BLE001 - pint.DimensionalityError and friends
            raise ConfigError(f'{path} = "{value}": must be a {kind.replace("_", " ")} '
                              f"(convertible to {shown}), got {quantity.units:~}") from None
    if not math.isfinite(magnitude):
        raise ConfigError(f'{path} = "{value}": must be finite')
    return magnitude


def si_config(data: Any, path: str = "") -> Any:
    """A copy of a TOML-shaped dict with every quantity string of a known key in SI
    (KEY_KINDS; ``wellbore.stations`` rows' first entry is a length). Keys it does not know
    are left as they are, so the config reader reports them in its own words."""
    if isinstance(data, Mapping):
        out = {}
        for key, value in data.items():
            sub = f"{path}.{key}" if path else str(key)
            if key in KEY_KINDS and isinstance(value, str):
                out[key] = to_si(value, KEY_KINDS[key], sub)
            elif key == "stations" and path == "wellbore" and isinstance(value, (list, tuple)):
                out[key] = [_station(row, f"{sub}[{i}]") for i, row in enumerate(value)]
            else:
                out[key] = si_config(value, sub)
        return out
    if isinstance(data, (list, tuple)):
        return [si_config(v, f"{path}[{i}]") for i, v in enumerate(data)]
    return data


class SIValue(float):
    """A float converted from a quantity string (so that a default unit is not applied again)."""


def _station(row: Any, path: str) -> Any:
    if isinstance(row, (list, tuple)) and row and isinstance(row[0], str):
        return [SIValue(to_si(row[0], "length", f"{path}.md")), *row[1:]]
    return row


def display_factor(kind: str, units: str) -> tuple[float, str]:
    """(factor, label) so that factor * SI value is the value in the display units of
    ``units`` ("si" or "field") for a display kind of FIELD_UNITS."""
    table = FIELD_UNITS if units == "field" else SI_UNITS
    unit, label = table[kind]
    if kind == "dls":  # rad/m -> degrees per course length (30 m or 100 ft)
        return math.degrees(1.0) * (30.0 if units == "si" else 30.48), label
    if units == "si" and kind in ("length", "diameter", "force_per_length", "density"):
        return 1.0, label
    if units == "si" and kind == "force":
        return 1e-3, label
    if units == "si" and kind == "torque":
        return 1e-3, label
    ureg = registry()
    factor = float(ureg.Quantity(1.0, _SI_OF_DISPLAY[kind]).to(unit).magnitude)
    return factor, label
