"""The well path from survey stations by minimum curvature, and the hole by depth
(docs/theory/wells.md).

    path = WellPath.from_stations(md, inclination_deg, azimuth_deg)
    path.position(1234.0)      # (north, east, tvd), m
    path.tangent(1234.0)       # unit tangent (north, east, down)
    path.curvature(1234.0)     # dt/ds, 1/m (points to the centre of the arc)

Frame: north, east, down (z = TVD, positive downward), MD s along the path from the surface.
Between two stations the path is a circular arc (minimum curvature): dogleg
β = 2 asin √(sin²(ΔI/2) + sin I₁ sin I₂ sin²(ΔA/2)) (wrapped at north by construction: sin²(ΔA/2)
has period 2π; a vertical station's azimuth drops out with sin I = 0), ratio factor
RF = (2/β) tan(β/2), Δr = ΔMD/2 · RF (t₁ + t₂). Inside the arc the tangent is the spherical
interpolation of t₁ and t₂ and the curvature magnitude is β/ΔMD.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dsfem.errors import InputError

#: below this dogleg (rad) an arc is treated as straight (series limits, RF = 1 + β²/12)
STRAIGHT_DOGLEG = 1e-9


def tangent_of(inclination: np.ndarray, azimuth: np.ndarray) -> np.ndarray:
    """Unit tangents (north, east, down) of inclinations and azimuths in rad, shape (n, 3)."""
    inclination, azimuth = np.asarray(inclination, float), np.asarray(azimuth, float)
    s = np.sin(inclination)
    return np.stack([s * np.cos(azimuth), s * np.sin(azimuth), np.cos(inclination)], axis=-1)


def dogleg(i1, a1, i2, a2):
    """Dogleg angle (rad) between stations of inclination i and azimuth a (rad)."""
    h = np.sin(0.5 * (np.asarray(i2) - i1)) ** 2 + np.sin(i1) * np.sin(i2) * np.sin(0.5 * (np.asarray(a2) - a1)) ** 2
    return 2.0 * np.arcsin(np.sqrt(np.clip(h, 0.0, 1.0)))


def ratio_factor(beta):
    """RF = (2/β) tan(β/2), with its series 1 + β²/12 for a straight course."""
    beta = np.asarray(beta, float)
    small = beta < 1e-4
    safe = np.where(small, 1.0, beta)
    return np.where(small, 1.0 + beta**2 / 12.0, 2.0 / safe * np.tan(0.5 * safe))


@dataclass(frozen=True)
class WellPath:
    """Stations (md, inclination, azimuth in rad) and the minimum-curvature positions at them.

    md (m, increasing, md[0] = 0), inclination and azimuth (rad), tangent (n, 3), dogleg (n−1,)
    per course, position (n, 3) = (north, east, tvd) in m."""

    md: np.ndarray
    inclination: np.ndarray
    azimuth: np.ndarray
    tangent_at_stations: np.ndarray
    dogleg: np.ndarray
    position_at_stations: np.ndarray

    @classmethod
    def from_stations(cls, md, inclination_deg, azimuth_deg) -> WellPath:
        """Minimum curvature through the stations (degrees in, rad and m stored)."""
        md = np.asarray(md, float)
        inc = np.radians(np.asarray(inclination_deg, float))
        azi = np.radians(np.asarray(azimuth_deg, float))
        t = tangent_of(inc, azi)
        beta = dogleg(inc[:-1], azi[:-1], inc[1:], azi[1:])
        rf = ratio_factor(beta)
        steps = 0.5 * (np.diff(md) * rf)[:, None] * (t[:-1] + t[1:])
        pos = np.vstack([np.zeros((1, 3)), np.cumsum(steps, axis=0)])
        return cls(md, inc, azi, t, beta, pos)

    @classmethod
    def straight(cls, length: float, inclination_deg: float = 0.0) -> WellPath:
        """A straight hole of one inclination (azimuth north) to ``length`` m."""
        return cls.from_stations([0.0, length], [inclination_deg] * 2, [0.0, 0.0])

    @property
    def total_depth(self) -> float:
        return float(self.md[-1])

    @property
    def dogleg_severity(self) -> np.ndarray:
        """Dogleg severity of the course ending at each station (rad/m; 0 at the first)."""
        return np.concatenate([[0.0], self.dogleg / np.diff(self.md)])

    def _course(self, s):
        s = np.atleast_1d(np.asarray(s, float))
        k = np.clip(np.searchsorted(self.md, s, side="right") - 1, 0, len(self.md) - 2)
        length = self.md[k + 1] - self.md[k]
        f = (s - self.md[k]) / length
        return s, k, f, length

    def tangent(self, s) -> np.ndarray:
        """Unit tangent at MD s (m), shape (..., 3): the slerp of the course's end tangents."""
        s, k, f, _ = self._course(s)
        t1, t2, b = self.tangent_at_stations[k], self.tangent_at_stations[k + 1], self.dogleg[k]
        arc = b > STRAIGHT_DOGLEG
        sb = np.where(arc, np.sin(b), 1.0)
        c1 = np.where(arc, np.sin((1.0 - f) * b) / sb, 1.0 - f)
        c2 = np.where(arc, np.sin(f * b) / sb, f)
        t = c1[:, None] * t1 + c2[:, None] * t2
        return t / np.linalg.norm(t, axis=1)[:, None]

    def curvature(self, s) -> np.ndarray:
        """Curvature vector dt/ds at MD s (1/m), shape (..., 3); |dt/ds| = β/ΔMD in the course."""
        s, k, f, length = self._course(s)
        t1, t2, b = self.tangent_at_stations[k], self.tangent_at_stations[k + 1], self.dogleg[k]
        arc = b > STRAIGHT_DOGLEG
        sb = np.where(arc, np.sin(b), 1.0)
        c1 = np.where(arc, -np.cos((1.0 - f) * b) * b / sb, 0.0)
        c2 = np.where(arc, np.cos(f * b) * b / sb, 0.0)
        return (c1[:, None] * t1 + c2[:, None] * t2) / length[:, None]

    def position(self, s) -> np.ndarray:
        """(north, east, tvd) at MD s (m), shape (..., 3): the arc integrated exactly."""
        s, k, f, length = self._course(s)
        t1, t2, b = self.tangent_at_stations[k], self.tangent_at_stations[k + 1], self.dogleg[k]
        arc = b > 1e-6
        bb = np.where(arc, b, 1.0)
        denominator = bb * np.sin(bb)
        c1 = np.where(arc, (np.cos((1.0 - f) * bb) - np.cos(bb)) / denominator, f - 0.5 * f**2)
        c2 = np.where(arc, (1.0 - np.cos(f * bb)) / denominator, 0.5 * f**2)
        return self.position_at_stations[k] + length[:, None] * (c1[:, None] * t1 + c2[:, None] * t2)

    def inclination_at(self, s) -> np.ndarray:
        """Inclination at MD s (rad)."""
        return np.arccos(np.clip(self.tangent(s)[:, 2], -1.0, 1.0))

    def table(self) -> dict:
        """The stations as the JSON of ``dsfem well --json`` (SI; dogleg severity in °/30 m)."""
        return {
            "md_m": self.md.tolist(),
            "inclination_deg": np.degrees(self.inclination).tolist(),
            "azimuth_deg": np.degrees(self.azimuth).tolist(),
            "tvd_m": self.position_at_stations[:, 2].tolist(),
            "north_m": self.position_at_stations[:, 0].tolist(),
            "east_m": self.position_at_stations[:, 1].tolist(),
            "dls_deg_per_30m": (np.degrees(self.dogleg_severity) * 30.0).tolist(),
        }


