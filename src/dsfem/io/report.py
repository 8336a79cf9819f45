"""One self-contained HTML page for a results folder: ``dsfem report DIR`` -> DIR/report.html.

    from dsfem.io.report import write_report
    write_report("results")          # what `dsfem run` calls last, and `dsfem report results`

The page reads only what the folder holds (JSON summaries, CSV tables and PNG figures written by
`dsfem run`, `simulate`, `transient`, `campbell`, `stability`, `converge`, `sweep` and
`recommend`) and shows a section for each part it finds: model summary, mode table, Campbell
diagram with critical speeds, transients with their error table, stick-slip figures and
metrics, mesh convergence, controller comparison with stability maps, and a section drawn from
its own declaration for any other result.

What each part is comes from the manifests (``manifest.json``, dsfem.io.results.record_files)
of the folder and its subfolders: each result that wrote there declared its section, title,
summary file, quoted rows and figures (a ReportSpec). Sections with a layout of their own
(LAYOUTS) take their rows and figures from those declarations where the layout quotes a
result's own rows; any other section id (torque and drag, the regenerative bit's maps, a
sweep's severity map, ...) is drawn from its declaration alone (rows, a heading, sentences and
tables of quoted numbers, figures), so a new analysis needs no edit here. In a folder with a manifest only the files it lists are read (an older
run's leftovers never show beside a newer run's numbers); folders written before manifests are
read by their file names. A result file that is not valid JSON is an error naming it. Figures are embedded as base64 PNG, there is no script, style
sheet or font from outside: the file opens anywhere, offline.

Every number on the page is written by ``_Page.num`` into a ``<span class="q">`` that names the
file and key it came from (``data-src``, ``data-key``) with the scale and format used, so that a
test can check each one against its source. Text of the page's own (units, labels, thresholds
that are part of the report's wording) sits in ``class="fixed"`` elements.

The markup is well-formed XML (void elements closed, everything escaped), so that a strict
parser reads it too.
"""

from __future__ import annotations

import base64
import contextlib
import csv
import datetime as _dt
import html
import json
import math
import re
from pathlib import Path

import numpy as np

from dsfem import __version__
from dsfem.errors import NoResultsError
from dsfem.io.results import MANIFEST, ReportSpec, Row, Table, read_manifest

__all__ = ["write_report", "build_report", "NoResultsError"]

REPORT_NAME = "report.html"
#: critical speeds within this share of the operating speed are highlighted
NEAR_OPERATING = 0.10
RPM_PER_RAD_S = 30.0 / math.pi


# ----------------------------------------------------------------------------- reading


