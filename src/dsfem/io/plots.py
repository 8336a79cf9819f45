"""Figures: mode shapes, Campbell diagram, time responses, maps and generic helpers. No physics
lives here. Speeds carry rpm beside rad/s (a secondary axis), torque is in kN·m, WOB in kN.

Every function returns the matplotlib Figure; pass ``ax`` to draw into an existing axes instead.
Figures are drawn with the non-interactive Agg backend and never shown; ``save(fig, path)``
writes a PNG and closes the figure.

    fig = dsfem.modes(model, rpm=0).plot(count=6)      # -> plot_mode_shapes
    save(dsfem.campbell(model, [0, 60, 120]).plot(), "campbell.png")
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from dsfem.errors import InputError
from dsfem.io.window import last_window

__all__ = ["figure_and_axes", "save", "time_series_figure", "plot_mode_shapes", "plot_campbell",
           "plot_stick_slip", "plot_transient", "plot_stability", "plot_severity", "plot_envelopes",
           "plot_convergence", "stick_slip_panels", "transient_panels", "plot_borehole",
           "StickSlipData", "TransientData", "BoreholeData", "GrowthMap", "StabilityData",
           "SeverityData", "EnvelopeData", "MeshDofs", "ModeShapeData", "BranchLine",
           "CampbellData"]

DPI = 120
FAMILY_COLOR = {"axial": "tab:blue", "lateral": "tab:orange", "torsional": "tab:green"}
FAMILY_LINESTYLE = {"axial": "--", "lateral": "-", "torsional": ":"}
WHIRL_LINESTYLE = {"forward": "-", "backward": "--", None: "-"}
#: displacement component plotted for each family (lateral: see _lateral_deflection)
FAMILY_COMPONENT = {"axial": "u", "lateral": "v", "torsional": "phi"}
COMPONENT_LABEL = {"u": "u", "v": "v", "phi": "φ"}


def _pyplot():
    """pyplot on the Agg backend. An already imported pyplot keeps its backend: switching would
    close the figures of an interactive session, and nothing here calls show() anyway."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure_and_axes(ax=None, figsize: tuple[float, float] = (7.0, 5.0)):
    """(fig, ax): a new constrained-layout figure with one axes, or ``ax`` and its figure."""
    if ax is not None:
        return ax.figure, ax
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return fig, ax


def save(fig, path: str | Path) -> Path:
    """Write ``fig`` as a PNG at 120 dpi and close it. Returns the path.

    A figure on the Agg canvas (every figure dsfem draws, unless an interactive backend was
    chosen before) is laid out and drawn once, and its pixels written as they are: the same
    PNG that ``fig.savefig`` writes, without the extra layout pass savefig makes before it draws
    (a third of the time of a simple figure). Any other canvas goes through savefig."""
    path = Path(path)
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        if type(fig.canvas) is FigureCanvasAgg:
            import matplotlib.image

            fig.set_dpi(DPI)
            fig.canvas.draw()  # runs the layout engine first, then draws
            matplotlib.image.imsave(path, fig.canvas.buffer_rgba(), format="png",
                                    origin="upper", dpi=DPI)
        else:
            fig.savefig(path, dpi=DPI, format="png")
    finally:
        _pyplot().close(fig)
    return path


