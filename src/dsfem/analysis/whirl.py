"""Lateral vibration of a node inside the hole: whirl and wall shocks (docs/theory/borehole.md).

    w = classify_whirl(t, v, w, clearance)          # -> Whirl(kind, frequency_hz, ...)
    s = shock_metrics(t, normal_force)              # contact fraction, impacts, peak force
    lateral_summary(model, hole, t, e, wall_forces(hole, e, ed), window_s)   # what simulate reports

Whirl from the full spectrum of the orbit. With z(t) = v(t) + i w(t) (v, w the lateral
displacements; +X along the string, the spin Ω > 0 turns from Y towards Z), a circular orbit
z = r e^{iωt} whirls forward (with the spin) when ω > 0 and backward when ω < 0: the two sides of
the spectrum of z separate the two senses, which the spectrum of v or w alone cannot. The mean
(the static offset, a string lying on the low side) is removed first.

Classification, over the window given:

- ``none``: the orbit's RMS radius about its mean is below NONE_FRACTION of the radial
  clearance (or NONE_ABSOLUTE metres without a wall): the node does not whirl;
- ``forward`` / ``backward``: the positive / negative side of the spectrum carries at least
  SENSE_SHARE of the orbit's energy: the node turns one way round the hole, steadily or not;
- ``chaotic``: neither sense dominates: the orbit reverses (a planar vibration is a forward and
  a backward circle of one size; impacts, mixed whirl).

``frequency_hz`` is the energy-weighted mean frequency of the dominant side, signed (+ forward,
− backward): for a circular orbit its frequency, for an ellipse that of its larger circle, and
for a whirl whose rate wanders (a collar rolling on the wall while the string's torsion
oscillates) its mean angular rate, ``Σ f |Z(f)|² / Σ |Z(f)|²`` being the mean of Im(z̄ ż)/(2π) over
the mean of ``|z|²``.

Decision: SENSE_SHARE = 0.8 (an orbit that turns one way with four fifths of its energy; the
cut-off is a convention, as in the full-spectrum plots of rotordynamics). The frequency
resolution is 1/window: a window of 20 s resolves 0.05 Hz.

Shocks from the normal force history N(t) of a node: ``contact_fraction`` (share of the time in
contact), ``max_contact_force_n``, ``impacts_per_s`` (onsets of contact, a rise from N = 0 to
N > 0, per second of window).

String-wide impacts (lateral_summary) count contact **patches**, not nodes: at each sample the
walled nodes in contact form patches (runs of neighbouring nodes), and a patch is an impact when
none of its nodes touched at the sample before. **Decision:** a span of collar that strikes the
wall touches at as many nodes as the mesh puts on it, so a count of nodal onsets grows with the
mesh by definition (measured on examples/bha_whirl.toml: 1.65 / 13.1 / 9.55 nodal onsets per s at
1x / 2x / 4x the elements); a patch is one blow whatever the mesh. A node at the edge of a patch
that flickers in and out of contact (a string lying on the wall, its lift-off point) belongs to
a patch that already touched and is not an impact. The samples are the output times (0.01 s by
default): a contact shorter than the output step can fall between them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from dsfem.errors import InputError
from dsfem.io.window import last_window

WHIRL_KINDS = ("none", "forward", "backward", "chaotic")
#: the orbit does not move if its RMS radius is below this share of the radial clearance
NONE_FRACTION = 1e-3
#: ... or below this (m) where the node has no wall
NONE_ABSOLUTE = 1e-6
#: share of the orbit's energy one side of the spectrum needs to decide the whirl's sense
SENSE_SHARE = 0.8
#: bins either side of the strongest line counted with it for ``dominant_share``
LINE_HALF_WIDTH = 2


@dataclass(frozen=True)
class Whirl:
    """The whirl of one node over a window: ``kind`` (one of WHIRL_KINDS), ``frequency_hz``
    (signed: + forward, − backward; 0 for ``none``; see the module doc), ``dominant_share``
    (energy share of the strongest line: near 1 for a steady whirl), ``forward_share`` (energy share of the positive side), ``rms_radius_m``
    (orbit about its mean)."""

    kind: str
    frequency_hz: float
    dominant_share: float
    forward_share: float
    rms_radius_m: float

    def to_dict(self) -> dict:
        return asdict(self)


def classify_whirl(t, v, w, clearance: float | None = None) -> Whirl:
    """Whirl of a node from its orbit (v, w) sampled at the uniform times t (s, m)."""
    t = np.asarray(t, float)
    z = np.asarray(v, float) + 1j * np.asarray(w, float)
    if t.ndim != 1 or t.shape != z.shape or t.size < 8:
        raise InputError("classify_whirl: t, v and w must be 1-D arrays of one length >= 8")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=0.0) or dt[0] <= 0:
        raise InputError("classify_whirl: t must be uniformly spaced and increasing")
    z = z - z.mean()
    rms = float(np.sqrt(np.mean(np.abs(z) ** 2)))
    small = NONE_ABSOLUTE if clearance is None or not np.isfinite(clearance) else NONE_FRACTION * clearance
    if rms <= small:
        return Whirl("none", 0.0, 0.0, 0.0, rms)
    # the sense and the mean rate from the plain spectrum (Parseval: its energy-weighted mean
    # frequency is the orbit's mean angular rate, with no window to weight the middle of the
    # record); the share of the strongest line with a Hann window, whose leakage stays within a
    # few bins of the line
    freq = np.fft.fftfreq(z.size, d=dt[0])
    power = np.abs(np.fft.fft(z)) ** 2
    forward = float(power[freq > 0].sum() / power.sum())
    side = freq > 0 if forward >= 0.5 else freq < 0
    f = float(np.sum(freq[side] * power[side]) / max(np.sum(power[side]), 1e-300))
    hann = np.abs(np.fft.fft(z * np.hanning(z.size))) ** 2
    k = int(np.argmax(hann))
    lo, hi = max(0, k - LINE_HALF_WIDTH), min(z.size, k + LINE_HALF_WIDTH + 1)
    share = float(hann[lo:hi].sum() / hann.sum())
    if forward >= SENSE_SHARE:
        kind = "forward"
    elif forward <= 1.0 - SENSE_SHARE:
        kind = "backward"
    else:
        kind = "chaotic"
    return Whirl(kind, f, share, forward, rms)


@dataclass(frozen=True)
class Shocks:
    """Wall contact of one node over a window: ``contact_fraction`` (0..1),
    ``max_contact_force_n`` (N), ``impacts_per_s`` (onsets of contact per second)."""

    contact_fraction: float
    max_contact_force_n: float
    impacts_per_s: float

    def to_dict(self) -> dict:
        return asdict(self)


def shock_metrics(t, normal_force) -> Shocks:
    """Contact metrics from a node's normal (side) force N(t) ≥ 0 at the times t."""
    t = np.asarray(t, float)
    n = np.asarray(normal_force, float)
    if t.ndim != 1 or t.shape != n.shape or t.size < 2:
        raise InputError("shock_metrics: t and normal_force must be 1-D arrays of one length >= 2")
    touching = n > 0.0
    onsets = int(np.count_nonzero(touching[1:] & ~touching[:-1]))
    span = float(t[-1] - t[0])
    return Shocks(float(np.mean(touching)), float(n.max(initial=0.0)),
                  onsets / span if span > 0 else 0.0)