def _read_json(path: Path):
    """The JSON document at ``path``; None if there is no such file. A file that exists but
    is not valid JSON (truncated, edited) raises NoResultsError naming it and the error."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return None
    except OSError as err:
        raise NoResultsError(f"{path}: cannot read it ({err.strerror or err})") from None
    try:
        return json.loads(text)
    except ValueError as err:
        raise NoResultsError(f"{path}: not valid JSON ({err}); run the command that wrote it "
                             "again, or remove it") from None


def _read_csv(path: Path) -> list[dict]:
    try:
        with path.open(newline="") as fh:
            return list(csv.DictReader(fh))
    except OSError:
        return []


def stability_counts(rows: list[dict]) -> dict:
    """Points and linearly unstable points of a stability.csv (as quoted on the page)."""
    buckled = [r.get("buckled") == "1" for r in rows]
    return {"points": len(rows), "buckled_points": sum(buckled),
            "unstable_points": sum(r.get("stable") == "0" and not b for r, b in zip(rows, buckled))}


def csv_counts(rows: list[dict]) -> dict:
    """What the page quotes of a stability map's CSV: its points and unstable points (those of
    a control map as stability_counts counts them; of a regenerative map, those with a finite
    positive growth rate)."""
    if rows and "stable" in rows[0]:
        return stability_counts(rows)
    unstable = sum(1 for r in rows if r.get("growth_rate_1_s") not in (None, "", "nan")
                   and float(r["growth_rate_1_s"]) > 0)
    return {"points": len(rows), "unstable_points": unstable}


def _lookup(data, key: str):
    for part in key.split("."):
        if isinstance(data, list):
            data = data[int(part)]
        elif isinstance(data, dict):
            data = data[part]
        else:
            raise KeyError(key)
    return data


# ----------------------------------------------------------------------------- page builder


class _Page:
    def __init__(self, root: Path):
        self.root = root
        self.parts: list[str] = []
        self.toc: list[tuple[str, str]] = []
        self.sources: dict[str, object] = {}
        self.manifests: dict[str, dict] = {}  # folder prefix ("" or "a/b/") -> manifest

    # --- what the folders' manifests list
    def manifest(self, prefix: str) -> dict | None:
        if prefix not in self.manifests:
            try:
                self.manifests[prefix] = read_manifest(self.root / prefix)
            except ValueError as err:
                raise NoResultsError(str(err)) from None
        return self.manifests[prefix]

    def listed(self, rel: str) -> bool:
        """Whether the page may show file ``rel``: in a folder with a manifest only the files
        it lists (an older run's leftovers are not this run's results); any file elsewhere."""
        prefix, _, name = rel.rpartition("/")
        prefix = f"{prefix}/" if prefix else ""
        m = self.manifest(prefix)
        if m is None:
            return True
        return any(name in e.get("files", ()) for e in m["results"].values() if isinstance(e, dict))

    def entry(self, prefix: str, kind: str) -> dict | None:
        """The manifest entry of ``kind`` in folder ``prefix`` (None without one)."""
        m = self.manifest(prefix)
        e = None if m is None else m["results"].get(kind)
        return e if isinstance(e, dict) else None

    def spec(self, prefix: str, kind: str) -> ReportSpec | None:
        e = self.entry(prefix, kind)
        return ReportSpec.from_dict(e["report"]) if e and isinstance(e.get("report"), dict) else None

    # --- quoting data
    def load(self, rel: str):
        if rel not in self.sources:
            if not self.listed(rel):
                self.sources[rel] = None
            elif rel.endswith(".csv"):  # a stability map: quoted by its counts
                rows = _read_csv(self.root / rel)
                self.sources[rel] = csv_counts(rows) if rows else None
            else:
                self.sources[rel] = _read_json(self.root / rel)
        return self.sources[rel]

    def value(self, rel: str, key: str):
        data = self.load(rel)
        try:
            return _lookup(data, key)
        except (KeyError, IndexError, ValueError, TypeError):
            return None

    def num(self, rel: str, key: str, fmt: str = ".4g", scale: float = 1.0, value=None) -> str:
        """A number from file ``rel`` at ``key`` (dots into dicts and lists), times ``scale``."""
        v = self.value(rel, key) if value is None else value
        if v is None or isinstance(v, bool) or not isinstance(v, (int, float)):
            return '<span class="na">n/a</span>'
        text = format(v if scale == 1.0 else v * scale, fmt)
        return (f'<span class="q" data-src="{_e(rel)}" data-key="{_e(key)}" '
                f'data-scale="{scale!r}" data-fmt="{_e(fmt)}">{_e(text)}</span>')

    def text(self, rel: str, key: str, default: str = "n/a") -> str:
        """A string from a source file (may hold digits, e.g. a title)."""
        v = self.value(rel, key)
        if v is None:
            return f'<span class="na">{_e(default)}</span>'
        return f'<span class="t" data-src="{_e(rel)}" data-key="{_e(key)}">{_e(str(v))}</span>'

    # --- structure
    def section(self, ident: str, title: str, sources: list[str]) -> None:
        self.toc.append((ident, title))
        files = ", ".join(f"<code>{_e(s)}</code>" for s in sources)
        sources = [s for s in sources if (self.root / s).exists() and self.listed(s)]
        times = [(self.root / s).stat().st_mtime for s in sources]
        written = ""
        if times:  # so that results left in the folder by an older run show as such
            lo, hi = (_dt.datetime.fromtimestamp(t, _dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
                      for t in (min(times), max(times)))
            written = _fixed(f", written {lo}" if lo == hi else f", written {lo} to {hi}")
        self.parts.append(f'<section id="{ident}"><h2>{_e(title)}</h2>'
                          f'<p class="src">from {files}{written}</p>')

    def end(self) -> None:
        self.parts.append("</section>")

    def add(self, markup: str) -> None:
        self.parts.append(markup)

    def figure(self, rel: str, caption: str) -> bool:
        if not self.listed(rel):
            return False
        path = self.root / rel
        try:
            data = path.read_bytes()
        except OSError:
            return False
        if not data.startswith(b"\x89PNG"):
            return False
        b64 = base64.b64encode(data).decode("ascii")
        self.parts.append(f'<figure><img src="data:image/png;base64,{b64}" data-file="{_e(rel)}" '
                          f'alt="{_e(re.sub("<[^>]+>", "", caption))}" />'
                          f"<figcaption>{caption}</figcaption></figure>")
        return True


def _e(text: str) -> str:
    return html.escape(str(text), quote=True)


def _fixed(text: str) -> str:
    return f'<span class="fixed">{_e(text)}</span>'


def _table(header: list[str], rows: list[list[str]], cls: str = "") -> str:
    head = "".join(f"<th>{h}</th>" for h in header)
    head = f"<thead><tr>{head}</tr></thead>" if any(header) else ""
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    return f'<table class="{cls}">{head}<tbody>{body}</tbody></table>'


# ----------------------------------------------------------------------------- sections


def _model_section(page: _Page) -> None:
    rel = "summary.json"
    s = page.load(rel)
    if not isinstance(s, dict) or "hook_load_n" not in s:
        return
    page.section("model", "Model", [rel])
    rows = []
    if "title" in s:
        rows.append(["case", page.text(rel, "title")])
    rows += [
        ["free degrees of freedom", page.num(rel, "dof", "d")],
        ["elements", page.num(rel, "elements", "d")] if "elements" in s else None,
        ["hook load (static tension at the top)", page.num(rel, "hook_load_n", ".1f", 1e-3)
         + _fixed(" kN")],
        ["neutral point (zero tension) above the bit",
         page.num(rel, "neutral_point_above_bit_m", ".1f") + _fixed(" m")],
    ]
    if "wob_n" in s:
        rows.append(["weight on bit W₀", page.num(rel, "wob_n", ".1f", 1e-3) + _fixed(" kN")])
    if "rpm" in s:
        rows.append(["rotary speed", page.num(rel, "rpm", ".4g") + _fixed(" rpm = ")
                     + page.num(rel, "rpm", ".4g", 1 / RPM_PER_RAD_S) + _fixed(" rad/s")])
    if "buckling_wob_n" in s:
        b = s["buckling_wob_n"]
        rows.append(["buckling WOB (lateral stiffness loses definiteness, no wall)",
                     page.num(rel, "buckling_wob_n", ".1f", 1e-3) + _fixed(" kN") if b is not None
                     else _fixed("none: the string does not buckle under any WOB")])
    page.add(_table(["", ""], [r for r in rows if r], "kv"))
    sections = s.get("sections") or []
    if sections:
        head = ["section (top to bottom)", "length (m)", "OD (mm)", "ID (mm)", "elements"]
        body = [[page.text(rel, f"sections.{i}.name"),
                 page.num(rel, f"sections.{i}.length_m", ".1f"),
                 page.num(rel, f"sections.{i}.outer_diameter_m", ".1f", 1e3),
                 page.num(rel, f"sections.{i}.inner_diameter_m", ".1f", 1e3),
                 page.num(rel, f"sections.{i}.elements", "d")] for i in range(len(sections))]
        page.add(_table(head, body))
    page.end()


def _modes_section(page: _Page) -> None:
    rel = "modes.json"
    m = page.load(rel)
    if not isinstance(m, dict) or not m.get("modes"):
        return
    page.section("modes", "Natural frequencies", [rel, "mode_shapes.png"]
                 + (["campbell.json"] if (page.root / "campbell.json").exists() else []))
    page.add("<p>Modes at " + page.num(rel, "rpm", ".4g") + _fixed(" rpm") + " of the model with "
             + page.num(rel, "dof", "d") + _fixed(" DOF")
             + ", labelled by the family holding most of the kinetic energy; lateral modes of a "
               "spinning string whirl forward (with the spin) or backward.</p>")
    rows = []
    for i, mode in enumerate(m["modes"]):
        rows.append([page.num(rel, f"modes.{i}.index", "d"),
                     page.num(rel, f"modes.{i}.frequency_hz", ".4f"),
                     page.num(rel, f"modes.{i}.frequency_hz", ".4g", 60.0),
                     page.text(rel, f"modes.{i}.family"),
                     page.text(rel, f"modes.{i}.whirl", "–")])
    page.add('<div class="grid">')
    page.add(_table(["mode", "f (Hz)", _fixed("60 f (rpm where 1× meets it)"), "family", "whirl"], rows, "narrow"))
    page.figure("mode_shapes.png", "Mode shapes of the lowest modes against depth (dominant "
                "component, unit maximum).")
    page.add("</div>")
    camp = page.load("campbell.json")
    if isinstance(camp, dict) and camp.get("modes"):
        picks = sorted((k for k, b in enumerate(camp["modes"])
                        if b.get("family") != "lateral" and b.get("frequency_min_hz") is not None),
                       key=lambda k: camp["modes"][k]["frequency_min_hz"])
        if picks:
            page.add("<h3>Torsional and axial modes in the Campbell window</h3>"
                     "<p>Lowest torsional and axial modes, which the table above (lowest modes "
                     "overall) may not reach: their frequencies do not change with speed.</p>")
            rows = [[page.text("campbell.json", f"modes.{k}.mode"),
                     page.text("campbell.json", f"modes.{k}.family"),
                     page.num("campbell.json", f"modes.{k}.frequency_min_hz", ".4f"),
                     page.num("campbell.json", f"modes.{k}.frequency_min_hz", ".4g", 60.0)]
                    for k in picks]
            page.add(_table(["mode", "family", "f (Hz)", _fixed("60 f (rpm where 1× meets it)")], rows, "narrow"))
    page.end()


def _campbell_section(page: _Page, operating_rpm: float | None) -> None:
    rel = "campbell.json"
    c = page.load(rel)
    if not isinstance(c, dict):
        return
    page.section("campbell", "Campbell diagram and critical speeds",
                 [rel, "campbell.png", "critical_speeds.csv"])
    speeds = c.get("critical_speeds") or []
    orders = c.get("orders") or []
    page.add("<p>Every mode below " + page.num(rel, "fmax_hz", ".3g") + _fixed(" Hz")
             + " (the highest excitation order at the top speed plus a margin), between "
             + page.num(rel, "rpm.0", ".4g") + " and " + page.num(rel, f"rpm.{len(c['rpm']) - 1}", ".4g")
             + _fixed(" rpm") + "; excitation orders "
             + ", ".join(page.num(rel, f"orders.{k}", "g") + _fixed("×") for k in range(len(orders)))
             + ". A critical speed is a crossing of an order line with a mode: running there "
               "excites that mode resonantly.</p>")
    page.figure("campbell.png", "Campbell diagram: mode frequencies against rotary speed, "
                "families in colour, lateral forward whirl solid and backward dashed, order "
                "lines black, critical speeds marked (torsional and axial labelled with mode and rpm).")

    def row(k: int) -> list[str]:
        key = f"critical_speeds.{k}"
        near = (operating_rpm is not None and
                abs(speeds[k]["rpm"] - operating_rpm) <= NEAR_OPERATING * operating_rpm)
        return [page.num(rel, f"{key}.rpm", ".1f") + (_fixed(" ◀ near operating speed") if near else ""),
                page.num(rel, f"{key}.rad_s", ".2f"), page.num(rel, f"{key}.frequency_hz", ".4f"),
                page.num(rel, f"{key}.order", "g") + _fixed("×"), page.text(rel, f"{key}.mode"),
                page.text(rel, f"{key}.family"), page.text(rel, f"{key}.whirl", "–")]

    head = ["rpm", "rad/s", "f (Hz)", "order", "mode", "family", "whirl"]
    main = [k for k, s in enumerate(speeds) if s["family"] != "lateral"]
    lateral = [k for k, s in enumerate(speeds) if s["family"] == "lateral"]
    if operating_rpm is not None:
        page.add("<p>Rows marked ◀ lie within " + _fixed(f"{100 * NEAR_OPERATING:g} %")
                 + " of the operating speed, " + page.num("modes.json", "rpm", ".4g")
                 + _fixed(" rpm") + ".</p>")
    page.add("<h3>Torsional and axial critical speeds</h3>")
    page.add(_table(head, [row(k) for k in main]) if main else
             "<p>No torsional or axial mode meets an order line in this speed range.</p>")
    if lateral:
        page.add("<details><summary>Lateral critical speeds (forward and backward whirl)</summary>"
                 + _table(head, [row(k) for k in lateral])
                 + "</details>")
    page.end()


def _transient_section(page: _Page, folders: list[tuple[str, str]]) -> None:
    if not folders:
        return
    page.section("transients", "Transient response to lateral excitation",
                 [f"{p}summary.json" for _, p in folders])
    first = folders[0][1] + "summary.json"
    ks = [str(k) for k in (page.load(first) or {}).get("modes", [])]
    head = ["case", "amplitude", "full model DOF", "full model wall time (s)", "solver status"]
    head += [f"RMS error, {page.num(first, f'modes.{j}', 'd')} modes" for j in range(len(ks))]
    rows = []
    for case, p in folders:
        rel = p + "summary.json"
        status = page.text(rel, "solver_status", "ok")
        if page.value(rel, "t_reached_s") is not None:
            status += " at t = " + page.num(rel, "t_reached_s", ".4g") + _fixed(" s")
        rows.append([page.text(rel, "case"),
                     page.num(rel, "amplitude", ".3g") + " " + page.text(rel, "amplitude_unit", ""),
                     page.num(rel, "full.dof", "d"), page.num(rel, "full.wall_time_s", ".2f"),
                     status]
                    + [page.num(rel, f"rms_error_reduced_vs_full.{k}", ".3f") for k in ks])
        page.add(_interrupted_note(page, rel))
    page.add("<p>Lateral displacement at the observed node: the full model against reduced "
             "models that keep the lowest complex modes. The error is the RMS of the difference "
             "over the RMS of the full response (" + _fixed("0 = identical") + ").</p>")
    page.add(_table(head, rows))
    page.add('<div class="grid">')
    for case, p in folders:
        page.figure(p + "lateral_node.png", f"Lateral response, full against reduced ({_e(case)}).")
    page.add("</div>")
    extra = [(case, p + f) for case, p in folders for f in ("axial_response.png", "torsional_response.png")]
    if any((page.root / x).exists() for _, x in extra):
        page.add('<details><summary>axial and torsional response caused by the lateral motion</summary>'
                 '<div class="grid">')
        for case, x in extra:
            kind = "Axial" if "axial" in x else "Torsional"
            page.figure(x, f"{kind} bit motion ({_e(case)}).")
        page.add("</div></details>")
    page.end()


#: stick-slip metrics quoted: (label, key, format, scale, unit)
STICK_SLIP_ROWS = [
    ("regime", "regime", None, 1.0, ""),
    ("model DOF (or retained modes)", "dof", "d", 1.0, ""),
    ("SSI = (ω_max − ω_min) / (2 ω_mean)", "ssi", ".2f", 1.0, ""),
    ("SSI, peak to peak", "ssi_peak_to_peak", ".2f", 1.0, ""),
    ("stick fraction", "stick_fraction", ".3f", 1.0, ""),
    ("limit-cycle period", "period_s", ".2f", 1.0, " s"),
    ("peak bit speed / table speed", "peak_ratio", ".2f", 1.0, ""),
    ("table speed", "table_speed_rad_s", ".2f", 1.0, " rad/s"),
    ("table speed", "table_speed_rad_s", ".1f", RPM_PER_RAD_S, " rpm"),
    ("bit speed, min", "bit_speed_min_rad_s", ".1f", RPM_PER_RAD_S, " rpm"),
    ("bit speed, max", "bit_speed_max_rad_s", ".1f", RPM_PER_RAD_S, " rpm"),
    ("bit speed, mean", "bit_speed_mean_rad_s", ".1f", RPM_PER_RAD_S, " rpm"),
    ("torque on bit, mean", "tob_mean_nm", ".2f", 1e-3, " kN·m"),
    ("torque on bit, min", "tob_min_nm", ".2f", 1e-3, " kN·m"),
    ("torque on bit, max", "tob_max_nm", ".2f", 1e-3, " kN·m"),
    ("metrics window (last)", "window_s", ".3g", 1.0, " s"),
    ("simulated time", "duration_s", ".3g", 1.0, " s"),
    ("solver status", "solver_status", None, 1.0, ""),
    ("time reached", "t_reached_s", ".4g", 1.0, " s"),
    ("wall time", "wall_time_s", ".1f", 1.0, " s"),
]
#: (the rows of folders written before manifests: a result declares its own, ReportSpec)


def _rows_of(page: "_Page", prefix: str, kind: str, legacy) -> list[tuple]:
    """(label, key, format, scale, unit) of a section: what the folder's result declared in its
    manifest, else ``legacy`` (folders written before manifests)."""
    spec = page.spec(prefix, kind)
    if spec is None or not spec.rows:
        return list(legacy)
    return [(r.label, r.key, r.fmt, r.scale, r.unit) for r in spec.rows]


def _interrupted_note(page: "_Page", rel: str) -> str:
    """A warning paragraph when the run in ``rel`` (its summary) stopped before its end."""
    status = page.value(rel, "solver_status")
    if status in (None, "ok"):
        return ""
    reached = page.value(rel, "t_reached_s")
    asked = page.value(rel, "duration_requested_s")
    at = ("" if reached is None else " at t = " + page.num(rel, "t_reached_s", ".4g") + _fixed(" s")
          + ("" if asked is None else " of " + page.num(rel, "duration_requested_s", ".4g")
             + _fixed(" s")))
    return (f'<p class="warn"><b>{_e(_folder_name(rel))}: the run stopped{at}</b> (solver '
            f"status: {page.text(rel, 'solver_status')}); its numbers cover the computed part "
            "and it drew no figures.</p>")


def _folder_name(rel: str) -> str:
    return rel.rpartition("/")[0] or "this run"


def _metric_cell(page: _Page, rel: str, key: str, fmt, scale, unit) -> str:
    if fmt is None:
        return page.text(rel, key)
    cell = page.num(rel, key, fmt, scale)
    return cell + (_fixed(unit) if unit and "n/a" not in cell else "")


def _stick_slip_section(page: _Page, folders: list[tuple[str, str]]) -> None:
    if not folders:
        return
    page.section("stickslip", "Stick-slip at the bit", [f"{p}summary.json" for _, p in folders])
    page.add("<p>Self-excited torsional oscillation driven by the bit law (the velocity-weakening "
             "law, or the regenerative bit's delay: the runs named regenerative); metrics over the "
             "last part of the run (the window).</p>")
    spec = _rows_of(page, folders[0][1], "stickslip", STICK_SLIP_ROWS)
    rows = [[_fixed(label)] + [_metric_cell(page, p + "summary.json", key, fmt, scale, unit)
                               for _, p in folders]
            for label, key, fmt, scale, unit in spec]
    for _, p in folders:
        page.add(_interrupted_note(page, p + "summary.json"))
    page.add(_table(["metric"] + [_e(name) for name, _ in folders], rows))
    for name, p in folders:
        page.add(f'<h3>{_e(name)}</h3><div class="grid">')
        page.figure(p + "fig14_bit_speed.png", "Bit and table speed over the metrics window "
                    "(rad/s, rpm on the right).")
        page.figure(p + "fig16_phase_plane.png", "Phase plane of the bit: the limit cycle.")
        page.figure(p + "fig15_torque_on_bit.png", "Torque on bit.")
        page.figure(p + "bit_axial_motion.png", "Axial bit motion about the static state.")
        page.add("</div>")
        rest = [p + f for f in ("fig12_table_speed.png", "fig13_speed_200m_above_bit.png")]
        if any((page.root / x).exists() for x in rest):
            page.add('<details><summary>speed at the table and above the bit</summary><div class="grid">')
            page.figure(rest[0], "Speed at the rotary table.")
            page.figure(rest[1], _fixed("Speed 200 m above the bit (cf. Fig. 13)."))
            page.add("</div></details>")
    page.end()


def _convergence_section(page: _Page, files: list[str]) -> None:
    docs = [(rel, page.load(rel)) for rel in files]
    docs = [(rel, d) for rel, d in docs if isinstance(d, dict) and isinstance(d.get("levels"), list)]
    if not docs:
        return
    page.section("convergence", "Mesh convergence", [rel for rel, _ in docs])
    for rel, d in docs:
        page.add(f"<h3>{_e(Path(rel).stem)}</h3>")
        if "verdict" in d:
            page.add("<p><b>verdict:</b> " + page.text(rel, "verdict")
                     + ("; " + page.text(rel, "reason") if "reason" in d else "") + "</p>")
        levels = [lv if isinstance(lv, dict) else {} for lv in d["levels"]]
        columns = []  # scalar entries of each level, and of dicts one level down ("metrics.ssi")
        for lv in levels:
            for k, v in lv.items():
                items = ([(f"{k}.{k2}", v2) for k2, v2 in v.items()] if isinstance(v, dict)
                         else [(k, v)])
                for name, v2 in items:
                    if name not in columns and (isinstance(v2, (int, float, str)) or v2 is None):
                        columns.append(name)
        rows = []
        for i, lv in enumerate(levels):
            cells = []
            for k in columns:
                try:
                    v = _lookup(lv, k)
                except (KeyError, IndexError, ValueError, TypeError):
                    v = None
                if isinstance(v, str):
                    cells.append(page.text(rel, f"levels.{i}.{k}"))
                elif isinstance(v, int) and not isinstance(v, bool):
                    cells.append(page.num(rel, f"levels.{i}.{k}", "d"))
                else:
                    cells.append(page.num(rel, f"levels.{i}.{k}", ".4g"))
            rows.append(cells)
        page.add(_table([_e(c) for c in columns], rows))
    page.end()


def _control_section(page: _Page, folders: list[tuple[str, str]]) -> None:
    if not folders:
        return
    page.section("control", "Top-drive control and stability maps",
                 [f"{p}summary.json" for _, p in folders] + [f"{p}stability.csv" for _, p in folders])
    page.add("<p>The same string and bit turned by a top drive with each controller, from the "
             "paper's start; the linear stability map says where steady drilling self-excites "
             "(" + _fixed("growth rate of the least stable mode > 0") + ") without a time simulation.</p>")
    rows_spec = [
        ("controller", "controller.type", None, 1.0, ""),
        ("kp", "controller.kp", ".4g", 1.0, " N·m·s/rad"),
        ("ki", "controller.ki", ".4g", 1.0, " N·m/rad"),
        ("regime", "regime", None, 1.0, ""),
        ("SSI", "ssi", ".2f", 1.0, ""),
        ("stick fraction", "stick_fraction", ".3f", 1.0, ""),
        ("peak bit speed / set point", "peak_ratio", ".2f", 1.0, ""),
        ("bit speed, min", "bit_speed_min_rad_s", ".1f", RPM_PER_RAD_S, " rpm"),
        ("peak motor torque", "motor_torque_max_nm", ".2f", 1e-3, " kN·m"),
        ("torque on bit, mean", "tob_mean_nm", ".2f", 1e-3, " kN·m"),
    ]
    rows = [[_e(label)] + [_metric_cell(page, p + "summary.json", key, fmt, scale, unit)
                           for _, p in folders]
            for label, key, fmt, scale, unit in rows_spec]
    stab = []
    for _, p in folders:
        rel = p + "stability.csv"
        counts = stability_counts(_read_csv(page.root / rel))
        if counts["points"]:
            stab.append(page.num(rel, "unstable_points", "d", value=counts["unstable_points"])
                        + " of " + page.num(rel, "points", "d", value=counts["points"])
                        + " (" + page.num(rel, "buckled_points", "d", value=counts["buckled_points"])
                        + " buckled, outside the model)")
        else:
            stab.append('<span class="na">n/a</span>')
    rows.append(["linearly unstable map points"] + stab)
    # a folder with only a stability map (or only a simulation) shows only what it has
    rows = [r for r in rows if any("n/a" not in c for c in r[1:])]
    page.add(_table(["", *(_e(name) for name, _ in folders)], rows))
    for name, p in folders:
        page.add(f'<h3>{_e(name)}</h3><div class="grid">')
        page.figure(p + "stability.png", f"Linear stability map, {_e(name)}: growth rate over WOB × "
                    "rpm (red unstable, black boundary).")
        page.figure(p + "top_drive.png", f"Top drive, {_e(name)}: speeds and torques.")
        page.figure(p + "sticking.png", f"{_e(name)}: where along the string it sticks (depth "
                    "against time, dark where stuck), the surface torque and the speeds.")
        page.add("</div>")
    page.end()


def _regenerative_folders(root: Path) -> list[tuple[str, str]]:
    """Folders under ``root`` (itself included) whose stability.csv is a regenerative bit's."""
    out = []
    for csv_path in sorted(root.glob("**/stability.csv")):
        try:
            with csv_path.open() as fh:
                header = fh.readline()
        except OSError:
            continue
        if header.startswith("rop_m_per_h,"):
            rel = csv_path.parent.relative_to(root).as_posix()
            out.append((csv_path.parent.name or "stability", "" if rel == "." else rel + "/"))
    return out