def time_series_figure(t, series: Mapping[str, np.ndarray], ylabel: str, title: str, *,
                       xlabel: str = "time (s)", ax=None):
    """One line per entry of ``series`` (label -> values sampled at ``t``) against time."""
    fig, ax = figure_and_axes(ax)
    t = np.asarray(t, dtype=float)
    for label, values in series.items():
        values = np.asarray(values)
        if values.shape != t.shape:
            raise InputError(f"series {label!r}: shape {values.shape} does not match t {t.shape}")
        ax.plot(t, values, label=label, linewidth=1.0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if series:
        ax.legend(loc="best", fontsize="small")
    return fig


# ----------------------------------------------------------------------------- mode shapes


def _real_shape(x: np.ndarray) -> np.ndarray:
    """A real picture of a (possibly complex) shape: rotate so the largest entry is real."""
    if not np.iscomplexobj(x):
        return x
    k = int(np.argmax(np.abs(x)))
    if x[k] == 0:
        return np.zeros(x.shape)
    return np.real(x * np.exp(-1j * np.angle(x[k])))


def _lateral_deflection(v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Lateral deflection per node.

    Complex shapes (Ω > 0): the orbit size sqrt(|v̂|² + |ŵ|²). The literal |v̂ + i ŵ| of the
    complex amplitudes is only the forward-whirl part and vanishes for a backward circular orbit.
    Real shapes (Ω = 0): v, or, when a degenerate pair came out of the solver rotated, the
    deflection along the principal direction of the (v, w) plane (which is v when w = 0).
    """
    if np.iscomplexobj(v) or np.iscomplexobj(w):
        return np.sqrt(np.abs(v) ** 2 + np.abs(w) ** 2)
    angle = 0.5 * np.arctan2(2.0 * np.dot(v, w), np.dot(v, v) - np.dot(w, w))
    return v * np.cos(angle) + w * np.sin(angle)


class MeshDofs(NamedTuple):
    """The mesh a mode shape lives on: ``node_x`` (N+1,) depth of each node (m), and per free
    DOF its coordinate name (``dof_names``, e.g. "v") and paper node number (``dof_node``)."""

    node_x: np.ndarray
    dof_names: np.ndarray
    dof_node: np.ndarray
    n_nodes: int


class ModeShapeData(NamedTuple):
    """What plot_mode_shapes draws: the table speed ``rpm``, per mode its frequency (Hz),
    family and whirl, the ``shapes`` (n, m) on the free DOFs and the ``mesh`` (MeshDofs)."""

    rpm: float
    frequencies_hz: np.ndarray
    families: Sequence[str]
    whirl: Sequence[str | None]
    shapes: np.ndarray
    mesh: MeshDofs


class BranchLine(NamedTuple):
    """One mode followed across the speeds of a Campbell diagram: family, whirl (lateral),
    number within them and frequencies_hz at each speed (NaN where it does not exist)."""

    family: str
    whirl: str | None
    number: int
    frequencies_hz: np.ndarray


class CampbellData(NamedTuple):
    """What plot_campbell draws: the speeds ``rpm`` (rev/min), the excitation ``orders``, the
    window's top ``fmax_hz``, the ``branches`` (BranchLine) and the ``crossings`` (critical
    speeds: dicts with rpm, frequency_hz, order, mode, family, whirl)."""

    rpm: np.ndarray
    orders: Sequence[float]
    fmax_hz: float
    branches: Sequence[BranchLine]
    crossings: Sequence[Mapping]


def _nodal(model: MeshDofs, shape: np.ndarray, name: str) -> np.ndarray:
    """Coordinate ``name`` of a free-DOF vector at every node, zero where it is fixed."""
    out = np.zeros(model.n_nodes, dtype=shape.dtype)
    pick = model.dof_names == name
    out[model.dof_node[pick] - 1] = shape[pick]
    return out


def _unit_max(x: np.ndarray) -> np.ndarray:
    """Scale to max |x| = 1 with the largest entry positive."""
    k = int(np.argmax(np.abs(x)))
    return x / x[k] if x[k] != 0 else x


def mode_component(result: ModeShapeData, index: int) -> tuple[str, np.ndarray]:
    """(component name, nodal values normalised to unit max) of mode ``index`` (0-based)."""
    model = result.mesh
    family = result.families[index]
    shape = result.shapes[:, index]
    if family == "lateral":
        values = _lateral_deflection(_nodal(model, shape, "v"), _nodal(model, shape, "w"))
        name = "|v, w|" if np.iscomplexobj(shape) else "v"
    else:
        name = FAMILY_COMPONENT[family]
        values = _real_shape(_nodal(model, shape, name))
        name = COMPONENT_LABEL[name]
    return name, _unit_max(values)


def _mode_label(k: int, frequency: float, family: str, whirl: str | None) -> str:
    kind = f"{family}, {whirl}" if whirl else family
    return f"mode {k}: {frequency:#.4g} Hz ({kind})"


def plot_mode_shapes(result: ModeShapeData, count: int = 6, ax=None):
    """Dominant displacement (axial u, lateral v, torsional φ) of the first ``count`` modes
    against depth, each normalised to unit maximum."""
    count = min(int(count), len(result.frequencies_hz))
    if count < 1:
        raise InputError(f"count = {count}: must be an integer >= 1")
    depth = np.asarray(result.mesh.node_x)
    fig, ax = figure_and_axes(ax, figsize=(6.0, 7.0))
    components = []
    for i in range(count):
        name, values = mode_component(result, i)
        components.append(name)
        family = result.families[i]
        ax.plot(values, depth, FAMILY_LINESTYLE.get(family, "-"), linewidth=1.2,
                label=_mode_label(i + 1, result.frequencies_hz[i], family, result.whirl[i]))
    ax.axvline(0.0, color="0.6", linewidth=0.6)
    ax.set_ylim(depth.max(), depth.min())  # depth increases downward
    ax.set_xlabel(f"normalised displacement ({', '.join(dict.fromkeys(components))})")
    ax.set_ylabel("depth below rotary table (m)")
    ax.set_title(f"Mode shapes at {result.rpm:g} rpm")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return fig


# ----------------------------------------------------------------------------- Campbell


def _category_label(family: str, whirl: str | None) -> str:
    return f"{family}, {whirl} whirl" if whirl else family


def _secondary_speed_axis(ax, primary: str, which: str = "y"):
    """A second axis in the other speed unit: rpm beside rad/s, or rad/s beside rpm."""
    to_rpm, to_rad = (lambda w: w * 30.0 / np.pi), (lambda n: n * np.pi / 30.0)
    functions = (to_rpm, to_rad) if primary == "rad/s" else (to_rad, to_rpm)
    other = "rev/min" if primary == "rad/s" else "rad/s"
    if which == "y":
        sec = ax.secondary_yaxis("right", functions=functions)
        sec.set_ylabel(other)
    else:
        sec = ax.secondary_xaxis("top", functions=functions)
        sec.set_xlabel(other)
    return sec


#: Campbell line width and draw order by family: the few torsional and axial modes on top of
#: the many lateral ones
CAMPBELL_WIDTH = {"axial": 2.2, "torsional": 2.2, "lateral": 0.8}
CAMPBELL_ZORDER = {"axial": 4, "torsional": 4, "lateral": 2}
CROSSING_MARKER = {"forward": "^", "backward": "v", None: "o"}


def _draw_campbell(ax, result, crossings, low, high, fmax, labels=True):
    """Branches, order lines and crossings of a CampbellData into ``ax``."""
    rpm = np.asarray(result.rpm, dtype=float)
    seen = set()
    for b in result.branches:
        category = (b.family, b.whirl if b.family == "lateral" else None)
        ax.plot(rpm, b.frequencies_hz, color=FAMILY_COLOR.get(b.family, "black"),
                linestyle=WHIRL_LINESTYLE.get(category[1], "-"), linewidth=CAMPBELL_WIDTH[b.family],
                alpha=0.6 if b.family == "lateral" else 1.0,
                zorder=CAMPBELL_ZORDER[b.family] + (0.5 if b.whirl == "backward" else 0),
                label=None if category in seen else _category_label(*category))
        if rpm.size == 1:  # one speed: the modes as points
            ax.plot(rpm, b.frequencies_hz, "o", color=FAMILY_COLOR.get(b.family, "black"))
        seen.add(category)
    speeds = np.array([low, high])
    for order in result.orders:
        f = order * speeds / 60.0
        ax.plot(speeds, f, color="black", linestyle="-.", linewidth=1.3, zorder=5)
        if labels:  # at the line's end, or where it leaves the window
            x_end = high if f[1] <= fmax else 60.0 * fmax / order
            ax.annotate(f"{order:g}×", (x_end, order * x_end / 60.0), xytext=(-4, 4),
                        textcoords="offset points", ha="right", va="bottom", fontsize=10,
                        fontweight="bold", zorder=7)
    placed = []  # label anchors in axes fractions: a label near the previous one goes above-left
    for c in crossings:
        lateral = c["family"] == "lateral"
        ax.plot(c["rpm"], c["frequency_hz"], CROSSING_MARKER[c["whirl"]],
                ms=4.5 if lateral else 8, mfc=FAMILY_COLOR[c["family"]] if lateral else "white",
                mec="black" if lateral else FAMILY_COLOR[c["family"]], mew=0.6 if lateral else 2.0,
                zorder=6)
        if not lateral and low <= c["rpm"] <= high and c["frequency_hz"] <= fmax:
            here = ((c["rpm"] - low) / (high - low), c["frequency_hz"] / fmax)
            near = any(abs(here[0] - p[0]) < 0.06 and abs(here[1] - p[1]) < 0.05 for p in placed)
            placed.append(here)
            ax.annotate(f"{c['mode']} {c['rpm']:.0f}", (c["rpm"], c["frequency_hz"]),
                        xytext=(-6, 5) if near else (5, -9), ha="right" if near else "left",
                        textcoords="offset points", fontsize=7.5,
                        color=FAMILY_COLOR[c["family"]], zorder=7, annotation_clip=True,
                        bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.8))
    ax.set_xlim(low, high)
    ax.set_ylim(0.0, fmax)
    ax.grid(True, alpha=0.3)


def plot_campbell(result: CampbellData, ax=None):
    """Campbell diagram (CampbellData): every mode branch of its frequency window against
    rotary speed, coloured by family, lateral forward whirl solid and backward dashed, the
    excitation orders f = order · rpm / 60 in black, each crossing (critical speed) marked and
    the torsional and axial ones labelled with mode and rpm. When lateral modes crowd the
    bottom, an inset enlarges the lowest torsional and axial crossings."""
    rpm = np.asarray(result.rpm, dtype=float)
    fig, ax = figure_and_axes(ax, figsize=(9.0, 6.5))
    low, high = float(rpm.min()), float(rpm.max())
    if high == low:
        low, high = 0.0, max(high, 1.0) * 1.1
    fmax = float(result.fmax_hz)
    crossings = list(result.crossings)
    _draw_campbell(ax, result, crossings, low, high, fmax)
    ax.plot([], [], "o", ms=8, mfc="white", mec="0.3", mew=2.0,
            label="critical speed (torsional/axial: mode, rpm)")
    ax.plot([], [], "^", ms=5, mfc="tab:orange", mec="black", mew=0.6, label="critical speed, lateral forward")
    ax.plot([], [], "v", ms=5, mfc="tab:orange", mec="black", mew=0.6, label="critical speed, lateral backward")
    ax.set_xlabel("rotary speed (rev/min)")
    ax.set_ylabel("frequency (Hz)")
    _secondary_speed_axis(ax, "rpm", which="x")
    count = {f: sum(b.family == f for b in result.branches) for f in ("torsional", "axial", "lateral")}
    ax.set_title(f"Campbell diagram: every mode below {fmax:.3g} Hz "
                 f"({count['torsional']} torsional, {count['axial']} axial, "
                 f"{count['lateral'] // 2} lateral pairs); {len(crossings)} critical speeds",
                 fontsize=10)
    split = _largest_whirl_split(result)
    if split is not None:
        ax.text(0.01, 0.99, f"forward and backward whirl of a lateral pair differ by at most "
                f"{split:.2g} Hz here:\nthe solid and dashed lines overlap",
                transform=ax.transAxes, va="top", fontsize=7.5, color="0.25",
                bbox=dict(fc="white", ec="0.8", alpha=0.9), zorder=8)
    _campbell_inset(ax, result, crossings, low, high, fmax)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=8, frameon=False)
    return fig


def _campbell_inset(ax, result, crossings, low, high, fmax):
    """Enlarge the corner below the second-lowest torsional/axial mode when more than a dozen
    lateral branches run through it (the lowest order line reaches its top at the inset's
    right edge)."""
    lowest = sorted(np.nanmin(b.frequencies_hz) for b in result.branches if b.family != "lateral")
    if not lowest:
        return None
    f_top = 1.2 * lowest[min(1, len(lowest) - 1)]
    crowd = sum(np.nanmin(b.frequencies_hz) < f_top for b in result.branches if b.family == "lateral")
    x_top = min(high, 60.0 * f_top / min(result.orders))
    if crowd < 12 or f_top > 0.5 * fmax or x_top - low < 0.05 * (high - low):
        return None
    inset = ax.inset_axes([0.06, 0.42, 0.34, 0.42])
    _draw_campbell(inset, result, crossings, low, x_top, f_top, labels=False)
    inset.tick_params(labelsize=7)
    inset.set_title("enlarged", fontsize=7.5, pad=2)
    ax.indicate_inset_zoom(inset, edgecolor="0.4")
    return inset


def _largest_whirl_split(result) -> float | None:
    pairs = {}
    for b in result.branches:
        if b.family == "lateral" and b.whirl:
            pairs.setdefault(b.number, {})[b.whirl] = b.frequencies_hz
    gaps = [np.nanmax(np.abs(p["forward"] - p["backward"])) for p in pairs.values() if len(p) == 2]
    return float(max(gaps)) if gaps else None


# ----------------------------------------------------------------------------- time responses


class StickSlipData(NamedTuple):
    """What the stick-slip figures draw: ``series`` {column: (nt,) array} (t_s, the table,
    bit and 200 m speeds in rad/s, tob_nm, bit_axial_m, bit_twist_rad and, with a top drive,
    motor_torque_nm and surface_torque_nm), ``window_s`` the metrics window (s) and
    ``controller`` the top drive's controller type (None for a rotary table)."""

    series: Mapping[str, np.ndarray]
    window_s: float = 20.0
    controller: str | None = None


class TransientData(NamedTuple):
    """What the transient figures draw: ``series`` (t_s, lateral_full_m, lateral_reduced<k>_m
    for each of ``reduced_modes``, axial_full_m, torsion_full_rad), the excitation ``case`` and
    the ``observe_node`` (paper numbering)."""

    series: Mapping[str, np.ndarray]
    case: str
    observe_node: int
    reduced_modes: Sequence[int] = ()


class BoreholeData(NamedTuple):
    """What the borehole figures draw: ``series`` (t_s, v_node<k>_m, w_node<k>_m,
    contact_force_node<k>_n) and ``lateral`` (analysis.whirl.lateral_summary: window_s and
    nodes {k: {node, depth_m, clearance_m, whirl, whirl_frequency_hz}})."""

    series: Mapping[str, np.ndarray]
    lateral: Mapping


def stick_slip_panels(data: StickSlipData) -> dict:
    """{name: draw(ax=None) -> Figure} of the stick-slip figures (plot_stick_slip), drawn only
    when called: a result's plot() draws its main one alone."""
    s = data.series
    t = s["t_s"]
    window = data.window_s
    last = last_window(t, window)

    def speed(series, title, time_mask=slice(None)):
        def draw(ax=None):
            fig = time_series_figure(t[time_mask], {k: v[time_mask] for k, v in series.items()},
                                     "angular speed (rad/s)", title, ax=ax)
            _secondary_speed_axis(fig.axes[0] if ax is None else ax, "rad/s")
            return fig
        return draw

    def phase_plane(ax=None):
        fig, ax = figure_and_axes(ax)
        ax.plot(s["bit_twist_rad"][last], s["bit_speed_rad_s"][last], linewidth=0.8)
        ax.set_xlabel("bit angle relative to the table (rad)")
        ax.set_ylabel("bit speed (rad/s)")
        _secondary_speed_axis(ax, "rad/s")
        ax.set_title(f"Phase plane of the bit, last {window:g} s (cf. Fig. 16)")
        ax.grid(True, alpha=0.3)
        return fig

    panels = {
        "fig12_table_speed": speed({"table": s["table_speed_rad_s"]},
                                   "Angular speed at the rotary table (cf. Fig. 12)"),
        "fig13_speed_200m_above_bit": speed(
            {"200 m above the bit": s["speed_200m_above_bit_rad_s"]},
            "Angular speed 200 m above the bit (cf. Fig. 13)"),
        "fig14_bit_speed": speed({"bit": s["bit_speed_rad_s"], "table": s["table_speed_rad_s"]},
                                 f"Bit speed, last {window:g} s (cf. Fig. 14)", last),
        "fig15_torque_on_bit": lambda ax=None: time_series_figure(
            t, {"TOB": s["tob_nm"] / 1e3}, "torque on bit (kN·m)", "Torque on bit (cf. Fig. 15)",
            ax=ax),
        "bit_axial_motion": lambda ax=None: time_series_figure(
            t, {"bit": 1e3 * s["bit_axial_m"]}, "axial displacement (mm)",
            "Axial bit motion about the static state", ax=ax),
        "fig16_phase_plane": phase_plane,
    }
    if "motor_torque_nm" in s:  # a top drive: what the controller does
        panels["top_drive"] = lambda ax=None: _top_drive_figure(data, ax)
    return panels


def _top_drive_figure(data: StickSlipData, ax=None):
    """Top-drive speed over the bit's, and motor, string and bit torques (two stacked axes;
    ``ax``: a pair of axes to draw into)."""
    s = data.series
    t = s["t_s"]
    if ax is None:
        fig, (a1, a2) = _pyplot().subplots(2, 1, sharex=True, figsize=(7.0, 6.0), layout="constrained")
    else:
        a1, a2 = ax
        fig = a1.figure
    a1.plot(t, s["table_speed_rad_s"], label="top drive", linewidth=0.9)
    a1.plot(t, s["bit_speed_rad_s"], label="bit", linewidth=0.7, alpha=0.8)
    a1.set_ylabel("angular speed (rad/s)")
    _secondary_speed_axis(a1, "rad/s")
    a1.legend(fontsize=8)
    a2.plot(t, s["motor_torque_nm"] / 1e3, label="motor", linewidth=0.9)
    a2.plot(t, s["surface_torque_nm"] / 1e3, label="string at the top", linewidth=0.7)
    a2.plot(t, s["tob_nm"] / 1e3, label="on bit", linewidth=0.7, alpha=0.8)
    a2.set_ylabel("torque (kN·m)")
    a2.set_xlabel("time (s)")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    controller = data.controller
    a1.set_title("Top drive" + (f": {controller.replace('_', ' ')} control" if controller else ""))
    return fig


def plot_stick_slip(data: StickSlipData) -> dict:
    """Analogues of the paper's Figs 12-16 plus the axial bit motion: {name: Figure}."""
    return {name: draw() for name, draw in stick_slip_panels(data).items()}


def transient_panels(data: TransientData) -> dict:
    """{name: draw(ax=None) -> Figure} of the transient figures (plot_transient)."""
    s = data.series
    t = s["t_s"]
    node = data.observe_node
    case = data.case
    lateral = {"full order": 1e3 * s["lateral_full_m"]}
    for k in data.reduced_modes:
        lateral[f"reduced, {k} modes"] = 1e3 * s[f"lateral_reduced{k}_m"]
    return {
        "lateral_node": lambda ax=None: time_series_figure(
            t, lateral, f"lateral displacement v at node {node} (mm)",
            f"Transient lateral response at node {node}: {case} (cf. Figs 3-5)", ax=ax),
        "axial_response": lambda ax=None: time_series_figure(
            t, {"full order": 1e6 * s["axial_full_m"]}, "axial bit displacement (µm)",
            f"Axial response to lateral {case} (cf. Figs 6-8)", ax=ax),
        "torsional_response": lambda ax=None: time_series_figure(
            t, {"full order": 1e6 * s["torsion_full_rad"]}, "bit twist φ (µrad)",
            f"Torsional response to lateral {case} (cf. Figs 9-11)", ax=ax),
    }


def plot_transient(data: TransientData) -> dict:
    """Lateral response at the observed node, full vs each reduced model (cf. Figs 3-5), and
    the axial and torsional responses caused by the lateral excitation (cf. Figs 6-11).
    Returns {name: Figure}."""
    return {name: draw() for name, draw in transient_panels(data).items()}


class GrowthMap(NamedTuple):
    """A growth-rate map: ``wob`` (nw,) N, ``rpm`` (nr,) rev/min, ``growth_rate`` (nw, nr) 1/s
    (> 0: unstable; NaN where buckled)."""

    wob: np.ndarray
    rpm: np.ndarray
    growth_rate: np.ndarray


class StabilityData(NamedTuple):
    """What plot_stability draws: the GrowthMap's arrays, the ``controller`` name and the
    string's ``buckling_wob`` (N; inf if it does not buckle)."""

    wob: np.ndarray
    rpm: np.ndarray
    growth_rate: np.ndarray
    controller: str
    buckling_wob: float = np.inf


class SeverityData(NamedTuple):
    """What plot_severity draws: the grid (``wob`` N, ``rpm`` rev/min), per point ``ssi``,
    ``stick_fraction`` and ``status`` ("ok", "error", "buckled"), the ``controller``, the
    ``buckling_wob`` (N), the linear ``boundary`` (a GrowthMap) and whether the linear map is
    stable everywhere (``linearly_stable``)."""

    wob: np.ndarray
    rpm: np.ndarray
    ssi: np.ndarray
    stick_fraction: np.ndarray
    status: np.ndarray
    controller: str
    buckling_wob: float
    boundary: GrowthMap
    linearly_stable: bool


class EnvelopeData(NamedTuple):
    """What plot_envelopes draws: per controller (``curves``: {name: (rpm, envelope_wob_n,
    recommended point {"rpm", "wob_n"} or None)}), the ``buckling_wob`` (N), the grid's largest
    WOB ``wob_max`` (N) and the criterion's ``ssi_max``."""

    curves: Mapping[str, tuple]
    buckling_wob: float
    wob_min: float
    wob_max: float
    ssi_max: float


def plot_stability(data: StabilityData, ax=None):
    """Growth rate of the least stable torsional mode over WOB x rpm, with the boundary."""
    fig, ax = figure_and_axes(ax)
    result = data
    W, R = np.meshgrid(result.rpm, result.wob / 1e3)
    g = result.growth_rate
    lim = (float(np.nanmax(np.abs(g))) if np.isfinite(g).any() else 0.0) or 1.0
    mesh = ax.pcolormesh(W, R, np.ma.masked_invalid(g), cmap="RdBu_r", vmin=-lim, vmax=lim,
                         shading="auto")
    fig.colorbar(mesh, ax=ax, label="growth rate of the least stable mode (1/s)")
    _stability_boundary(ax, GrowthMap(data.wob, data.rpm, data.growth_rate), linestyle="-")
    _buckling_line(ax, data.buckling_wob, data.wob)
    ax.set_xlabel("rotary speed (rpm)")
    ax.set_ylabel("weight on bit W0 (kN)")
    ax.set_title(f"Linear stability of steady drilling, {result.controller.replace('_', ' ')}\n"
                 "(red: unstable, black: boundary)")
    return fig


def _buckling_line(ax, buckling_wob: float, wob) -> None:
    """The buckling WOB as a horizontal line (kN) when it lies in the plotted range: past it
    the string has no valid state (docs/theory/borehole.md)."""
    if np.isfinite(buckling_wob) and np.min(wob) <= buckling_wob <= np.max(wob) * 1.08:
        ax.axhline(buckling_wob / 1e3, color="tab:orange", lw=2.0, ls=":",
                   label=f"buckling WOB {buckling_wob / 1e3:.1f} kN")


def _stability_boundary(ax, stab: GrowthMap, label: str = "linear stability boundary",
                        linestyle: str = "--"):
    """Contour growth rate = 0 of a GrowthMap (rpm on x, kN on y), if it crosses zero."""
    g = stab.growth_rate
    if (g.shape[0] > 1 and g.shape[1] > 1 and np.isfinite(g).any()
            and np.nanmin(g) < 0 < np.nanmax(g)):
        R, W = np.meshgrid(stab.rpm, stab.wob / 1e3)
        ax.contour(R, W, g, levels=[0.0], colors="k", linewidths=2.0, linestyles=linestyle)
        ax.plot([], [], color="k", ls=linestyle, lw=2.0, label=label)
        return True
    return False


def plot_severity(res: SeverityData, ax=None):
    """SSI of each simulated point over WOB x rpm, failed points crossed, stick-slip points
    ringed, with the linear stability boundary of the same controller dashed."""
    fig, ax = figure_and_axes(ax)
    R, W = np.meshgrid(res.rpm, res.wob / 1e3)
    ssi = np.ma.masked_invalid(res.ssi)
    mesh = ax.pcolormesh(R, W, ssi, cmap="magma_r", vmin=0.0,
                         vmax=max(1.0, float(np.nanmax(res.ssi)) if np.isfinite(res.ssi).any() else 1.0),
                         shading="auto")
    fig.colorbar(mesh, ax=ax, label="SSI = (ω_max − ω_min) / (2 ω_mean)")
    stick = np.nan_to_num(res.stick_fraction) > 0
    if stick.any():
        ax.plot(R[stick], W[stick], "o", mfc="none", mec="tab:cyan", ms=9, label="bit sticks")
    bad = res.status == "error"
    if bad.any():
        ax.plot(R[bad], W[bad], "x", color="tab:red", ms=9, label="simulation failed")
    buckled = res.status == "buckled"
    if buckled.any():
        ax.plot(R[buckled], W[buckled], "s", mfc="none", mec="tab:orange", ms=9,
                label="buckled (outside the model)")
    _buckling_line(ax, res.buckling_wob, res.wob)
    if not _stability_boundary(ax, res.boundary):
        state = "stable" if res.linearly_stable else "unstable"
        ax.plot([], [], " ", label=f"linearly {state} everywhere")
    ax.set_xlabel("rotary speed (rpm)")
    ax.set_ylabel("weight on bit W0 (kN)")
    ax.set_title(f"Stick-slip severity, {res.controller.replace('_', ' ')}")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, fontsize=8, frameon=False)
    return fig


