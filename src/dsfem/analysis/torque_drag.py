"""Torque and drag on a real well: the soft-string model (docs/theory/wells.md).

    td = torque_drag(config)                        # the four operations, profiles along MD
    td.operations["pick_up"]["hook_load_n"]
    bs = broomstick(config, frictions=[0.1, 0.2, 0.3, 0.4], depths=np.linspace(500, 3000, 50))

The string is a cable lying in the hole (Johancsik et al. 1984, continuous form). With s the
measured depth (down), t the unit tangent of the path, T the effective tension and w_b the
buoyed weight per length, the force balance of a length ds gives the wall's normal force per
length

    N = | T dt/ds + w_b (e_z − (e_z·t) t) |

(z down; dt/ds points to the centre of the arc, i.e. to the high side in a build, so there the
tension pulls the pipe up against the high side while its weight pushes it down, and the two
partly cancel), and along the axis

    dT/ds = −w_b cos I − a μ N,      dM/ds = −b μ N r

with a = +1 pulling out (pick-up: friction on the pipe points down the hole), a = −1 running in
(slack-off), a = 0 rotating (b = 1: the friction acts around, torque μ N r with r the contact
radius, a tool joint's where the joints touch the wall). It is integrated from the bit (T_bit,
M_bit) up to the surface with an adaptive Dormand–Prince 5(4) step in numba, piece by piece
between the stations, section ends, hole intervals and output depths, where the coefficients
jump; inside a piece the path is one circular arc and the right-hand side is analytic.

The four operations: pick_up and slack_off (T_bit = 0, not rotating), rotating_off_bottom
(T_bit = 0, M_bit = 0) and drilling (rotating on bottom: T_bit = −WOB, M_bit = the bit law's
torque at the table speed).
"""

from __future__ import annotations

import dataclasses

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from dsfem.errors import InputError
from dsfem.io.plots import _pyplot, save
from dsfem.io.results import (Paragraph, Part, ReportSpec, Result, Table, output_dir,
                               write_json)
from dsfem.laws.bit import pack_law, torque_on_bit
from dsfem.model.borehole import buoyed_weight_per_length
from dsfem.model.stiff_string import StiffSetup, buckling_wob, stiff_string
from dsfem.model.units import display_factor
from dsfem.model.well import WellPath, interval_index, path_of

#: operation -> (axial friction sign a, rotating b)
OPERATIONS = {
    "pick_up": (1.0, 0.0),
    "slack_off": (-1.0, 0.0),
    "rotating_off_bottom": (0.0, 1.0),
    "drilling": (0.0, 1.0),
}
#: relative tolerance of the adaptive integration
RTOL = 1e-9
#: spacing of the profile's output depths (m); the stations and section ends are added
PROFILE_STEP = 10.0
MODELS = ("soft", "stiff")


# ----------------------------------------------------------------------------- the kernel


@njit(cache=True)
def _geometry(s, md0, length, t1, t2, beta, out_t, out_k):
    """Tangent and curvature vector at MD s in the course (md0, length, t1, t2, dogleg beta)."""
    f = (s - md0) / length
    if beta > 1e-9:
        sb = math.sin(beta)
        c1, c2 = math.sin((1.0 - f) * beta) / sb, math.sin(f * beta) / sb
        k1 = -math.cos((1.0 - f) * beta) * beta / sb / length
        k2 = math.cos(f * beta) * beta / sb / length
    else:
        c1, c2, k1, k2 = 1.0 - f, f, 0.0, 0.0
    norm = 0.0
    for j in range(3):
        out_t[j] = c1 * t1[j] + c2 * t2[j]
        norm += out_t[j] * out_t[j]
    norm = math.sqrt(norm)
    for j in range(3):
        out_t[j] /= norm
        out_k[j] = k1 * t1[j] + k2 * t2[j]