# ----------------------------------------------------------------------------- discovery


def _subfolders(page: "_Page", pattern: str) -> list[tuple[str, str]]:
    root = page.root
    out = []
    for d in sorted(root.glob(pattern)):
        prefix = d.relative_to(root).as_posix() + "/"
        if d.is_dir() and (d / "summary.json").exists() and page.listed(prefix + "summary.json"):
            out.append((d.name, prefix))
    return out


#: section ids the page has a layout of its own for (any other is drawn from its ReportSpec)
LAYOUTS = ("model", "modes", "campbell", "transients", "stickslip", "convergence", "control")
#: how deep below the folder the page looks for manifests (a recommend folder: one per controller)
MANIFEST_DEPTH = 3


def _manifest_entries(page: "_Page") -> list[tuple[str, str, dict]]:
    """(folder prefix, kind, entry) of every manifest in the folder and below it."""
    found = []
    for path in sorted(page.root.rglob(MANIFEST)):
        rel = path.parent.relative_to(page.root)
        if len(rel.parts) > MANIFEST_DEPTH:
            continue
        prefix = "" if not rel.parts else rel.as_posix() + "/"
        for kind, entry in (page.manifest(prefix) or {"results": {}})["results"].items():
            if isinstance(entry, dict):
                found.append((prefix, kind, entry))
    return found


