"""Modal analysis: undamped and gyroscopic (state-space) eigenproblems, labels, Campbell diagram.

State space (docs/theory/equations.md), y = [ė; e]:  A ẏ + B y = 0,  A = [[M, 0], [0, K]],
B = [[ΩG + C, K], [−K, 0]] (with a top drive, whose free rigid-body rotation makes K singular:
A = [[M, 0], [0, I]], B = [[ΩG + C, K], [−I, 0]]). Right and left eigenvectors of (λA + B) r = 0 are normalised so that
LᵀAR = I. Each mode is labelled by the family (axial, lateral, torsional) holding most of its
kinetic energy (M is block-diagonal by family), and lateral modes at Ω > 0 as forward or backward
whirl by the sense of the orbit of the lateral nodes relative to the spin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg as sla

from dsfem.errors import InputError
from dsfem.io.plots import (BranchLine, CampbellData, MeshDofs, ModeShapeData, plot_campbell,
                            plot_mode_shapes)
from dsfem.io.results import ReportSpec, Result, json_number, output_dir, write_json
from dsfem.model.config import MAX_RPM
from dsfem.model.drillstring import BucklingError  # noqa: F401  (raised by modes; kept importable from here)
from dsfem.model.drillstring import Model, check_dense_memory, check_model_memory
from dsfem.model.eigen import (DENSE_STATE_COPIES, FAMILIES, ComplexModes, check_stable_statics,  # noqa: F401
                               complex_modes, energy_fractions, require_finite, state_space,
                               whirl_directions)



#: keys of one mode of ModalResult.to_dict()["modes"]
MODE_COLUMNS = {
    "index": ("-", "mode number, lowest frequency first (1-based)"),
    "frequency_hz": ("Hz", "natural frequency (damped: of the oscillation, |Im λ| / 2π)"),
    "family": ("-", "axial, lateral or torsional: the family holding most of the kinetic energy"),
    "whirl": ("-", "lateral modes at Ω > 0: forward or backward whirl; otherwise null"),
}


@dataclass
class ModalResult(Result):
    """The modes of one model at one table speed (dsfem.analysis.modes.modes).

    rpm: table speed (rev/min); dof: free DOFs of the model; frequencies_hz (m,): natural
    frequencies, lowest first (Hz); families (m): "axial" / "lateral" / "torsional" by kinetic
    energy; whirl (m): "forward" / "backward" for lateral modes at Ω > 0, else None;
    shapes (n, m): displacement part of the mode shapes on the free DOFs (real at Ω = 0 without
    damping, complex otherwise); damping_ratios (m,): modal damping ratio ζ (0 undamped);
    energy_fractions (m, 3): kinetic energy share axial / lateral / torsional; model: the Model
    (the mesh for the mode-shape figure).

    to_dict() (``dsfem modes --json``, modes.json) lists each mode with MODE_COLUMNS; write(dir)
    writes modes.json and mode_shapes.png.
    """

    rpm: float
    dof: int
    frequencies_hz: np.ndarray
    families: list[str]
    whirl: list[str | None]
    shapes: np.ndarray  # (n, m) displacement part of the mode shapes (real for Ω = 0)
    damping_ratios: np.ndarray
    energy_fractions: np.ndarray  # (m, 3) kinetic energy share axial/lateral/torsional
    model: object = field(repr=False, default=None)
    kind = "modes"

    def to_dict(self) -> dict:
        return {
            "dof": self.dof,
            "rpm": self.rpm,
            "modes": [
                {"index": i + 1, "frequency_hz": float(f), "family": fam, "whirl": w}
                for i, (f, fam, w) in enumerate(zip(self.frequencies_hz, self.families, self.whirl))
            ],
        }

    def table(self) -> str:
        lines = [f"{'#':>3} {'f (Hz)':>10} {'family':<10} {'whirl':<8} {'ζ':>8}"]
        for i, (f, fam, w, z) in enumerate(zip(self.frequencies_hz, self.families, self.whirl,
                                                self.damping_ratios)):
            lines.append(f"{i + 1:>3} {f:>10.4f} {fam:<10} {w or '-':<8} {z:>8.4f}")
        return "\n".join(lines)

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{key: (unit, meaning)} of one mode in to_dict()["modes"]."""
        return dict(MODE_COLUMNS)

    def plot(self, ax=None, count: int = 6):
        """Mode shapes of the first `count` modes along the string (dominant component)."""
        if self.model is None:
            raise InputError("plot: the ModalResult has no model (needed for the mesh)")
        m = self.model
        mesh = MeshDofs(np.asarray(m.mesh.node_x), m.dof_names, m.dof_node, m.n_nodes)
        return plot_mode_shapes(ModeShapeData(self.rpm, self.frequencies_hz, self.families,
                                              self.whirl, self.shapes, mesh), count=count, ax=ax)

    def figures(self) -> dict:
        return {"mode_shapes": self.plot()}

    def report_spec(self) -> ReportSpec:
        return ReportSpec("modes", "Natural frequencies", "modes.json", figures=(
            ("mode_shapes.png", "Mode shapes of the lowest modes against depth (dominant "
                                "component, unit maximum)."),))

    def write(self, out_dir) -> list[Path]:
        """modes.json (to_dict) and mode_shapes.png (the first 6 modes)."""
        out = output_dir(out_dir)
        return [write_json(out / "modes.json", self.to_dict())] + self._save_figures(out)