def plot_envelopes(data: EnvelopeData, ax=None):
    """Stick-slip envelopes (largest stick-slip-free WOB at each rpm) per controller, with the
    recommended operating points."""
    fig, ax = figure_and_axes(ax)
    colors = ["tab:gray", "tab:blue", "tab:green", "tab:purple", "tab:orange"]
    for k, (name, (rpm, env, b)) in enumerate(data.curves.items()):
        c = colors[k % len(colors)]
        ax.plot(rpm, env / 1e3, "-o", color=c, label=f"{name.replace('_', ' ')}")
        if b is not None:
            ax.plot(b["rpm"], b["wob_n"] / 1e3, "*", color=c, ms=22 - 4 * k, mec="k", zorder=3 + k)
    ax.plot([], [], "*", color="w", mec="k", ms=12, label="recommended (max WOB x RPM)")
    _buckling_line(ax, data.buckling_wob, np.array([data.wob_min, data.wob_max]))
    ax.set_xlabel("rotary speed (rpm)")
    ax.set_ylabel("largest WOB free of stick-slip (kN)")
    ax.set_ylim(0, data.wob_max / 1e3 * 1.08)
    ax.set_title(f"Stick-slip envelopes (free: no sticking and SSI < {data.ssi_max:g})")
    ax.legend(fontsize=8)
    return fig