def _truthy(page: "_Page", rel: str, key: str) -> bool:
    v = page.value(rel, key)
    return bool(v) and (not isinstance(v, (list, tuple)) or len(v) > 0)


def _parts(page: "_Page", rel: str, parts, item: str | None = None) -> str:
    """The markup of declared Parts quoted from ``rel`` (``item``: a table row's key)."""
    out = []
    for part in parts:
        if part.unless and _truthy(page, rel, part.unless):
            continue
        if not part.key:
            out.append(_fixed(part.text) if part.fixed else html.escape(part.text, quote=False))
            continue
        key = part.key if item is None else part.key.replace("{item}", item)
        if part.fmt is None:
            out.append(page.text(rel, key))
        else:
            out.append(page.num(rel, key, part.fmt, part.scale) + _e(part.unit))
    return "".join(out)


def _block(page: "_Page", rel: str, block) -> str:
    """A declared Paragraph or Table of the result whose summary is ``rel``."""
    if isinstance(block, Table):
        items = page.value(rel, block.each)
        if not isinstance(items, dict):
            return ""
        rows = [[_e(str(item).replace("_", " "))] + [_parts(page, rel, (c,), str(item))
                                                      for c in block.cells] for item in items]
        return _table(list(block.header), rows)
    if block.when and not _truthy(page, rel, block.when):
        return ""
    return "<p>" + _parts(page, rel, block.parts) + "</p>"