@dataclass
class Branch:
    """One mode followed across the speeds: the k-th mode of its family (and, lateral, whirl)."""

    family: str
    whirl: str | None  # lateral: "forward" / "backward" (at Ω = 0 the two branches of a pair meet)
    number: int  # 1-based within (family, whirl)
    frequencies_hz: np.ndarray  # (k,) at CampbellResult.rpm; NaN where the mode does not exist

    @property
    def name(self) -> str:
        """Short label: T1 (torsional), A2 (axial), L3F / L3B (lateral forward / backward)."""
        tag = {"forward": "F", "backward": "B"}.get(self.whirl, "")
        return f"{self.family[0].upper()}{self.number}{tag}"

    @property
    def column(self) -> str:
        return "_".join([self.family, str(self.number)] + ([self.whirl] if self.whirl else [])) + "_hz"


@dataclass
class CampbellResult(Result):
    """Modes over a range of table speeds, followed as branches (dsfem.analysis.modes.campbell).

    rpm (k,): the speeds (rev/min); frequencies_hz (k, m): the modes of the window at each
    speed, sorted (Hz), with their families and whirl (k lists of m); orders: the excitation
    orders, lines f = order·rpm/60; branches: every mode of the window followed across the
    speeds (Branch: family, whirl, number, frequencies_hz, NaN where the mode does not exist);
    fmax_hz: top of the frequency window (Hz).

    write(dir) writes campbell.csv (columns: one row per speed), critical_speeds.csv
    (CRITICAL_SPEED_COLUMNS, one row per crossing of an order line with a mode), campbell.json
    (to_dict) and campbell.png.
    """

    rpm: np.ndarray  # (k,)
    frequencies_hz: np.ndarray  # (k, m) the modes of the window, sorted at each speed
    families: list[list[str]]
    whirl: list[list[str | None]]
    orders: tuple[float, ...]
    branches: list[Branch] = field(default_factory=list)  # every mode of the window, tracked
    fmax_hz: float = math.inf  # top of the frequency window

    def critical_speeds(self) -> list[dict]:
        """Each crossing of an order line f = order·rpm/60 with a mode, sorted by rpm.

        Linear interpolation between the computed speeds: exact for torsional and axial modes,
        whose frequencies do not depend on the speed in the linear model (only lateral modes
        have gyroscopic terms); a finer --rpm grid sharpens the lateral ones."""
        out = []
        rpm = self.rpm
        for b in self.branches:
            for order in self.orders:
                d = b.frequencies_hz - order * rpm / 60.0
                for i in range(rpm.size):
                    cross = None
                    if d[i] == 0 and rpm[i] > 0:
                        cross = rpm[i]
                    elif i + 1 < rpm.size and np.isfinite(d[i] * d[i + 1]) and d[i] * d[i + 1] < 0:
                        cross = rpm[i] + (rpm[i + 1] - rpm[i]) * d[i] / (d[i] - d[i + 1])
                    if cross is not None:
                        out.append({"rpm": float(cross), "rad_s": float(cross * np.pi / 30),
                                    "frequency_hz": float(order * cross / 60.0), "order": order,
                                    "mode": b.name, "family": b.family, "whirl": b.whirl})
        out.sort(key=lambda c: (c["rpm"], c["order"], c["mode"]))
        return out

    def to_dict(self) -> dict:
        """JSON document of ``dsfem campbell --json`` (and campbell.json)."""
        return {
            "rpm": [float(r) for r in self.rpm],
            "orders": list(self.orders),
            "fmax_hz": float(self.fmax_hz),
            "modes": [{"mode": b.name, "family": b.family, "whirl": b.whirl,
                       "frequency_min_hz": json_number(np.nanmin(b.frequencies_hz)),
                       "frequency_max_hz": json_number(np.nanmax(b.frequencies_hz))}
                      for b in self.branches],
            "critical_speeds": self.critical_speeds(),
        }

    def to_csv(self, path) -> None:
        """One row per speed, one column per mode branch (named family_number[_whirl]_hz)."""
        header = ["rpm"] + [b.column for b in self.branches]
        with open(path, "w") as fh:
            fh.write(",".join(header) + "\n")
            for i, r in enumerate(self.rpm):
                row = [f"{r:.6g}"] + [f"{b.frequencies_hz[i]:.8g}" for b in self.branches]
                fh.write(",".join(row) + "\n")

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        """{name: (unit, meaning)} of campbell.csv: the speed, then one column per branch."""
        cols = {"rpm": ("rev/min", "table speed")}
        for b in self.branches:
            kind = f"{b.family}, {b.whirl} whirl" if b.whirl else b.family
            cols[b.column] = ("Hz", f"frequency of mode {b.name} ({kind}); empty where it does "
                                    "not exist")
        return cols

    def critical_speeds_to_csv(self, path) -> None:
        """critical_speeds.csv: one row per crossing, CRITICAL_SPEED_COLUMNS."""
        with open(path, "w") as fh:
            fh.write(",".join(CRITICAL_SPEED_COLUMNS) + "\n")
            for c in self.critical_speeds():
                fh.write(f"{c['rpm']:.6f},{c['rad_s']:.6f},{c['frequency_hz']:.6f},{c['order']:g},"
                         f"{c['mode']},{c['family']},{c['whirl'] or ''}\n")

    def plot(self, ax=None):
        """The Campbell diagram (dsfem.io.plots.plot_campbell)."""
        return plot_campbell(CampbellData(
            self.rpm, self.orders, self.fmax_hz,
            [BranchLine(b.family, b.whirl, b.number, b.frequencies_hz) for b in self.branches],
            self.critical_speeds()), ax=ax)

    def figures(self) -> dict:
        return {"campbell": self.plot()}

    kind = "campbell"

    def report_spec(self) -> ReportSpec:
        return ReportSpec("campbell", "Campbell diagram and critical speeds", "campbell.json",
                          figures=(("campbell.png", "Campbell diagram"),))

    def write(self, out_dir) -> list[Path]:
        """campbell.csv, critical_speeds.csv, campbell.json, campbell.png (``dsfem campbell``)."""
        out = output_dir(out_dir)
        paths = [out / "campbell.csv", out / "critical_speeds.csv"]
        self.to_csv(paths[0])
        self.critical_speeds_to_csv(paths[1])
        return paths + [write_json(out / "campbell.json", self.to_dict())] + self._save_figures(out)