def plot_convergence(levels, metrics, ax=None):
    """Mesh convergence: each metric of the level rows (dicts with ``dof`` and the metric keys)
    relative to its value at the finest level, against the number of DOF."""
    fig, ax = figure_and_axes(ax)
    dof = np.array([r["dof"] for r in levels], dtype=float)
    for key in metrics:
        v = np.array([np.nan if r.get(key) is None else r[key] for r in levels], dtype=float)
        ref = v[-1] if v.size else np.nan
        if not np.isfinite(ref) or ref == 0:
            continue
        ax.plot(dof, v / ref, "o-", label=key)
    ax.axhline(1.0, color="0.6", linewidth=0.8)
    ax.set_xscale("log", base=2)
    ax.set_xlabel("degrees of freedom")
    ax.set_ylabel("metric / its value at the finest level")
    ax.set_title("Mesh convergence of the stick-slip metrics")
    ax.grid(True, alpha=0.3)
    if ax.lines[1:]:
        ax.legend(loc="best", fontsize="small")
    return fig


class StickingData(NamedTuple):
    """What plot_sticking draws: ``series`` (t_s, surface_torque_nm, bit_speed_rad_s,
    table_speed_rad_s), ``sticking`` {"md_m": (m,) node depths, "speed_rad_s": (nt, m) their
    angular speeds} (dsfem.analysis.stickslip.sticking_map) and the stick ``threshold`` (rad/s)."""

    series: Mapping[str, np.ndarray]
    sticking: Mapping[str, np.ndarray]
    threshold: float