def _declared_section(page: "_Page", items: list[tuple[str, ReportSpec]]) -> None:
    """A section drawn from what results declared (ReportSpec): one column of quoted rows per
    folder, then each folder's heading, paragraphs, tables and figures. ``items``: (folder
    prefix, spec), one section id."""
    first = items[0][1]
    page.section(first.section, first.title, [p + spec.summary for p, spec in items])
    if first.intro:
        page.add(f"<p>{_e(first.intro)}</p>")
    if first.intro_parts:
        page.add("<p>" + _parts(page, items[0][0] + first.summary, first.intro_parts) + "</p>")
    for p, spec in items:
        page.add(_interrupted_note(page, p + spec.summary))
    names = [_e(p.rstrip("/") or (page.root.name or "results")) for p, _ in items]
    rows = []
    for r in first.rows:
        rows.append([_fixed(r.label)] + [_metric_cell(page, p + spec.summary, r.key, r.fmt,
                                                      r.scale, r.unit) for p, spec in items])
    rows = [r for r in rows if any("n/a" not in c for c in r[1:])]
    if rows:
        page.add(_table(["", *names] if len(items) > 1 else ["", ""], rows, "kv"))
    for (p, spec), name in zip(items, names):
        rel = p + spec.summary
        folder = p.rstrip("/").rpartition("/")[2] or (page.root.name or "results")
        if spec.heading:
            page.add(f"<h3>{page.text(rel, spec.heading)}</h3>")
        elif spec.folder_heading:
            page.add(f"<h3>{_e(folder)}</h3>")
        elif len(items) > 1 and (spec.figures or spec.details):
            page.add(f"<h3>{name}</h3>")
        for block in spec.blocks:
            page.add(_block(page, rel, block))
        page.add('<div class="grid">')
        for file, caption in spec.figures:
            page.figure(p + file, _e(caption.replace("{folder}", folder)))
        page.add("</div>")
        if any(page.listed(p + f) and (page.root / (p + f)).exists() for f, _ in spec.details):
            page.add('<details><summary>more figures</summary><div class="grid">')
            for file, caption in spec.details:
                page.figure(p + file, _e(caption.replace("{folder}", folder)))
            page.add("</div></details>")
    page.end()