#: columns of critical_speeds.csv (CampbellResult.critical_speeds() entries)
CRITICAL_SPEED_COLUMNS = {
    "rpm": ("rev/min", "table speed of the crossing"),
    "rad_s": ("rad/s", "the same speed in rad/s"),
    "frequency_hz": ("Hz", "frequency at the crossing, order · rpm / 60"),
    "order": ("-", "excitation order"),
    "mode": ("-", "mode branch: T1 torsional, A2 axial, L3F / L3B lateral forward / backward"),
    "family": ("-", "axial, lateral or torsional"),
    "whirl": ("-", "forward / backward for lateral modes, else empty"),
}


#: above this many free DOFs, modes() with a count uses the sparse shift-invert solver
SPARSE_MIN_DOF = 1500
#: bytes per DOF the sparse (ARPACK shift-invert) modes of a spinning string hold at their peak,
#: beyond the model's own (measured: 2.05 GB in all at 50 000 elements, 300 000 DOF)
SPARSE_MODES_BYTES_PER_DOF = 6e3
def modes(model, rpm: float | None = None, count: int | None = None,
          solver: str = "auto") -> ModalResult:
    """Natural frequencies and labelled modes at table speed `rpm` (default: the config's).

    At Ω = 0 without damping this is the symmetric generalized eigenproblem K x = ω² M x;
    otherwise the state-space problem with the gyroscopic (and damping) matrices.

    solver: "dense" (LAPACK on the full matrices), "sparse" (ARPACK shift-invert on the band
    matrices, the lowest `count` modes only) or "auto": sparse for meshes of more than
    SPARSE_MIN_DOF DOF when `count` is given, else dense (refused with a one-line error if its
    matrices would not fit in memory).

    With a top drive (top.model = "drive") these are the open-loop modes: the top drive's
    inertia at the top with its controller off, so the string can turn as a whole (listed as a
    0 Hz torsional mode in the undamped case; the state-space route keeps only oscillating modes).
    The closed loop is analysed by dsfem.analysis.stability.
    """

    if not isinstance(model, Model):
        raise TypeError(f"model: expected a dsfem Model (dsfem.load), got {type(model).__name__}")
    rpm = model.config.top.rpm if rpm is None else _real(rpm, "rpm")
    if not np.isfinite(rpm) or rpm < 0 or rpm >= MAX_RPM:
        raise InputError(f"rpm = {rpm}: must be a finite number >= 0 and < {MAX_RPM:g}")
    if count is not None:
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise InputError(f"count = {count!r}: must be an integer >= 1")
        count = int(count)
    if solver not in ("auto", "dense", "sparse"):
        raise InputError(f"solver = {solver!r}: must be 'auto', 'dense' or 'sparse'")
    if solver == "sparse" and count is None:
        raise InputError("solver = 'sparse': needs a count (the lowest `count` modes)")
    omega = rpm * 2 * np.pi / 60
    n = model.n_dof
    check_stable_statics(model)
    sparse = solver == "sparse" or (solver == "auto" and count is not None and n > SPARSE_MIN_DOF)
    if sparse and 2 * count + 2 >= n:
        sparse = False  # ARPACK needs k < n; a model this small is cheap dense anyway
    gyro = not (omega == 0 and not model.damped)
    if sparse:
        check_model_memory(model.config, SPARSE_MODES_BYTES_PER_DOF, "the sparse eigenproblem",
                           "use fewer elements")
        freqs, shapes, zetas = _sparse_modes(model, omega, count, gyro)
    else:
        check_dense_memory(2 * n if gyro else n, DENSE_STATE_COPIES if gyro else 5.0,
                           "the dense eigenproblem", "ask for the lowest modes only (--count N, "
                           "solved sparse) or use fewer elements")
        if not gyro:
            w2, phi = sla.eigh(model.stiffness, model.mass)
            require_finite(w2, "modes")
            # a top drive's rigid-body mode: ω² = ±round-off
            freqs = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
            shapes = phi
            zetas = np.zeros_like(freqs)
        else:
            cm = complex_modes(model, omega, left=False)
            freqs = cm.frequencies_hz
            shapes = cm.right[n:]  # displacement part of y = [ė; e]
            zetas = cm.damping_ratios
    if count is not None:
        freqs, shapes, zetas = freqs[:count], shapes[:, :count], zetas[:count]
    frac = energy_fractions(model, shapes)
    families = [FAMILIES[int(k)] for k in np.argmax(frac, axis=1)]
    whirl = whirl_directions(model, shapes, omega)
    whirl = [w if f == "lateral" else None for w, f in zip(whirl, families)]
    return ModalResult(rpm=rpm, dof=n, frequencies_hz=freqs, families=families, whirl=whirl,
                       shapes=shapes, damping_ratios=zetas, energy_fractions=frac, model=model)