@njit(cache=True)
def _normal_force(tension, w, t, k):
    """|T dt/ds + w (e_z − t_z t)| per length (N/m)."""
    total = 0.0
    for j in range(3):
        g = (1.0 if j == 2 else 0.0) - t[2] * t[j]
        c = tension * k[j] + w * g
        total += c * c
    return math.sqrt(total)


@njit(cache=True)
def _rhs(s, tension, md0, length, t1, t2, beta, w, mu, r, a, b, t, k):
    _geometry(s, md0, length, t1, t2, beta, t, k)
    n = _normal_force(tension, w, t, k)
    return -w * t[2] - a * mu * n, -b * mu * n * r, n


@njit(cache=True)
def soft_string(s_top, s_bot, course_md0, course_length, t1, t2, beta, w, mu, r, a, b,
                tension_bit, torque_bit, rtol, force_scale, out_tension, out_torque, out_normal):
    """Integrate the soft-string equations from the bit (bottom of the last piece) to the top
    of the first. Pieces i (top to bottom) run from s_top[i] to s_bot[i] (m) inside one course
    of the path (course_md0, course_length, end tangents t1, t2 (n, 3), dogleg beta) with one
    buoyed weight w (N/m), friction mu and contact radius r (m). a: axial friction sign (+1
    pick-up, −1 slack-off, 0 rotating); b: 1 rotating (torque), else 0. Writes T (N), M (N m)
    and N (N/m, from the piece below the point) at the piece tops, index n at the bit. Returns
    the number of accepted steps."""
    c2, c3, c4, c5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
    a21 = 1.0 / 5.0
    a31, a32 = 3.0 / 40.0, 9.0 / 40.0
    a41, a42, a43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
    a51, a52, a53, a54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
    a61, a62, a63, a64, a65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
    b1, b3, b4, b5, b6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
    e1, e3, e4, e5, e6, e7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                              22.0 / 525.0, -1.0 / 40.0)
    n_pieces = s_top.shape[0]
    t = np.zeros(3)
    k = np.zeros(3)
    tension, torque = tension_bit, torque_bit
    atol_t = rtol * force_scale
    atol_m = rtol * force_scale * max(np.max(r), 1e-3)
    last = n_pieces - 1
    out_tension[n_pieces] = tension
    out_torque[n_pieces] = torque
    out_normal[n_pieces] = _rhs(s_bot[last], tension, course_md0[last], course_length[last], t1[last],
                                t2[last], beta[last], w[last], mu[last], r[last], a, b, t, k)[2]
    steps = 0
    h = -min(30.0, s_bot[last] - s_top[last])
    for i in range(last, -1, -1):
        md0, ln, bt, wi, mi, ri = course_md0[i], course_length[i], beta[i], w[i], mu[i], r[i]
        p1, p2 = t1[i], t2[i]
        s = s_bot[i]
        end = s_top[i]
        h = -min(abs(h), s - end) if s > end else 0.0
        while s > end:
            if s + h < end or abs(s + h - end) < 1e-12 * max(1.0, abs(end)):
                h = end - s
            k1t, k1m, _ = _rhs(s, tension, md0, ln, p1, p2, bt, wi, mi, ri, a, b, t, k)
            k2t, k2m, _ = _rhs(s + c2 * h, tension + h * a21 * k1t, md0, ln, p1, p2, bt, wi, mi, ri, a, b, t, k)
            k3t, k3m, _ = _rhs(s + c3 * h, tension + h * (a31 * k1t + a32 * k2t), md0, ln, p1, p2, bt,
                               wi, mi, ri, a, b, t, k)
            k4t, k4m, _ = _rhs(s + c4 * h, tension + h * (a41 * k1t + a42 * k2t + a43 * k3t), md0, ln, p1,
                               p2, bt, wi, mi, ri, a, b, t, k)
            k5t, k5m, _ = _rhs(s + c5 * h, tension + h * (a51 * k1t + a52 * k2t + a53 * k3t + a54 * k4t),
                               md0, ln, p1, p2, bt, wi, mi, ri, a, b, t, k)
            k6t, k6m, _ = _rhs(s + h, tension + h * (a61 * k1t + a62 * k2t + a63 * k3t + a64 * k4t
                                                     + a65 * k5t), md0, ln, p1, p2, bt, wi, mi, ri, a, b, t, k)
            new_t = tension + h * (b1 * k1t + b3 * k3t + b4 * k4t + b5 * k5t + b6 * k6t)
            new_m = torque + h * (b1 * k1m + b3 * k3m + b4 * k4m + b5 * k5m + b6 * k6m)
            k7t, k7m, _ = _rhs(s + h, new_t, md0, ln, p1, p2, bt, wi, mi, ri, a, b, t, k)
            err_t = h * (e1 * k1t + e3 * k3t + e4 * k4t + e5 * k5t + e6 * k6t + e7 * k7t)
            err_m = h * (e1 * k1m + e3 * k3m + e4 * k4m + e5 * k5m + e6 * k6m + e7 * k7m)
            err = max(abs(err_t) / (atol_t + rtol * max(abs(tension), abs(new_t))),
                      abs(err_m) / (atol_m + rtol * max(abs(torque), abs(new_m))))
            if err <= 1.0:
                s += h
                tension, torque = new_t, new_m
                steps += 1
                factor = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err ** -0.2))
            else:
                factor = max(0.2, 0.9 * err ** -0.2)
            h *= factor
        out_tension[i] = tension
        out_torque[i] = torque
        out_normal[i] = _rhs(end, tension, md0, ln, p1, p2, bt, wi, mi, ri, a, b, t, k)[2]
    return steps