def plot_sticking(data: StickingData):
    """Where along the string it sticks: a map of depth along the string against time, dark
    where a node's absolute angular speed is below the stick threshold (stuck) and light where
    it slides, over the surface torque and the bit speed against time."""
    s = data.series
    t = s["t_s"]
    md = data.sticking["md_m"]
    speed = data.sticking["speed_rad_s"]
    threshold = data.threshold
    done = np.isfinite(speed[:, 0])
    stuck = (np.abs(speed[done]) < threshold).astype(float)
    plt = _pyplot()
    fig, (a0, a1, a2) = plt.subplots(3, 1, sharex=True, figsize=(7.0, 8.0), layout="constrained",
                                     height_ratios=(2, 1, 1))
    a0.pcolormesh(t[done], md, stuck.T, cmap="Greys", vmin=0.0, vmax=1.0, shading="nearest",
                  rasterized=True)
    a0.invert_yaxis()
    a0.set_ylabel("depth along the string (m)")
    a0.set_title(f"Stuck (dark: |ω| < {threshold:g} rad/s) or sliding along the string")
    a1.plot(t, s["surface_torque_nm"] / 1e3, linewidth=0.8)
    a1.set_ylabel("surface torque (kN·m)")
    a2.plot(t, s["bit_speed_rad_s"], label="bit", linewidth=0.8)
    a2.plot(t, s["table_speed_rad_s"], label="top", linewidth=0.8, alpha=0.8)
    a2.set_ylabel("angular speed (rad/s)")
    a2.set_xlabel("time (s)")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    return fig