def _real(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} = {value!r}: must be a number")
    return float(value)


def _sparse_modes(model, omega: float, count: int, gyro: bool):
    """The lowest `count` modes by ARPACK shift-invert on the sparse (band) matrices."""
    import scipy.sparse as sp
    from scipy.sparse.linalg import eigs, eigsh

    n = model.n_dof
    M, K = model.sparse(model.mass_band), model.sparse(model.stiffness_band)
    # a shift just below zero: the lowest modes are nearest, and K − σM is regular even with a
    # top drive's rigid-body mode
    if not gyro:
        k = min(count + 4, n - 2)
        w2, phi = eigsh(K, k=k, M=M, sigma=-1.0, which="LM")
        require_finite(w2, "modes")
        order = np.argsort(w2)
        w2, phi = w2[order], phi[:, order]
        return np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi), phi, np.zeros_like(w2)
    C = omega * model.sparse(model.band("gyroscopic")) + model.sparse(model.damping_band)
    if model.config.damping.modal_ratio > 0:
        raise InputError("modes: modal damping (damping.modal_ratio > 0) needs the dense solver; "
                         "use fewer elements or Rayleigh / mud damping")
    Z = sp.csc_matrix((n, n))
    if model.floating:
        I = sp.identity(n, format="csc")
        A = sp.bmat([[M, Z], [Z, I]], format="csc")
        B = sp.bmat([[C, K], [-I, Z]], format="csc")
    else:
        A = sp.bmat([[M, Z], [Z, K]], format="csc")
        B = sp.bmat([[C, K], [-K, Z]], format="csc")
    k = min(2 * count + 8, 2 * n - 2)
    mu, vr = eigs(B, k=k, M=A, sigma=-1e-3, which="LM")  # B r = μ A r, μ = −λ
    lam = -mu
    require_finite(lam, "modes")
    keep = lam.imag > 1e-9 * max(1.0, np.abs(lam).max())
    lam, vr = lam[keep], vr[:, keep]
    order = np.lexsort((lam.real, np.abs(lam.imag)))
    lam, vr = lam[order], vr[:, order]
    return np.abs(lam.imag) / (2 * np.pi), vr[n:], -lam.real / np.abs(lam)