# ----------------------------------------------------------------------------- the string in the well


@dataclass(frozen=True)
class StringInWell:
    """The string with its bit at ``bit_depth`` (m MD) in the well: per piece from the top, the
    MD bounds, the course of the path, the buoyed weight (N/m), the wall friction and the contact
    radius (m). ``section`` is each piece's section index."""

    path: WellPath
    bit_depth: float
    s_top: np.ndarray
    s_bot: np.ndarray
    course: np.ndarray
    section: np.ndarray
    w: np.ndarray
    mu: np.ndarray
    r: np.ndarray


def place_string(config, path: WellPath, bit_depth: float, friction: float | None = None,
                 profile_step: float | None = None) -> StringInWell:
    """The config's string with its bit at ``bit_depth`` (the sections kept from the bit up, the
    top one cut at the surface), cut into pieces at stations, section ends, interval bottoms and,
    with ``profile_step`` (m), every profile_step. ``friction`` replaces every interval's."""
    sections = config.sections
    lengths = np.array([s.length for s in sections])
    # section ends measured up from the bit, then as MDs
    from_bit = np.concatenate([[0.0], np.cumsum(lengths[::-1])])
    ends = bit_depth - from_bit
    intervals = config.wellbore.intervals
    cuts = [0.0, bit_depth]
    cuts += [m for m in path.md if 0.0 < m < bit_depth]
    cuts += [e for e in ends if 0.0 < e < bit_depth]
    cuts += [iv.to_md for iv in intervals if 0.0 < iv.to_md < bit_depth]
    if profile_step:
        cuts += list(np.arange(profile_step, bit_depth, profile_step))
    cuts = np.unique(np.array(cuts, float))
    keep = np.concatenate([[True], np.diff(cuts) > 1e-9 * max(bit_depth, 1.0)])
    cuts = cuts[keep]
    s_top, s_bot = cuts[:-1], cuts[1:]
    mid = 0.5 * (s_top + s_bot)
    course = np.clip(np.searchsorted(path.md, mid, side="right") - 1, 0, len(path.md) - 2)
    # section index from the bit up: a piece above the top section's end belongs to section 0
    up = bit_depth - mid
    from_bottom = np.searchsorted(from_bit, up, side="right") - 1
    section = np.clip(len(sections) - 1 - from_bottom, 0, len(sections) - 1)
    w_sec = buoyed_weight_per_length(config)
    r_sec = np.array([0.5 * (s.tool_joint_diameter or s.outer_diameter) for s in sections])
    if friction is not None:
        mu = np.full(len(mid), float(friction))
    elif intervals:
        mu = np.array([iv.friction for iv in intervals])[interval_index(intervals, mid)]
    else:
        mu = np.full(len(mid), config.wellbore.contact.friction)
    return StringInWell(path, float(bit_depth), s_top, s_bot, course, section, w_sec[section], mu,
                        r_sec[section])