#: declared sections drawn first, in this order (then the others as the folders list them)
DECLARED_ORDER = ("regenerative", "torque-drag")


def build_report(results_dir) -> str:
    """The HTML text of the report of ``results_dir``."""
    root = Path(results_dir)
    if not root.is_dir():
        raise NoResultsError(f"{root}: not a directory")
    page = _Page(root)
    top = page.load("summary.json")
    top = top if isinstance(top, dict) else {}
    entries = _manifest_entries(page)
    kinds = {kind for p, kind, _ in entries if p == ""}
    transients = [(name.removeprefix("transient_"), p) for name, p in _subfolders(page, "transient_*")]
    stick = [(name.removeprefix("stickslip_") + " model", p)
             for name, p in _subfolders(page, "stickslip_*")]
    control = _subfolders(page, "control/*")
    control += [(d.name, d.relative_to(root).as_posix() + "/") for d in sorted(root.glob("control/*"))
                if d.is_dir() and not (d / "summary.json").exists() and (d / "stability.csv").exists()
                and page.listed(d.relative_to(root).as_posix() + "/stability.csv")]
    declared_here = any(p == "" and e.get("report", {}).get("section") not in LAYOUTS
                        for p, _, e in entries if isinstance(e.get("report"), dict))
    if "case" in top:  # a `dsfem transient --out DIR` folder
        transients.append((top["case"], ""))
    elif "ssi" in top or "regime" in top:  # a `dsfem simulate --out DIR` folder
        (control if top.get("controller") else stick).append((root.name or "run", ""))
    elif (root / "stability.csv").exists() and page.listed("stability.csv") and not declared_here \
            and "free_points" not in top and "stability" in (kinds or {"stability"}):
        control.append((root.name or "stability", ""))
    regenerative = _regenerative_folders(root)
    control = [c for c in control if c not in regenerative]
    # `dsfem simulate` runs of a [bit.rock] config under rgd/ (make run): with the stick-slip runs
    stick += [("regenerative " + name, p) for name, p in _subfolders(page, "rgd/*")
              if not (root / p / "stability.csv").exists()]
    convergence = sorted({p.relative_to(root).as_posix() for pattern in
                          ("convergence/**/*.json", "**/convergence.json") for p in root.glob(pattern)})
    modes = page.load("modes.json")
    operating = modes.get("rpm") if isinstance(modes, dict) else None

    _model_section(page)
    _modes_section(page)
    _campbell_section(page, operating)
    _transient_section(page, transients)
    _stick_slip_section(page, stick)
    _convergence_section(page, convergence)
    _control_section(page, control)
    declared: dict[str, list[tuple[str, ReportSpec]]] = {}
    for prefix, kind, entry in entries:
        spec = page.spec(prefix, kind)
        if spec is not None and spec.section not in LAYOUTS:
            declared.setdefault(spec.section, []).append((prefix, spec))
    order = {section: k for k, section in enumerate(DECLARED_ORDER)}
    for section in sorted(declared, key=lambda x: order.get(x, len(order))):
        _declared_section(page, declared[section])
    if not page.toc:
        raise NoResultsError(f"{root}: no dsfem results found (manifest.json, summary.json, "
                             "modes.json, campbell.json, transient_*/, stickslip_*/, control/*/, "
                             "torque_drag.json)")
    title = top.get("title") or "dsfem results"
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    nav = " · ".join(f'<a href="#{i}">{_e(t)}</a>' for i, t in page.toc)
    head_title = (page.text("summary.json", "title") if "title" in top else _e(title))
    return "\n".join([
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8" />',
        '<meta name="viewport" content="width=device-width, initial-scale=1" />',
        f"<title>dsfem report: {_e(title)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<header><h1>{head_title}</h1>",
        f'<p class="fixed meta">dsfem {_e(__version__)} report of <code>{_e(root.resolve())}</code>, '
        f"built {_e(stamp)}. Each section names the files it was built from.</p>",
        f"<nav>{nav}</nav></header><main>",
        *page.parts,
        "</main></body></html>",
        "",
    ])