#: margin above the highest excitation frequency in the default Campbell window
CAMPBELL_MARGIN = 0.10


def _branch_values(result: ModalResult) -> dict[tuple[str, str | None], np.ndarray]:
    """Frequencies of one speed's modes by (family, whirl), each sorted: the k-th entry of a key
    is the k-th branch. Families do not couple in the linear model (M, K, G are block-diagonal
    by family), so sorting within a family follows each mode. A lateral pair is degenerate at
    Ω = 0 (no whirl yet): its two members start the backward and the forward branch. Rigid-body
    modes (0 Hz, a free top drive; round-off leaves about 1e-8 of the highest mode) are left out:
    the state-space route at Ω > 0 never returns them."""
    f = np.asarray(result.frequencies_hz)
    keep = f > 1e-6 * float(f.max(initial=0.0))
    out = {}
    for family in FAMILIES:
        idx = [i for i in np.nonzero(keep)[0] if result.families[i] == family]
        if family != "lateral":
            out[(family, None)] = np.sort(f[idx])
            continue
        whirls = [result.whirl[i] for i in idx]
        if all(w is not None for w in whirls):
            for w in ("backward", "forward"):
                out[("lateral", w)] = np.sort([f[i] for i in idx if result.whirl[i] == w])
        else:  # Ω = 0 (or unlabelled orbits): sorted pairs, lower member backward
            lat = np.sort(f[idx])
            out[("lateral", "backward")], out[("lateral", "forward")] = lat[0::2], lat[1::2]
    return out