def plot_borehole(data: BoreholeData) -> dict:
    """{name: Figure} of a stick-slip run in a borehole: the orbits of the monitored nodes over
    the metrics window inside their hole circle (clearance; the low side is +v), and their
    wall contact forces against time. ``data.lateral`` (analysis.whirl.lateral_summary) names
    the nodes; the series hold v_node<k>_m, w_node<k>_m and contact_force_node<k>_n."""
    s = data.series
    t = s["t_s"]
    lat = data.lateral
    last = last_window(t, lat["window_s"])
    nodes = list(lat["nodes"].values())
    plt = _pyplot()
    cols = min(3, len(nodes))
    rows = -(-len(nodes) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.6 * rows), layout="constrained",
                             squeeze=False)
    for ax, entry in zip(axes.flat, nodes):
        k = entry["node"]
        v, w = 1e3 * s[f"v_node{k}_m"][last], 1e3 * s[f"w_node{k}_m"][last]
        ax.plot(w, v, linewidth=0.6)
        if entry["clearance_m"] is not None:
            a = np.linspace(0.0, 2 * np.pi, 361)
            rc = 1e3 * entry["clearance_m"]
            ax.plot(rc * np.cos(a), rc * np.sin(a), color="k", linewidth=1.0, label="clearance")
        ax.set_aspect("equal")
        ax.set_xlabel("w (mm)")
        ax.set_ylabel("v (mm, +: low side)")
        ax.set_title(f"node {k}, {entry['depth_m']:.0f} m: {entry['whirl'] or 'not classified'}"
                     + (f" {entry['whirl_frequency_hz']:+.2f} Hz"
                        if entry["whirl"] not in (None, "none") else ""), fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(nodes):]:
        ax.set_visible(False)
    fig.suptitle(f"Orbits in the hole, last {lat['window_s']:g} s")
    series = {f"node {e['node']}": s[f"contact_force_node{e['node']}_n"] / 1e3 for e in nodes}
    force = time_series_figure(t, series, "wall contact force (kN)",
                               "Wall contact force at the monitored nodes")
    return {"orbits": fig, "contact_force": force}