@dataclass(frozen=True)
class HoleInterval:
    """One interval of the hole, from the bottom of the one above to ``to_md`` (m): its
    ``diameter`` (casing ID or open-hole size, m), the wall's kinetic ``friction`` and its
    ``static_friction`` (>= friction)."""

    to_md: float
    diameter: float
    friction: float
    static_friction: float


def interval_index(intervals, md) -> np.ndarray:
    """Index of the interval holding each MD (the last one below its bottom)."""
    bottoms = np.array([iv.to_md for iv in intervals])
    return np.minimum(np.searchsorted(bottoms, np.asarray(md, float), side="left"), len(bottoms) - 1)


def path_of(config) -> WellPath:
    """The config's well path: its survey stations, or the straight hole of inclination_deg
    to the string's length."""
    wb = config.wellbore
    if wb.stations:
        md, inc, azi = np.array(wb.stations, float).T
        return WellPath.from_stations(md, inc, azi)
    return WellPath.straight(max(config.total_length, 1.0), wb.inclination_deg)


def check_stations(rows, path: str) -> tuple[tuple[float, float, float], ...]:
    """Validate survey rows (md m, inclination deg, azimuth deg): at least two, finite, MD
    increasing from 0, inclination in [0, 180]. Raises InputError with a one-line message
    (the config reader prefixes the key)."""
    out = []
    for i, row in enumerate(rows):
        if len(row) < 3:
            raise InputError(f"{path}[{i}]: must be [md, inclination_deg, azimuth_deg]")
        md, inc, azi = (float(v) for v in row[:3])
        for name, v in (("md", md), ("inclination_deg", inc), ("azimuth_deg", azi)):
            if not math.isfinite(v):
                raise InputError(f"{path}[{i}].{name} = {v}: must be a finite number")
        if not 0.0 <= inc <= 180.0:
            raise InputError(f"{path}[{i}].inclination_deg = {inc:g}: must be >= 0 and <= 180")
        if i == 0 and md != 0.0:
            raise InputError(f"{path}[0].md = {md:g}: the first station must be at md 0 (the tie-in "
                             "at the surface)")
        if i > 0 and md <= out[-1][0]:
            raise InputError(f"{path}[{i}].md = {md:g}: must be greater than the station above "
                             f"({out[-1][0]:g} m)")
        out.append((md, inc, azi))
    if len(out) < 2:
        raise InputError(f"{path}: needs at least two stations, got {len(out)}")
    return tuple(out)