def campbell(model, rpm, count: int | None = None, orders=(1.0,), fmax_hz: float | None = None,
             margin: float = CAMPBELL_MARGIN) -> CampbellResult:
    """Modes over the speeds `rpm` (rev/min) with the excitation orders f = order·rpm/60.

    The frequency window runs up to `fmax_hz`, by default what the highest order reaches at the
    top speed plus `margin` (10 %); every mode that enters it is kept (all families), followed
    across the speeds as a branch. `count` keeps only the lowest `count` branches. With a top
    speed of 0 and no `fmax_hz` the window holds the lowest 12 modes (or `count`)."""

    try:
        rpm = np.asarray(rpm, dtype=float)
    except (TypeError, ValueError):
        raise InputError("rpm: must be a non-empty list of finite speeds >= 0 (rev/min)") from None
    if (rpm.ndim != 1 or rpm.size < 1 or not np.all(np.isfinite(rpm)) or np.any(rpm < 0)
            or np.any(rpm >= MAX_RPM)):
        raise InputError(f"rpm: must be a non-empty list of finite speeds >= 0 and < {MAX_RPM:g} "
                         "(rev/min)")
    orders = tuple(float(o) for o in orders)
    if not orders or any(not np.isfinite(o) or o <= 0 for o in orders):
        raise InputError(f"orders = {orders}: must be one or more finite numbers > 0")
    if count is not None and count < 1:
        raise InputError(f"count = {count}: must be an integer >= 1")
    if fmax_hz is not None and not (np.isfinite(fmax_hz) and fmax_hz > 0):
        raise InputError(f"fmax_hz = {fmax_hz}: must be a finite frequency > 0")
    per_speed = [_branch_values(modes(model, rpm=r)) for r in rpm]
    branches = []
    for key in per_speed[0]:
        n = max(len(v[key]) for v in per_speed)
        for k in range(n):
            f = np.array([v[key][k] if k < len(v[key]) else np.nan for v in per_speed])
            branches.append(Branch(family=key[0], whirl=key[1], number=k + 1, frequencies_hz=f))
    branches.sort(key=lambda b: (np.nanmin(b.frequencies_hz), b.name))
    if fmax_hz is None:
        fmax_hz = (1.0 + margin) * max(orders) * float(rpm.max()) / 60.0
    if fmax_hz > 0:
        branches = [b for b in branches if np.nanmin(b.frequencies_hz) <= fmax_hz]
    else:
        branches = branches[:count or 12]
        fmax_hz = float(np.nanmax([np.nanmax(b.frequencies_hz) for b in branches]))
    if count is not None:
        branches = branches[:count]
    branches.sort(key=lambda b: (FAMILIES.index(b.family), b.whirl or "", b.number))
    freqs = np.array([[b.frequencies_hz[i] for b in branches] for i in range(rpm.size)])
    order = np.argsort(freqs, axis=1, kind="stable")
    spinning = rpm > 0
    families = [[branches[j].family for j in row] for row in order]
    whirl = [[branches[j].whirl if spinning[i] else None for j in row]
             for i, row in enumerate(order)]
    return CampbellResult(rpm=rpm, frequencies_hz=np.take_along_axis(freqs, order, axis=1),
                          families=families, whirl=whirl, orders=orders, branches=branches,
                          fmax_hz=float(fmax_hz))