def integrate(placed: StringInWell, operation: str, tension_bit: float = 0.0,
              torque_bit: float = 0.0, rtol: float = RTOL):
    """(md at the piece tops and the bit, T (N), M (N m), N (N/m)) of one operation."""
    a, b = OPERATIONS[operation]
    path = placed.path
    k = placed.course
    n = len(placed.s_top)
    out_t, out_m, out_n = np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1)
    scale = float(np.max(np.abs(placed.w)) * placed.bit_depth + abs(tension_bit) + 1.0)
    soft_string(placed.s_top, placed.s_bot, path.md[k], np.diff(path.md)[k],
                np.ascontiguousarray(path.tangent_at_stations[k]),
                np.ascontiguousarray(path.tangent_at_stations[k + 1]), path.dogleg[k],
                placed.w, placed.mu, placed.r, a, b, float(tension_bit), float(torque_bit),
                rtol, scale, out_t, out_m, out_n)
    md = np.concatenate([placed.s_top, [placed.bit_depth]])
    return md, out_t, out_m, out_n


def breakaway_torque(config, bit_depth: float | None = None, rtol: float = RTOL) -> float:
    """The torque (N m) that starts the string at rest off bottom turning: the soft string's
    rotating torque μs Σ N r with each interval's static coefficient (static_friction; the
    kinetic one where none is given, and the wall's contact friction in a hole without
    intervals), the bit at ``bit_depth`` (default the string's length)."""
    path = path_of(config)
    depth = config.total_length if bit_depth is None else float(bit_depth)
    _check_depth(config, path, depth, "bit depth")
    placed = place_string(config, path, depth)
    intervals = config.wellbore.intervals
    if intervals:
        mid = 0.5 * (placed.s_top + placed.s_bot)
        static = np.array([iv.static_friction for iv in intervals])[interval_index(intervals, mid)]
        placed = dataclasses.replace(placed, mu=static)
    _, _, torque, _ = integrate(placed, "rotating_off_bottom", 0.0, 0.0, rtol)
    return float(torque[0])


def bit_torque(config) -> float:
    """Torque on bit (N m) of the config's bit law at its WOB and table speed."""
    law, params = pack_law(config.bit.friction.law, config.bit.friction.as_dict())
    tob, _ = torque_on_bit(law, params, float(config.bit.wob), float(config.top.omega), 0.0)
    return float(tob)


# ----------------------------------------------------------------------------- results

#: profile keys of TorqueDrag.to_dict()["profile"] and columns of torque_drag_profile.csv
PROFILE_COLUMNS = {
    "md_m": ("m", "measured depth"),
    "tension_n": ("N", "effective tension (negative: compression), per operation"),
    "torque_nm": ("N m", "torque in the string, per operation"),
    "side_force_n_per_m": ("N/m", "wall normal force per length of string, per operation"),
}


def _check_depth(config, path: WellPath, depth: float, name: str) -> None:
    if not 0.0 < depth <= path.total_depth * (1 + 1e-12):
        raise InputError(f"{name} {depth:g}: must be > 0 and <= the well's last station "
                         f"({path.total_depth:g} m)")