# ----------------------------------------------------------------------------- regenerative bit maps
# (dsfem.analysis.rock_severity: the [bit.rock] sweep over ROP or WOB x rpm)


class RockSeverityData(NamedTuple):
    """What plot_rock_severity draws: ``axis`` ("rop_m_per_h" or "wob_n"), the grid (``values``
    in m/h or N, ``rpm`` rev/min), per point ``ssi``, ``stick_fraction``, ``bounce_fraction``
    and ``status``, the ``controller``, the ``law`` (a title) and ``growth`` (axis values, rpm,
    growth rate 1/s of the delay system, or None: no linear map)."""

    axis: str
    values: np.ndarray
    rpm: np.ndarray
    ssi: np.ndarray
    stick_fraction: np.ndarray
    bounce_fraction: np.ndarray
    status: np.ndarray
    controller: str
    law: str
    growth: tuple | None


class RockEnvelopeData(NamedTuple):
    """What plot_rock_envelopes draws: ``axis``, per controller ``curves`` ({name: (rpm,
    envelope in the axis unit, recommended point or None)}), the grid's ``lowest`` and
    ``highest`` axis values and the criterion's ``ssi_max``."""

    axis: str
    curves: Mapping[str, tuple]
    lowest: float
    highest: float
    ssi_max: float


def _rock_scale(axis: str) -> tuple[float, str]:
    """(scale to the plotted unit, label) of a regenerative map's axis."""
    if axis == "wob_n":
        return 1e-3, "weight on bit W0 (kN)"
    return 1.0, "rate of penetration (m/h)"


