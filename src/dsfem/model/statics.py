"""Static state of the string at rest, with or without a borehole wall (docs/theory/borehole.md).

    state = dsfem.model.statics.static_state(model)      # at the config's W0
    state.to_dict()["profile"]["side_force_n_per_m"]
    state.plot()

The string is at rest (no rotation): u and φ keep the static equilibrium of the model (the
prestress balances the axial gravity g cos α and W0 exactly, and regularised wall friction carries
nothing at zero sliding speed), so the unknowns that move are the lateral ones. Equilibrium
minimises the total potential

    Π(x) = ½ xᵀ K(W) x − λ f_latᵀ x + Σ_nodes E_contact(x),     K(W) = Ke + Kg(tension at W)

(K banded; f_lat the consistent load of w sin α towards the low side; E_contact the penalty
energy of the generated contact law). Π is convex while K(W) is positive definite, so Newton with
a backtracking line search on Π converges from the hanging string; past buckling the straight
state is a saddle, and the solver steps along the direction of negative curvature (the lowest
eigenvector of the tangent) until the string settles into the hole.

Load continuation from the hanging string: the lateral load λ from 0 to 1, then W from 0 to W0.
The buckling WOB is the W at which the tangent K − ∂Q/∂x of the equilibrium continued from the
hanging string first loses positive definiteness (bisection on a band Cholesky): without a wall
the first buckling WOB of the free string, in an inclined hole the WOB at which the string lying
on the low side buckles sinusoidally (Dawson & Paslay), in a vertical hole again the free value
(the hanging string does not touch the wall before it buckles).

Not modelled here: axial wall friction (drag) on the hook load, the nonlinear axial-bending
coupling (second order in the lateral deflection, small against the clearance), rotation.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.linalg import solve_banded
from scipy.linalg import eig_banded

from dsfem.errors import InputError, StaticsError  # noqa: F401  (StaticsError raised here)
from dsfem.model import assembly
from dsfem.model.borehole import Borehole
from dsfem.model.drillstring import Model, first_unstable
from dsfem.model.borehole import buoyed_weight_per_length
from dsfem.io.plots import _pyplot
from dsfem.io.results import Result, output_dir, write_json

#: Newton stops when the largest residual is below this share of the largest nodal weight
FORCE_RTOL = 1e-9
#: relative accuracy of the buckling WOB
BUCKLING_RTOL = 1e-5
MAX_NEWTON = 200
#: Newton iterations allowed per continuation step before the step is cut
STEP_NEWTON = 40


#: a lateral position this many clearances off the axis means Newton has left the hole
DIVERGED_CLEARANCES = 100.0
#: the WOB continuation gives up when its step falls below this share of the target WOB
MIN_WOB_STEP = 1e-3


@dataclass
class _System:
    model: Model
    hole: Borehole
    k_base: np.ndarray      # K at the config's W0 (band)
    k_unit: np.ndarray      # Kg of a unit uniform tension (band): K(W) = k_base − (W − W0) k_unit
    f_lat: np.ndarray
    scale: np.ndarray       # diag(Ke): the shift of a modified Newton step
    force_tol: float

    def stiffness(self, wob: float) -> np.ndarray:
        return self.k_base - (wob - self.model.config.bit.applied_wob) * self.k_unit


def _system(model: Model) -> _System:
    hole = Borehole(model, omega=0.0)  # at rest: the wall's sliding speed is zero
    k_unit = model.geometric_stiffness_unit_band
    p = model.half_bandwidth
    scale = np.abs(model.band("stiffness_elastic")[p]).copy()
    lengths = np.diff(model.mesh.node_x)
    w = buoyed_weight_per_length(model.config)[model.mesh.element_section]
    weight = float(np.max(np.abs(w) * lengths)) if len(lengths) else 1.0
    tol = FORCE_RTOL * max(weight, abs(model.config.bit.applied_wob), 1.0)
    k_base = model.stiffness_band.copy()
    if model.has_top_drive:  # the string may turn as a whole: hold that rotation (at rest)
        k_unit = k_unit.copy()
        assembly.hold_dof(k_base, p, model.top_torsion_dof)
        assembly.hold_dof(k_unit, p, model.top_torsion_dof, diagonal=0.0)
    if model.top_axial_dof >= 0:  # a constant hook load: hold the axial drift (at rest)
        k_unit = k_unit.copy()
        assembly.hold_dof(k_base, p, model.top_axial_dof)
        assembly.hold_dof(k_unit, p, model.top_axial_dof, diagonal=0.0)
    return _System(model, hole, k_base, k_unit, hole.lateral_load, scale, tol)


def _band_matvec(ab, x):
    out = np.zeros_like(x)
    assembly.band_matvec_add(ab, x, 1.0, out)
    return out


def _cholesky(ab, p):
    L = np.zeros((p + 1, ab.shape[1]))
    return L if assembly.band_cholesky(ab, p, L) else None


class _Problem:
    """Π, its gradient and Hessian at one (λ, W)."""

    def __init__(self, sys_: _System, lam: float, wob: float):
        self.s = sys_
        self.K = sys_.stiffness(wob)
        self.f = lam * sys_.f_lat
        self.zero = np.zeros(sys_.model.n_dof)

    def energy(self, x):
        return 0.5 * x @ _band_matvec(self.K, x) - self.f @ x + self.s.hole.energy(x)

    def energy_scale(self, x):
        """Size of the terms Π sums (its round-off is ~1e-16 of this)."""
        return abs(0.5 * x @ _band_matvec(np.abs(self.K), np.abs(x))) + abs(self.f @ x) + 1e-30

    def gradient(self, x, hessian=False):
        q = np.zeros_like(x)
        H = self.K.copy() if hessian else None
        self.s.hole.add_contact(x, self.zero, q, H)
        return _band_matvec(self.K, x) - self.f - q, H


def _lowest_mode(H, p):
    lower = np.zeros((p + 1, H.shape[1]))
    for k in range(p + 1):  # lower form: lower[k, j] = A[j + k, j]
        lower[k, : H.shape[1] - k] = H[p + k, : H.shape[1] - k]
    vals, vecs = eig_banded(lower, lower=True, select="i", select_range=(0, 0))
    return float(vals[0]), vecs[:, 0]


def _minimise(prob: _Problem, x: np.ndarray, escape: bool,
              max_newton: int = MAX_NEWTON) -> tuple[np.ndarray, bool, int]:
    """Newton with line search on Π from x; returns (x, stable, iterations). With escape=False a
    saddle (e.g. the symmetric lying state past buckling) is returned as it is, stable=False."""
    s = prob.s
    p = s.model.half_bandwidth
    if not escape:
        return _follow(prob, x, max_newton)
    hole = s.hole
    reach = float(np.min(hole.clearance[hole.active])) if hole.has_wall else 1.0
    for it in range(max_newton):
        g, H = prob.gradient(x, hessian=True)
        L = _cholesky(H, p)
        converged = np.max(np.abs(g)) <= s.force_tol
        if converged and L is not None:
            return x, True, it
        if converged:  # a saddle: leave it along the negative curvature, downhill in Π
            lam, mode = _lowest_mode(H, p)
            mode *= reach / max(np.max(np.abs(mode)), 1e-300)
            e0 = prob.energy(x)
            best = None
            for a in (1.0, -1.0, 0.5, -0.5, 0.25, -0.25, 0.1, -0.1, 0.01, -0.01):
                trial = x + a * mode
                e1 = prob.energy(trial)
                if e1 < e0 and (best is None or e1 < best[0]):
                    best = (e1, trial)
            if best is None:
                return x, False, it
            x = best[1]
            continue
        tau = 0.0
        while L is None:  # modified Newton: shift by τ diag(Ke) until the band Cholesky exists
            tau = 1e-8 if tau == 0.0 else tau * 10.0
            if tau > 1e8:
                raise StaticsError("no descent direction: the tangent stiffness stays indefinite")
            L = _cholesky(H + np.vstack([np.zeros((p, H.shape[1])), tau * s.scale[None, :],
                                         np.zeros((p, H.shape[1]))]), p)
        dx = -g.copy()
        assembly.band_cholesky_solve(L, p, dx)
        e0, slope, a = prob.energy(x), float(g @ dx), 1.0
        if slope >= 0.0:  # round-off at convergence: accept the Newton step as it is
            x = x + dx
            continue
        g0 = float(g @ g)
        while a > 1e-12:
            trial = x + a * dx
            e1 = prob.energy(trial)
            if e1 <= e0 + 1e-4 * a * slope:
                break
            # near the solution Π changes below its round-off: then the residual decides
            if e1 <= e0 + 1e-10 * prob.energy_scale(trial):
                g1 = prob.gradient(trial)[0]
                if float(g1 @ g1) < (1.0 - 1e-4) * g0:
                    break
            a *= 0.5
        x = x + a * dx
        _check_inside(s, x)
    raise StaticsError(f"Newton did not converge in {max_newton} iterations "
                       f"(largest residual {np.max(np.abs(prob.gradient(x)[0])):.3g} N)")


def _check_inside(sys_: _System, x: np.ndarray) -> None:
    """Raise StaticsError when an iterate is no number or has left the hole by far (Π is then
    unbounded below: no equilibrium near, e.g. a span buckling between its contact nodes)."""
    hole = sys_.hole
    if not np.all(np.isfinite(x)):
        raise StaticsError("Newton diverged (non-finite displacements)")
    if hole.has_wall:
        far = DIVERGED_CLEARANCES * float(np.max(hole.clearance[hole.active]))
        if float(np.max(hole.radial_position(x))) > far:
            raise StaticsError("Newton diverged (the string left the hole)")


def _first_lateral_step(sys_: _System) -> float:
    """λ at which the free (wall-less) sag of the hanging string reaches half the smallest
    clearance: a Newton step from the hanging string cannot see the wall, and the free sag of a
    long string is metres, so the continuation starts where the first contact is near."""
    hole = sys_.hole
    if not hole.has_wall or not np.any(sys_.f_lat):
        return 1.0
    p = sys_.model.half_bandwidth
    K = sys_.stiffness(0.0)
    L = _cholesky(K, p)
    if L is None:
        return 1.0
    x = sys_.f_lat.copy()
    assembly.band_cholesky_solve(L, p, x)
    sag = float(np.max(hole.radial_position(x)))
    reach = float(np.min(hole.clearance[hole.active]))
    return min(1.0, 0.5 * reach / sag) if sag > 0 else 1.0


def _follow(prob: _Problem, x: np.ndarray, max_newton: int = MAX_NEWTON) -> tuple[np.ndarray, bool, int]:
    """Newton on the equilibrium equations (not on Π), damped by a line search on |g|²: it
    converges to the equilibrium nearest x whether it is a minimum or a saddle, which is what a
    stability check along a branch needs (stable = the tangent is positive definite there)."""
    s = prob.s
    p = s.model.half_bandwidth
    for it in range(max_newton):
        g, H = prob.gradient(x, hessian=True)
        if np.max(np.abs(g)) <= s.force_tol:
            return x, _cholesky(H, p) is not None, it
        try:
            dx = -solve_banded((p, p), H, g, check_finite=False)
        except (np.linalg.LinAlgError, ValueError):
            raise StaticsError("singular tangent while following the equilibrium branch") from None
        g0, a = float(g @ g), 1.0
        while a > 1e-10:
            g1 = prob.gradient(x + a * dx)[0]
            if float(g1 @ g1) < (1 - 1e-4 * a) * g0:
                break
            a *= 0.5
        x = x + a * dx
        _check_inside(s, x)
    raise StaticsError(f"Newton did not converge in {max_newton} iterations along the branch")


def _continue(sys_: _System, wob: float, escape: bool = True, growth: float = 3.0,
              wob_step: float | None = None) -> tuple[np.ndarray, bool]:
    """Load continuation from the hanging string (x = 0): λ from 0 to 1 (geometric steps from
    the first contact, a step halved when Newton fails), then W from 0 to wob."""
    x = np.zeros(sys_.model.n_dof)
    stable = True
    lam, target = 0.0, _first_lateral_step(sys_)
    p = sys_.model.half_bandwidth
    while lam < 1.0:
        # tangent predictor: nodes on the wall stay on it, free spans sag by the linear increment
        guess = x.copy()
        H = _Problem(sys_, lam, 0.0).gradient(x, hessian=True)[1]
        L = _cholesky(H, p)
        if L is not None:
            dx = (target - lam) * sys_.f_lat
            assembly.band_cholesky_solve(L, p, dx)
            guess += dx
        try:
            x_new, stable, its = _minimise(_Problem(sys_, target, 0.0), guess, escape, STEP_NEWTON)
        except StaticsError:
            if target - lam < 1e-6 * target:
                raise
            target = lam + 0.25 * (target - lam)
            continue
        step = target - lam
        x, lam = x_new, target
        target = min(1.0, lam + step * (growth if its < 8 else 1.0))
    if wob > 0.0:
        x, stable = _continue_wob(sys_, x, stable, wob, escape, wob_step)
    return x, stable


def _continue_wob(sys_: _System, x: np.ndarray, stable: bool, wob: float, escape: bool,
                  wob_step: float | None) -> tuple[np.ndarray, bool]:
    """Load continuation in W from 0 to wob: a step that fails (Newton diverges or stalls) is
    cut by 4 and retried from the last equilibrium, a step that converges fast grows (up to the
    first step). Below MIN_WOB_STEP of wob the continuation stops with a StaticsError naming the
    largest WOB with an equilibrium and, where it is the cause, the span that buckles between
    its contact nodes."""
    first = wob_step or max(wob / 10.0, 1.0)
    step, done = first, 0.0
    while done < wob:
        target = min(wob, done + step)
        try:
            x_new, ok, its = _minimise(_Problem(sys_, 1.0, target), x.copy(), escape)
        except StaticsError as err:
            step *= 0.25
            if step < MIN_WOB_STEP * wob:
                raise StaticsError(_no_equilibrium(sys_, done, target, str(err))) from None
            continue
        x, stable, done = x_new, ok, target
        if its < 8:
            step = min(first, 2.0 * step)
    return x, stable


def _no_equilibrium(sys_: _System, reached: float, failed: float, why: str) -> str:
    """One line: the WOB reached, the one that failed and, if the rotations alone (nodes held,
    where the wall acts) are unstable at it, the section whose elements are too long."""
    model = sys_.model
    text = (f"no static equilibrium of the string at rest found above WOB {reached / 1e3:.1f} kN "
            f"(the continuation in WOB failed at {failed / 1e3:.1f} kN: {why})")
    names = model.dof_names
    rot = np.flatnonzero(np.isin(names, ("theta_y", "theta_z")))
    if len(rot) and len(rot) <= 20000:
        p = model.half_bandwidth
        band = sys_.stiffness(failed)
        n = band.shape[1]
        dense = np.zeros((n, n))
        for k in range(-p, p + 1):  # band row p + i - j holds A[i, j]
            i = np.arange(max(0, -k), min(n, n - k))
            dense[i, i + k] = band[p - k, i + k]
        vals, vecs = np.linalg.eigh(dense[np.ix_(rot, rot)])
        if vals[0] < 0.0:
            node = int(model.dof_node[rot[int(np.argmax(np.abs(vecs[:, 0])))]])
            el = min(node - 1, model.n_elements - 1)
            sec = int(model.mesh.element_section[el])
            lengths = np.diff(model.mesh.node_x)
            text += (f"; at that WOB sections[{sec}] ({model.config.sections[sec].name!r}) buckles "
                     f"between its nodes, where the wall acts (elements {lengths[el]:.3g} m long): "
                     "give it more elements, or lower the WOB")
    weight = float(model.hook_load + model.config.bit.applied_wob)  # the string's weight along the hole
    if failed >= weight:
        text += (f"; that WOB exceeds the string's buoyed weight along the hole ({weight / 1e3:.1f} kN):"
                 " the top would have to push")
    return text


def buckling_wob(sys_: _System, w_max: float = 1e9) -> float | None:
    """The first W at which the continued equilibrium loses stability (N); None below w_max."""
    x0, stable = _continue(sys_, 0.0, escape=False)
    if not stable:
        return 0.0
    last = [x0]  # each solve continued from the last stable state

    def stable(w):
        try:
            x, ok, _ = _minimise(_Problem(sys_, 1.0, w), last[0].copy(), escape=False)
        except StaticsError:
            return False
        if ok:
            last[0] = x
        return ok

    w0 = max(1e4, 1e-3 * abs(float(sys_.model.mesh.tension[0] + sys_.model.config.bit.applied_wob)))
    bracket = first_unstable(stable, w0, w_max, BUCKLING_RTOL)
    return None if bracket is None else 0.5 * (bracket[0] + bracket[1])


#: keys of StaticState.to_dict()["profile"] and columns of static.csv, one row per node
PROFILE_COLUMNS = {
    "x_m": ("m", "depth of the node below the table"),
    "tension_n": ("N", "static tension (negative: compression)"),
    "side_force_n_per_m": ("N/m", "wall contact force per length of string"),
    "contact_force_n": ("N", "wall contact force at the node (a stabilizer: a point force)"),
    "lateral_m": ("m", "radial distance of the node from the hole axis"),
    "lateral_v_m": ("m", "lateral displacement v (towards the low side positive)"),
    "lateral_w_m": ("m", "lateral displacement w"),
    "clearance_m": ("m", "radial clearance to the wall (empty where there is no wall)"),
}


@dataclass
class StaticState(Result):
    """The static equilibrium of the string at rest at the config's W0 (static_state).

    model: the Model; x: free-DOF displacement from the straight hanging string (m, rad);
    wob: the weight on bit (N); stable: whether the equilibrium is stable (the tangent positive
    definite); buckling_wob: the WOB at which the string buckles (N; None if not computed or
    none found); hole: the Borehole (wall, clearance, stabilizers, contact law). The profile
    along the string (tension, side force, lateral position) is in the properties and in
    to_dict()["profile"] (PROFILE_COLUMNS).

    summary() is to_dict() without the profile; write(dir) writes static.json, static.csv
    (the profile) and static.png.
    """

    model: Model
    x: np.ndarray                 # free-DOF displacement from the straight hanging string
    wob: float
    stable: bool
    buckling_wob: float | None
    hole: Borehole = field(repr=False)

    @property
    def node_x(self):
        return self.model.mesh.node_x

    @property
    def tension(self):
        return self.model.mesh.tension

    @cached_property
    def normal_force(self):
        """Wall force per node (N), computed once: the summary and the profile read it."""
        return self.hole.normal_force(self.x)

    @property
    def side_force_per_length(self):
        return self.normal_force / self.hole.tributary_length

    @property
    def lateral(self):
        return self.hole.radial_position(self.x)

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of the profile (static.csv)."""
        return dict(PROFILE_COLUMNS)

    def summary(self) -> dict:
        """to_dict() without the profile along the string."""
        return {k: v for k, v in self.to_dict().items() if k != "profile"}

    def to_dict(self) -> dict:
        """static.json: the state's scalars, the stabilizers and the profile (PROFILE_COLUMNS)."""
        m = self.model
        cfg = m.config
        v, w = self.hole.node_lateral(self.x)
        clearance = np.where(self.hole.active, self.hole.clearance, np.nan)
        return {
            "title": cfg.title,
            "wob_n": self.wob,
            "inclination_deg": cfg.wellbore.inclination_deg,
            "wall": self.hole.has_wall,
            "hook_load_n": m.hook_load,
            "neutral_point_above_bit_m": m.neutral_point_height,
            "buckling_wob_n": self.buckling_wob,
            "buckled": bool(self.buckling_wob is not None and self.wob >= self.buckling_wob),
            "stable": self.stable,
            "nodes_in_contact": int(np.count_nonzero(self.normal_force > 0.0)),
            "max_side_force_n_per_m": float(np.max(self.side_force_per_length)),
            "max_lateral_m": float(np.max(self.lateral)),
            "stabilizers": [s.to_dict() for s in self.hole.stabilizers],
            "profile": {
                "x_m": self.node_x.tolist(),
                "tension_n": self.tension.tolist(),
                "side_force_n_per_m": self.side_force_per_length.tolist(),
                "contact_force_n": self.normal_force.tolist(),  # per node (a stabilizer: a point force)
                "lateral_m": self.lateral.tolist(),
                "lateral_v_m": v.tolist(),
                "lateral_w_m": w.tolist(),
                "clearance_m": [None if not np.isfinite(c) else float(c) for c in clearance],
            },
        }

    def plot(self, ax=None, fig=None):
        """Tension, side force and lateral position against depth: three panels side by side
        in a new figure (ax=None), in ``fig``, or in the three axes ``ax``."""
        if ax is not None:
            axes = list(ax)
            if len(axes) != 3:
                raise InputError(f"StaticState.plot: ax must be three axes, got {len(axes)}")
            fig = axes[0].figure
        else:
            fig = fig or _pyplot().figure(figsize=(11, 6))
            axes = fig.subplots(1, 3, sharey=True)
        x = self.node_x
        axes[0].plot(self.tension / 1e3, x)
        axes[0].axvline(0.0, color="0.6", lw=0.8)
        axes[0].set_xlabel("static tension (kN)")
        axes[0].set_ylabel("depth below the table (m)")
        axes[1].plot(self.side_force_per_length, x, ".-")
        axes[1].set_xlabel("side force (N/m)")
        v, w = self.hole.node_lateral(self.x)
        axes[2].plot(1e3 * v, x, label="v (low side +)")
        axes[2].plot(1e3 * w, x, label="w")
        if self.hole.has_wall:
            c = np.where(self.hole.active, self.hole.clearance, np.nan) * 1e3
            axes[2].plot(c, x, "k--", lw=0.8, label="±clearance")
            axes[2].plot(-c, x, "k--", lw=0.8)
        axes[2].set_xlabel("lateral position (mm)")
        axes[2].legend(fontsize=8)
        axes[0].invert_yaxis()
        b = "none" if self.buckling_wob is None else f"{self.buckling_wob / 1e3:.1f} kN"
        fig.suptitle(f"{self.model.config.title}\nstatic state at WOB {self.wob / 1e3:.1f} kN, "
                     f"inclination {self.model.config.wellbore.inclination_deg:g}°, buckling WOB {b}")
        fig.tight_layout()
        return fig

    def figures(self) -> dict:
        return {"static": self.plot()}

    def write(self, out_dir) -> list[Path]:
        """static.json (to_dict), static.csv (the profile, full precision) and static.png."""
        out = output_dir(out_dir)
        data = self.to_dict()
        prof = data["profile"]
        keys = list(prof)
        lines = [",".join(keys)]
        for i in range(len(prof["x_m"])):
            lines.append(",".join("" if prof[k][i] is None else repr(float(prof[k][i])) for k in keys))
        (out / "static.csv").write_text("\n".join(lines) + "\n")
        return [write_json(out / "static.json", data), out / "static.csv"] + self._save_figures(out)