@dataclass
class TorqueDrag(Result):
    """Soft-string torque and drag of the config's string with the bit at ``bit_depth``.

    operations: {op: {"hook_load_n", "surface_torque_nm"}} of OPERATIONS; profile arrays along
    ``md`` (m) per operation: tension (N), torque (N m), side_force (N/m); broomstick: the
    optional Broomstick of the same well. summary() has no profile; write(dir) writes
    torque_drag.json, torque_drag_profile.csv, the figures and (with a broomstick)
    broomstick.csv; ``figure_files`` lists the PNGs it wrote (for the report page)."""

    config: object = field(repr=False)
    path: WellPath = field(repr=False)
    bit_depth: float
    md: np.ndarray = field(repr=False)
    tension: dict = field(repr=False)
    torque: dict = field(repr=False)
    side_force: dict = field(repr=False)
    operations: dict
    bit_torque_nm: float
    model: str = "soft"
    buckling: dict | None = None
    broomstick: object = None
    figure_files: list = field(default_factory=list)

    @property
    def columns(self):
        """{name: (unit, meaning)} of torque_drag_profile.csv: MD, then each quantity of
        PROFILE_COLUMNS per operation."""
        cols = {"md_m": PROFILE_COLUMNS["md_m"]}
        for q in ("tension_n", "torque_nm", "side_force_n_per_m"):
            unit, meaning = PROFILE_COLUMNS[q]
            for op in OPERATIONS:
                cols[f"{q}_{op}"] = (unit, meaning.replace("per operation", op.replace("_", " ")))
        return cols

    kind = "torque-drag"

    def report_spec(self) -> ReportSpec:
        """The report's torque & drag section: the case, the four operations, the buckling of
        the stiff string, the well's views (from `dsfem well` into the same folder) and the
        figures this write made."""
        def q(key, fmt=".1f", scale=1.0):
            return Part(key=key, fmt=fmt, scale=scale)

        case = Paragraph((Part(key="model", fmt=None), Part("-string model, bit at "),
                          q("bit_depth_m"), Part(" m MD (TVD "), q("tvd_bit_m"),
                          Part(" m), WOB "), q("wob_n", scale=1e-3),
                          Part(" kN, torque on bit "), q("bit_torque_nm", ".2f", 1e-3),
                          Part(" kN·m.")))
        operations = Table(("operation", "hook load (kN)", "surface torque (kN·m)",
                            "largest side force (N/m)"), "operations",
                           (q("operations.{item}.hook_load_n", scale=1e-3),
                            q("operations.{item}.surface_torque_nm", ".2f", 1e-3),
                            q("max_side_force_n_per_m.{item}", ".0f")))
        buckling = Paragraph((
            Part("Buckling of the string lying in the hole (stiff string, drilling): WOB "),
            q("buckling.wob_n", scale=1e-3), Part(" kN, starting at "), q("buckling.md_m", ".0f"),
            Part(" m MD in "), Part(key="buckling.section", fmt=None),
            Part("; compression there "), q("buckling.compression_n", scale=1e-3),
            Part(" kN against Dawson–Paslay "), q("buckling.dawson_paslay_n", scale=1e-3),
            Part(" kN and the curved-hole criterion "), q("buckling.curved_hole_n", scale=1e-3),
            Part(" kN"), Part(" (not resolved by the mesh: elements longer than the buckle's "
                              "half-wavelength)", unless="buckling.resolved"),
            Part(".")), when="buckling")
        figures = [("well_path.png", "The well path: plan view and vertical section."),
                   ("well_3d.png", "The well path in 3D.")]
        for name in (Path(f).name for f in self.figure_files):
            figures.append((name, "Broomstick chart: hook load against bit depth tripping out "
                                  "(pick-up) and in (slack-off) at each friction factor, and "
                                  "rotating off bottom." if "broomstick" in name else
                            "Effective tension, torque and side force along the string, per "
                            "operation."))
        return ReportSpec("torque-drag", "Torque and drag", "torque_drag.json", heading="title",
                          blocks=(case, operations, buckling), figures=tuple(figures))

    def summary(self) -> dict:
        """The operations, the model, the bit depth and the largest side force (no profile)."""
        return {
            "title": self.config.title,
            "model": self.model,
            "bit_depth_m": self.bit_depth,
            "tvd_bit_m": float(self.path.position(self.bit_depth)[0, 2]),
            "wob_n": self.config.bit.wob,
            "bit_torque_nm": self.bit_torque_nm,
            "operations": self.operations,
            "max_side_force_n_per_m": {op: float(np.max(v)) for op, v in self.side_force.items()},
            "buckling": self.buckling,
            "figures": [Path(f).name for f in self.figure_files],
        }

    def to_dict(self) -> dict:
        data = self.summary()
        data["profile"] = {
            "md_m": self.md.tolist(),
            "tension_n": {op: v.tolist() for op, v in self.tension.items()},
            "torque_nm": {op: v.tolist() for op, v in self.torque.items()},
            "side_force_n_per_m": {op: v.tolist() for op, v in self.side_force.items()},
        }
        if self.broomstick is not None:
            data["broomstick"] = self.broomstick.to_dict()
        return data

    def plot(self, ax=None, units: str = "si"):
        """Tension, torque and side force against MD for the four operations (three panels)."""
        plt = _pyplot()
        if ax is not None:
            axes = list(ax)
            fig = axes[0].figure
        else:
            fig = plt.figure(figsize=(12, 6), layout="constrained")
            axes = fig.subplots(1, 3, sharey=True)
        fl, ll = display_factor("length", units)
        ff, lf = display_factor("force", units)
        fm, lm = display_factor("torque", units)
        fn, ln = display_factor("force_per_length", units)
        depth = self.md * fl
        for op in OPERATIONS:
            axes[0].plot(self.tension[op] * ff, depth, label=op.replace("_", " "))
            if OPERATIONS[op][1]:
                axes[1].plot(self.torque[op] * fm, depth, label=op.replace("_", " "))
            axes[2].plot(self.side_force[op] * fn, depth, label=op.replace("_", " "))
        axes[0].axvline(0.0, color="0.6", lw=0.8)
        axes[0].set_xlabel(f"effective tension ({lf})")
        axes[0].set_ylabel(f"measured depth ({ll})")
        axes[1].set_xlabel(f"torque ({lm})")
        axes[2].set_xlabel(f"side force ({ln})")
        axes[0].legend(fontsize=8)
        axes[1].legend(fontsize=8)
        axes[0].invert_yaxis()
        fig.suptitle(f"{self.config.title}\n{self.model}-string torque and drag, bit at "
                     f"{self.bit_depth * fl:.0f} {ll} MD")
        return fig

    def figures(self, units: str = "si") -> dict:
        figs = {"torque_drag_profiles": self.plot(units=units)}
        if self.broomstick is not None:
            figs["broomstick"] = self.broomstick.plot(units=units)
        return figs

    def write(self, out_dir, units: str = "si") -> list[Path]:
        """torque_drag.json (to_dict), torque_drag_profile.csv (full precision, SI), the figures
        (in ``units``) and, with a broomstick, broomstick.csv."""
        out = output_dir(out_dir)
        header = list(self.columns)
        cols = [self.md] + [d[op] for d in (self.tension, self.torque, self.side_force)
                            for op in OPERATIONS]
        lines = [",".join(header)] + [",".join(repr(float(c[i])) for c in cols)
                                      for i in range(len(self.md))]
        (out / "torque_drag_profile.csv").write_text("\n".join(lines) + "\n")
        paths = [out / "torque_drag_profile.csv"]
        if self.broomstick is not None:
            paths.append(self.broomstick.write_csv(out / "broomstick.csv"))
        figs = [save(fig, out / f"{name}.png") for name, fig in self.figures(units).items()]
        self.figure_files = figs
        paths.insert(0, write_json(out / "torque_drag.json", self.to_dict()))
        return paths + figs