def _ssi_top(*maps) -> float:
    """The top of an SSI colour scale: 1, or the largest SSI of the maps."""
    finite = [float(np.nanmax(m)) for m in maps if np.isfinite(m).any()]
    return max([1.0, *finite])


def _rock_panel(ax, data: RockSeverityData, what: str, fig, top: float | None = None) -> None:
    scale, label = _rock_scale(data.axis)
    R, V = np.meshgrid(data.rpm, data.values * scale)
    if what == "ssi":
        z, cmap, bar = data.ssi, "magma_r", "SSI = (ω_max − ω_min) / (2 ω_mean)"
        top = _ssi_top(z) if top is None else top
    else:
        z, cmap, bar, top = data.bounce_fraction, "Blues", "share of time off the rock", 1.0
    mesh = ax.pcolormesh(R, V, np.ma.masked_invalid(z), cmap=cmap, vmin=0.0, vmax=top,
                         shading="auto")
    fig.colorbar(mesh, ax=ax, label=bar)
    stick = np.nan_to_num(data.stick_fraction) > 0
    if stick.any():
        ax.plot(R[stick], V[stick], "o", mfc="none", mec="tab:cyan", ms=9, label="bit sticks")
    bounce = np.nan_to_num(data.bounce_fraction) > 0
    if bounce.any() and what == "ssi":
        ax.plot(R[bounce], V[bounce], "^", mfc="none", mec="tab:green", ms=7, label="bit bounce")
    bad = data.status == "error"
    if bad.any():
        ax.plot(R[bad], V[bad], "x", color="tab:red", ms=9, label="simulation failed")
    buckled = data.status == "buckled"
    if buckled.any():
        ax.plot(R[buckled], V[buckled], "s", mfc="none", mec="tab:orange", ms=9,
                label="buckled (outside the model)")
    if data.growth is not None:
        values, rpm, g = data.growth
        if g.shape[0] > 1 and g.shape[1] > 1 and np.isfinite(g).any() and np.nanmin(g) < 0 < np.nanmax(g):
            Rg, Vg = np.meshgrid(rpm, np.asarray(values) * scale)
            ax.contour(Rg, Vg, g, levels=[0.0], colors="k", linewidths=2.0, linestyles="--")
            ax.plot([], [], color="k", ls="--", lw=2.0, label="delay system: stability boundary")
        elif np.isfinite(g).any():
            state = "unstable" if np.nanmax(g) > 0 else "stable"
            ax.plot([], [], " ", label=f"delay system: linearly {state} everywhere")
    ax.set_xlabel("rotary speed (rpm)")
    ax.set_ylabel(label)
    if ax.lines:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, fontsize=8,
                  frameon=False)


def plot_rock_severity(data: RockSeverityData, ax=None):
    """SSI (left) and the share of time the bit is off the rock (right) over the axis x rpm,
    stick-slip points ringed, bit-bounce points marked, with the delay system's stability
    boundary dashed. With ``ax`` only the SSI panel is drawn into it."""
    if ax is not None:
        fig = ax.figure
        _rock_panel(ax, data, "ssi", fig)
        return fig
    fig, (a0, a1) = _pyplot().subplots(1, 2, figsize=(12.0, 5.2), layout="constrained")
    _rock_panel(a0, data, "ssi", fig)
    _rock_panel(a1, data, "bounce", fig)
    ctl = data.controller.replace("_", " ")
    a0.set_title(f"Stick-slip severity, {data.law}, {ctl}")
    a1.set_title(f"Bit bounce, {data.law}, {ctl}")
    return fig


def plot_law_comparison(first: RockSeverityData, second: RockSeverityData):
    """The SSI maps of two bit laws at the same points, side by side on the same axes."""
    fig, axes = _pyplot().subplots(1, 2, figsize=(12.0, 5.2), layout="constrained", sharey=True)
    top = _ssi_top(first.ssi, second.ssi)  # one colour scale for both
    for ax, data in zip(axes, (first, second)):
        _rock_panel(ax, data, "ssi", fig, top)
        ax.set_title(f"{data.law}, {data.controller.replace('_', ' ')}")
    fig.suptitle("The same string, speed and weight on bit with each bit law")
    return fig


def plot_rock_envelopes(data: RockEnvelopeData, ax=None):
    """Per controller the largest axis value free of stick-slip and bit bounce at each rpm,
    with the recommended points (the largest rate of penetration inside the envelope)."""
    fig, ax = figure_and_axes(ax)
    scale, label = _rock_scale(data.axis)
    colors = ["tab:gray", "tab:blue", "tab:green", "tab:purple", "tab:orange"]
    for k, (name, (rpm, env, b)) in enumerate(data.curves.items()):
        c = colors[k % len(colors)]
        ax.plot(rpm, np.asarray(env) * scale, "-o", color=c, label=name.replace("_", " "))
        if b is not None:
            ax.plot(b["rpm"], b[data.axis] * scale, "*", color=c, ms=22 - 4 * k, mec="k",
                    zorder=3 + k)
    ax.plot([], [], "*", color="w", mec="k", ms=12, label="recommended (largest ROP)")
    ax.set_xlabel("rotary speed (rpm)")
    ax.set_ylabel(f"largest {label} free of stick-slip and bit bounce")
    ax.set_ylim(0, data.highest * scale * 1.08)
    ax.set_title(f"Regenerative bit: envelopes (free: no sticking, no bounce, SSI < {data.ssi_max:g})")
    ax.legend(fontsize=8)
    return fig