def write_report(results_dir, path=None) -> Path:
    """Write DIR/report.html (or ``path``); returns the path."""
    text = build_report(results_dir)
    out = Path(results_dir) / REPORT_NAME if path is None else Path(path)
    tmp = out.with_name(out.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(out)
    except OSError as err:  # name the file asked for, not the temporary one
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise OSError(err.errno, err.strerror or str(err), str(out)) from None
    return out


_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;margin:0;
color:#1d232a;background:#fff;line-height:1.45}
header{background:#1f3a5a;color:#fff;padding:14px 28px}
header h1{margin:0 0 4px 0;font-size:1.45em}
header .meta{margin:0 0 6px 0;font-size:.85em;opacity:.85}
header code{color:#fff}
nav a{color:#cfe3ff;margin-right:4px;text-decoration:none}
main{max-width:1120px;margin:0 auto;padding:8px 28px 40px}
section{border-bottom:1px solid #dde3ea;padding:6px 0 18px}
h2{color:#1f3a5a;margin:18px 0 4px}
h3{margin:16px 0 6px;font-size:1.05em}
p.src{font-size:.8em;color:#667;margin:0 0 8px}
table{border-collapse:collapse;margin:8px 0 12px;font-size:.9em}
th,td{border:1px solid #d5dbe2;padding:3px 9px;text-align:left;vertical-align:top}
th{background:#eef2f6}
tbody tr:nth-child(even){background:#f8fafc}
table.kv td:first-child{color:#445}
td .q,td .na{font-variant-numeric:tabular-nums}
.na{color:#99a}
figure{margin:10px 0 16px}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(460px,1fr));gap:4px 18px;align-items:start}
.grid table{margin-top:10px}
figure img{max-width:100%;height:auto;border:1px solid #e3e7ec}
figcaption{font-size:.85em;color:#445}
details{margin:8px 0}
p.warn{background:#fff4e0;border-left:4px solid #e0a030;padding:4px 10px}
summary{cursor:pointer;color:#1f3a5a}
code{font-size:.9em}
"""