def monitored_nodes(model, hole=None) -> tuple[int, ...]:
    """Paper node numbers whose lateral motion is summarised: ``[output] nodes`` if given, else
    the stabilizers' nodes and the lowest node that is free laterally (the bit end of the BHA;
    the bit itself is usually held)."""
    if model.config.output.nodes is not None:
        return tuple(model.config.output.nodes)
    nodes = [s.node for s in hole.stabilizers] if hole is not None else []
    free = [k for k in range(model.n_nodes) if not (model.fixed[k, 1] and model.fixed[k, 2])]
    if free and free[-1] + 1 not in nodes:
        nodes.append(free[-1] + 1)
    return tuple(sorted(nodes))


def wall_forces(hole, e, ed) -> np.ndarray:
    """(nt, nodes) normal force of the wall on every node at each state (NaN rows stay NaN)."""
    out = np.full((e.shape[0], hole.model.n_nodes), np.nan)
    done = np.isfinite(e[:, 0])
    out[done] = [hole.normal_force(x, xd) for x, xd in zip(e[done], ed[done])]
    return out


def lateral_summary(model, hole, t, e, forces, window_s: float) -> dict:
    """Per monitored node over the last window_s: whirl, its signed frequency and the wall
    shocks; plus the string-wide contact share. ``e``: (nt, n) free-DOF displacements,
    ``forces``: wall_forces (nt, nodes)."""
    t = np.asarray(t, float)
    done = np.isfinite(e[:, 0])
    t, e, forces = t[done], e[done], forces[done]
    keep = last_window(t, window_s)
    tw, ew, forces = t[keep], e[keep], forces[keep]
    nodes = {}
    for node in monitored_nodes(model, hole):
        k = node - 1
        dv, dw = hole.node_dofs[k, :2]
        v = ew[:, dv] if dv >= 0 else np.zeros(tw.size)
        w = ew[:, dw] if dw >= 0 else np.zeros(tw.size)
        clearance = float(hole.clearance[k]) if hole.active[k] else None
        if tw.size >= 8:
            whirl = classify_whirl(tw, v, w, clearance)
            kind, freq, rms = whirl.kind, whirl.frequency_hz, whirl.rms_radius_m
        else:  # a window too short to tell (a run of a few output steps)
            kind, freq, rms = None, None, None
        entry = {"node": node, "depth_m": float(model.mesh.node_x[k]),
                 "clearance_m": clearance, "whirl": kind, "whirl_frequency_hz": freq,
                 "orbit_rms_m": rms}
        entry.update(shock_metrics(tw, forces[:, k]).to_dict())
        nodes[str(node)] = entry
    touching = forces > 0.0
    return {
        "window_s": float(tw[-1] - tw[0]),
        # share of (walled node, time) pairs in contact, and the largest side force anywhere
        "contact_fraction": float(touching[:, hole.active].mean()) if hole.active.any() else 0.0,
        "max_contact_force_n": float(forces.max(initial=0.0)),
        "impacts_per_s": float(count_patch_impacts(touching[:, hole.active])
                               / max(tw[-1] - tw[0], 1e-300)),
        "nodes": nodes,
    }


def count_patch_impacts(touching) -> int:
    """Impacts in a (samples, nodes) contact history: contact patches (runs of neighbouring
    nodes in contact at one sample) none of whose nodes was in contact at the sample before
    (module doc). The nodes are the walled ones, in their order along the string."""
    touching = np.asarray(touching, bool)
    if touching.ndim != 2 or touching.shape[0] < 2:
        return 0
    count = 0
    for i in range(1, touching.shape[0]):
        now = touching[i]
        if not now.any():
            continue
        before = touching[i - 1]
        # starts and ends of the runs of True in `now`
        edges = np.diff(np.concatenate(([0], now.astype(np.int8), [0])))
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            if not before[a:b].any():
                count += 1
    return count