def torque_drag(config, bit_depth: float | None = None, friction: float | None = None,
                profile_step: float = PROFILE_STEP, rtol: float = RTOL, model: str = "soft",
                buckling: bool = True) -> TorqueDrag:
    """Torque and drag of the four operations with the bit at ``bit_depth`` (m MD; default the
    string's length): hook load, surface torque and the profiles along MD. model "soft": the
    soft string, profiles ``profile_step`` m apart plus every station, section end and interval
    bottom; "stiff": the finite-element string at rest in the curved hole
    (dsfem.model.stiff_string; its bit at the end of the string, profiles at its nodes; with
    ``buckling`` also the WOB at which the string lying in the hole buckles, where it starts and
    the closed-form criteria there)."""
    if model not in MODELS:
        raise InputError(f"model {model!r}: must be one of {', '.join(MODELS)}")
    if model == "stiff":
        return _stiff_torque_drag(config, bit_depth, friction, buckling)
    path = path_of(config)
    depth = config.total_length if bit_depth is None else float(bit_depth)
    _check_depth(config, path, depth, "bit depth")
    placed = place_string(config, path, depth, friction, profile_step)
    tob = bit_torque(config)
    ends = {"pick_up": (0.0, 0.0), "slack_off": (0.0, 0.0), "rotating_off_bottom": (0.0, 0.0),
            "drilling": (-config.bit.wob, tob)}
    tension, torque, side, ops = {}, {}, {}, {}
    md = None
    for op, (t_bit, m_bit) in ends.items():
        md, t, m, n = integrate(placed, op, t_bit, m_bit, rtol)
        tension[op], torque[op], side[op] = t, m, n
        ops[op] = {"hook_load_n": float(t[0]), "surface_torque_nm": float(m[0])}
    return TorqueDrag(config, path, depth, md, tension, torque, side, ops, tob)