def read_survey_csv(file, depth_factor: float = 1.0) -> list[tuple[float, float, float]]:
    """Rows (md m, inclination deg, azimuth deg) of a survey CSV with a header naming the columns
    md, inclination_deg and azimuth_deg (others ignored); MDs times ``depth_factor`` (ft -> m).
    A missing column or an entry that is no number raises InputError (one line)."""
    import csv

    with open(file, newline="", encoding="utf-8-sig") as handle:
        reader = csv.DictReader(handle)
        names = [n.strip() for n in (reader.fieldnames or [])]
        missing = [c for c in ("md", "inclination_deg", "azimuth_deg") if c not in names]
        if missing:
            raise InputError(f"{file}: missing column(s) {', '.join(missing)} (the header has "
                             f"{', '.join(names) or 'nothing'})")
        rows = []
        for line, raw in enumerate(reader, start=2):
            row = {k.strip(): v for k, v in raw.items() if k is not None}
            try:
                md, inc, azi = (float(row[c]) for c in ("md", "inclination_deg", "azimuth_deg"))
            except (TypeError, ValueError):
                raise InputError(f"{file}:{line}: md, inclination_deg and azimuth_deg must be "
                                 "numbers") from None
            rows.append((md * depth_factor, inc, azi))
    return rows


def transport_frames(tangents: np.ndarray) -> np.ndarray:
    """Frames (n, 3, 3), rows (t, e2, e3), of unit tangents (n, 3) (north, east, down): e2 and
    e3 carried from one tangent to the next by the smallest rotation (parallel transport)."""
    n = len(tangents)
    frames = np.zeros((n, 3, 3))
    t0 = tangents[0]
    ref = np.array([1.0, 0.0, 0.0]) if abs(t0[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e2 = ref - (ref @ t0) * t0
    e2 /= np.linalg.norm(e2)
    frames[0] = [t0, e2, np.cross(t0, e2)]
    for i in range(1, n):
        a, b = tangents[i - 1], tangents[i]
        axis = np.cross(a, b)
        s, c = np.linalg.norm(axis), float(a @ b)
        e2 = frames[i - 1, 1]
        if s > 1e-14:  # Rodrigues' rotation taking a to b, applied to e2
            k = axis / s
            e2 = e2 * c + np.cross(k, e2) * s + k * (k @ e2) * (1.0 - c)
        e2 = e2 - (e2 @ b) * b
        e2 /= np.linalg.norm(e2)
        frames[i] = [b, e2, np.cross(b, e2)]
    return frames