def static_state(model: Model, buckling: bool = True, wob_step: float | None = None) -> StaticState:
    """Equilibrium at the config's W0 by continuation from the hanging string (module doc)."""
    if not model.lateral:
        raise InputError("the static state with a borehole needs the lateral DOFs (Model(config, lateral=True))")
    sys_ = _system(model)
    wob = model.config.bit.applied_wob
    x, stable = _continue(sys_, wob, escape=True, wob_step=wob_step)
    crit = buckling_wob(sys_) if buckling else None
    return StaticState(model, x, wob, stable, crit, sys_.hole)


def write_static(model: Model, out=None, json_stdout: bool = False) -> StaticState:
    """The `dsfem static` command: solve, then print a summary (or the JSON) and write files."""
    state = static_state(model)
    data = state.to_dict()
    if json_stdout:
        print(json.dumps(data, indent=2))
    else:
        b = data["buckling_wob_n"]
        wall = "borehole wall" if data["wall"] else "no wall"
        print(f"{model!r}, {wall}, inclination {data['inclination_deg']:g} deg")
        print(f"hook load {data['hook_load_n'] / 1e3:.1f} kN, neutral point "
              f"{data['neutral_point_above_bit_m']:.1f} m above the bit, WOB {data['wob_n'] / 1e3:.1f} kN")
        print("buckling WOB: " + ("none found" if b is None else f"{b / 1e3:.1f} kN"
                                  + (" (lying string, sinusoidal)" if data["wall"] and data["inclination_deg"] > 0
                                     else "")))
        print(f"nodes on the wall {data['nodes_in_contact']}, largest side force "
              f"{data['max_side_force_n_per_m']:.1f} N/m, largest lateral position "
              f"{1e3 * data['max_lateral_m']:.1f} mm")
        if not data["wall"] and data["inclination_deg"] > 0:
            print("no wall: the inclined string hangs free under w sin α (linear, small-deflection "
                  "model); give the sections a hole_diameter")
        for s in data["stabilizers"]:
            print(f"stabilizer {s['distance_from_bit_m']:g} m from the bit at node {s['node']} "
                  f"(snapped by {s['snapped_by_m']:+.2f} m)")
    if out is not None:
        state.write(out)
        print(f"wrote {out}/static.json, static.csv, static.png", file=sys.stderr if json_stdout else sys.stdout)
    return state