def _stiff_torque_drag(config, bit_depth, friction, buckling: bool = True) -> TorqueDrag:
    path = path_of(config)
    if bit_depth is not None and abs(float(bit_depth) - config.total_length) > 1e-9 * config.total_length:
        raise InputError(f"bit depth {float(bit_depth):g}: the stiff string has its bit at the end "
                         f"of the string ({config.total_length:g} m)")
    setup = StiffSetup(config, path, friction)
    tob = bit_torque(config)
    tension, torque, side, ops = {}, {}, {}, {}
    for op in OPERATIONS:
        res = stiff_string(config, op, friction, tob, setup)
        tension[op], torque[op], side[op] = res.node_tension, res.torque, res.side_force_per_length
        ops[op] = {"hook_load_n": res.hook_load, "surface_torque_nm": res.surface_torque}
    crit = buckling_wob(config, setup) if buckling else None
    return TorqueDrag(config, path, config.total_length, setup.md.copy(), tension, torque, side, ops,
                      tob, model="stiff", buckling=crit)


# ----------------------------------------------------------------------------- broomstick

BROOMSTICK_OPERATIONS = ("pick_up", "slack_off", "rotating_off_bottom")


@dataclass
class Broomstick(Result):
    """Hook load (N) against bit depth (m MD) for pick-up, slack-off and rotating off bottom at
    each friction factor: hook_load[op] has shape (len(frictions), len(depths))."""

    title: str
    frictions: np.ndarray
    depths: np.ndarray
    hook_load: dict

    @property
    def columns(self):
        """{name: (unit, meaning)} of broomstick.csv: the bit depth, then the hook load of
        pick-up and slack-off at each friction factor and of rotating off bottom."""
        cols = {"bit_depth_m": ("m", "bit depth (MD)")}
        for op in BROOMSTICK_OPERATIONS:
            if op == "rotating_off_bottom":
                cols[f"hook_load_n_{op}"] = ("N", "hook load rotating off bottom (no axial friction)")
                continue
            for f in self.frictions:
                cols[f"hook_load_n_{op}_mu{f:g}"] = ("N", f"hook load, {op.replace('_', ' ')}, friction {f:g}")
        return cols

    def to_dict(self) -> dict:
        return {"frictions": self.frictions.tolist(), "bit_depth_m": self.depths.tolist(),
                "hook_load_n": {op: v.tolist() for op, v in self.hook_load.items()}}

    def write_csv(self, file) -> Path:
        header = list(self.columns)
        cols = [self.depths]
        for op in BROOMSTICK_OPERATIONS:
            for j in range(len(self.frictions)):
                if op == "rotating_off_bottom" and j:
                    continue  # no axial friction: the same at every factor
                cols.append(self.hook_load[op][j])
        lines = [",".join(header)] + [",".join(repr(float(c[i])) for c in cols)
                                      for i in range(len(self.depths))]
        Path(file).write_text("\n".join(lines) + "\n")
        return Path(file)

    def plot(self, ax=None, units: str = "si"):
        """The broomstick chart: hook load on the x axis, bit depth down the y axis."""
        plt = _pyplot()
        if ax is None:
            fig, ax = plt.subplots(figsize=(7, 7), layout="constrained")
        else:
            fig = ax.figure
        fl, ll = display_factor("length", units)
        ff, lf = display_factor("force", units)
        colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        for j, f in enumerate(self.frictions):
            c = colors[j % len(colors)]
            ax.plot(self.hook_load["pick_up"][j] * ff, self.depths * fl, "-", color=c,
                    label=f"μ = {f:g}: pick-up (—), slack-off (--)")
            ax.plot(self.hook_load["slack_off"][j] * ff, self.depths * fl, "--", color=c)
        ax.plot(self.hook_load["rotating_off_bottom"][0] * ff, self.depths * fl, "k:",
                label="rotating off bottom")
        ax.set_xlabel(f"hook load ({lf})")
        ax.set_ylabel(f"bit depth, MD ({ll})")
        ax.invert_yaxis()
        ax.legend(fontsize=8)
        ax.set_title(f"{self.title}\nbroomstick: soft-string hook load while tripping")
        return fig

    def figures(self, units: str = "si") -> dict:
        return {"broomstick": self.plot(units=units)}

    def write(self, out_dir, units: str = "si") -> list[Path]:
        """broomstick.csv (SI), broomstick.json (to_dict) and broomstick.png (in ``units``)."""
        out = output_dir(out_dir)
        return [self.write_csv(out / "broomstick.csv"), write_json(out / "broomstick.json", self.to_dict()),
                save(self.plot(units=units), out / "broomstick.png")]


def broomstick(config, frictions, depths, rtol: float = RTOL) -> Broomstick:
    """Hook load at each bit depth (m MD) and friction factor (the same on every interval) for
    pick-up, slack-off and rotating off bottom, tripping from the surface to each depth."""
    path = path_of(config)
    frictions = np.atleast_1d(np.asarray(frictions, float))
    depths = np.atleast_1d(np.asarray(depths, float))
    for d in depths:
        _check_depth(config, path, float(d), "--depths")
    loads = {op: np.zeros((len(frictions), len(depths))) for op in BROOMSTICK_OPERATIONS}
    for i, d in enumerate(depths):
        for j, f in enumerate(frictions):
            placed = place_string(config, path, float(d), float(f))
            for op in BROOMSTICK_OPERATIONS:
                if op == "rotating_off_bottom" and j:
                    loads[op][j, i] = loads[op][0, i]
                    continue
                loads[op][j, i] = integrate(placed, op, 0.0, 0.0, rtol)[1][0]
    return Broomstick(config.title, frictions, depths, loads)
