"""The whole paper case (Khulief, Al-Sulaiman & Bashmal 2007), as ``make run`` / ``dsfem run``
computes it: modes and mode shapes, the Campbell diagram, the three lateral transients (full
against 5 and 8 modes), stick-slip of the full model and of a reduced one, summary.json and the
HTML report, all written into one folder.

    result = run_paper_case(dsfem.load("examples/khulief2007.toml"), "results", duration=60.0)
    result.summary()["stick_slip"]["full"]["ssi"], result.report
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dsfem.analysis import modes as modal
from dsfem.analysis.stickslip import (DT_OUT, StickSlipResult, simulate, summary_text,
                                      terminal_progress)
from dsfem.analysis.transient import CASES, run_transient
from dsfem.errors import Interrupted
from dsfem.io.report import write_report
from dsfem.io.results import MANIFEST, ReportSpec, Result, record_files, write_json
from dsfem.dynamics.integrate import STATUS_INTERRUPTED
from dsfem.model.drillstring import Model
from dsfem.model.options import check_times

#: the paper case's fixed choices
MODE_COUNT = 24            # modes computed (modes.json); the summary keeps the lowest 12
CAMPBELL_RPM = np.linspace(0, 200, 41)
CAMPBELL_ORDERS = (1.0, 3.0)
TRANSIENT_MODES = (5, 8)
TRANSIENT_DURATION_S = 10.0


#: Ctrl-C during a stick-slip run of the paper case (what it computed is written, no figures):
#: the name the CLI and older scripts catch; it is dsfem.errors.Interrupted, whose ``result`` is
#: the stick-slip result, ``out`` its folder and ``duration`` the time asked for
StickSlipInterrupted = Interrupted


@dataclass
class PaperResult(Result):
    """The paper case as run_paper_case computed and wrote it.

    summary_data: summary.json (model, modes, transients, stick-slip, wall time); parts: the
    results it was made of, {name: Result} (modes, campbell, transient_<case>,
    stickslip_<kind>), each written into a folder of that name (modes and campbell into the top
    folder); report: the HTML page's path (None until written)."""

    summary_data: dict
    parts: dict = field(default_factory=dict)
    report: Path | None = None
    kind = "paper"

    def report_spec(self) -> ReportSpec:
        return ReportSpec("model", "Model", "summary.json")

    def summary(self) -> dict:
        return self.summary_data

    def to_dict(self) -> dict:
        return self.summary_data

    @property
    def columns(self) -> dict[str, tuple[str, str]]:
        return {"wall_time_s": ("s", "wall time of the whole case")}

    def plot(self, ax=None):
        """The Campbell diagram (the case's overview figure)."""
        return self.parts["campbell"].plot(ax)

    def figures(self) -> dict:
        """{part/name: Figure} of every part."""
        return {f"{name}/{fig}": f for name, part in self.parts.items()
                for fig, f in part.figures().items()}

    def write(self, out_dir) -> list[Path]:
        """Every part's files (as run_paper_case wrote them) and summary.json (write_report
        then builds the page)."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = []
        for name, part in self.parts.items():
            paths += part.write(out if name in ("modes", "campbell") else out / name)
        paths.append(write_json(out / "summary.json", self.summary_data))
        # the manifest entry is recorded by write's wrapper, then the page is built from it
        return paths


def run_paper_case(model: Model, out_dir, duration: float = 60.0, window: float = 20.0,
                   reduced_modes: int = 12, echo: Callable[[str], None] | None = None,
                   ) -> PaperResult:
    """Compute the paper case into ``out_dir`` (created), writing each part as it is done;
    return the PaperResult (summary.json's content, the parts, the HTML report's path).

    duration, window: stick-slip time and the window of its metrics, s. reduced_modes: the
    torsional+axial modes of the reduced stick-slip model. echo: called with each line of the
    progress text (the CLI prints them). Ctrl-C in a stick-slip run raises
    dsfem.errors.Interrupted (StickSlipInterrupted) once the computed part is written."""
    if not isinstance(model, Model):
        raise TypeError(f"model: expected a dsfem Model (dsfem.load), got {type(model).__name__}")
    duration, window, _ = check_times(duration, window, DT_OUT)  # before hours of work
    say = echo or (lambda text: None)
    start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    modes = modal.modes(model, count=MODE_COUNT)
    modes.write(out)  # modes.json, mode_shapes.png
    camp = modal.campbell(model, CAMPBELL_RPM, orders=CAMPBELL_ORDERS)
    camp.write(out)
    parts = {"modes": modes, "campbell": camp}
    say(f"{model!r}")
    say(modes.table())
    say("torsional and axial critical speeds (rpm): " + ", ".join(
        f"{c['mode']} {c['order']:g}× {c['rpm']:.1f}" for c in camp.critical_speeds()
        if c["family"] != "lateral"))
    cfg = model.config
    summary = {"model": repr(model), "title": cfg.title, "dof": model.n_dof,
               "elements": model.n_elements,
               "sections": [{"name": s.name, "length_m": s.length, "outer_diameter_m": s.outer_diameter,
                             "inner_diameter_m": s.inner_diameter, "elements": s.elements}
                            for s in cfg.sections],
               "wob_n": cfg.bit.wob, "rpm": cfg.top.rpm, "hook_load_n": model.hook_load,
               "neutral_point_above_bit_m": model.neutral_point_height,
               "buckling_wob_n": (model.buckling_wob if math.isfinite(model.buckling_wob) else None),
               "modes": modes.to_dict()["modes"][:12], "transients": {}, "stick_slip": {}}
    for case in CASES:
        tr = run_transient(model, case, modes=TRANSIENT_MODES, duration=TRANSIENT_DURATION_S)
        tr.write(out / f"transient_{case}")
        parts[f"transient_{case}"] = tr
        summary["transients"][case] = tr.summary()
        say(f"transient {case}: RMS error at node 3, reduced vs full: "
            + ", ".join(f"{k} modes {v:.3f}" for k, v in tr.summary()["rms_error_reduced_vs_full"].items()))
    kinds = ("full", "reduced")
    for n, kind in enumerate(kinds):
        res = simulate(model, duration=duration, modes=None if kind == "full" else reduced_modes,
                       window_s=window, progress=terminal_progress(f"stick-slip ({kind})"),
                       on_interrupt="stop")
        stopped = res.response.status == STATUS_INTERRUPTED
        res.write(out / f"stickslip_{kind}", figures=not stopped)
        if stopped:
            # what an earlier run left for the parts this one did not reach is not its result:
            # the summary and the later stick-slip folder's files go (their manifests say so)
            for later in kinds[n + 1:]:
                folder = out / f"stickslip_{later}"
                if (folder / MANIFEST).exists():
                    record_files(folder, "stickslip", [], status="not run")
            record_files(out, PaperResult.kind, [], status="interrupted")
            stop = Interrupted(res)
            stop.duration, stop.out = duration, out / f"stickslip_{kind}"
            raise stop
        parts[f"stickslip_{kind}"] = res
        summary["stick_slip"][kind] = res.summary()
        say(f"\nstick-slip, {kind} model")
        say(summary_text(res.summary()))
    summary["wall_time_s"] = time.perf_counter() - start
    result = PaperResult(summary, parts)
    record_files(out, result.kind, [write_json(out / "summary.json", summary)],
                 result.report_spec())
    result.report = write_report(out)
    return result
