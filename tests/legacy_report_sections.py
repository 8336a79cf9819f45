"""The report page's torque & drag and regenerative-bit sections as they were written by hand,
before their results declared them (ReportSpec): the reference the declared sections are
checked against (tests/test_wells.py, tests/test_delay_stability.py), so that moving them to
declarations left the page's content as it was."""

from __future__ import annotations

import re

from dsfem.io.report import _Page, _e, _fixed, _read_csv, _regenerative_folders, _table  # noqa: F401


def _regenerative_section(page: _Page, folders: list[tuple[str, str]]) -> None:
    """Stability maps of the regenerative bit (``dsfem stability`` on a [bit.rock] config):
    their stability.csv has the column rop_m_per_h (docs/theory/regenerative_bit.md)."""
    if not folders:
        return
    page.section("regenerative", "Regenerative bit: linear stability with the delay",
                 [f"{p}stability.csv" for _, p in folders])
    page.add("<p>Steady drilling with the regenerative (Richard, Germay &amp; Detournay) bit: each "
             "blade cuts the surface the blade before it left, a delay that couples the axial and "
             "torsional motion. The maps give the growth rate of the least stable characteristic "
             "root of the delay system (" + _fixed("> 0: steady drilling is unstable") + ").</p>")
    for name, p in folders:
        rel = p + "stability.csv"
        rows = _read_csv(page.root / rel)
        unstable = sum(1 for r in rows if r.get("growth_rate_1_s") not in (None, "", "nan")
                       and float(r["growth_rate_1_s"]) > 0)
        page.add(f"<h3>{_e(name)}</h3><p>" + page.num(rel, "unstable_points", "d", value=unstable)
                 + " of " + page.num(rel, "points", "d", value=len(rows)) + " points unstable.</p>")
        page.figure(p + "stability.png", f"Regenerative bit, {_e(name)}: growth rate of the least "
                    "stable root over the rate of penetration (or WOB) and rpm.")
    page.end()



def _torque_drag_section(page: _Page, files: list[str]) -> None:
    """Torque & drag of a real well (torque_drag.json of `dsfem torque-drag --out`): the four
    operations from the result's summary, and the figures it lists (with the well's views when
    `dsfem well --out` wrote them into the same folder)."""
    docs = [(rel, page.load(rel)) for rel in files]
    docs = [(rel, d) for rel, d in docs if isinstance(d, dict) and isinstance(d.get("operations"), dict)]
    if not docs:
        return
    page.section("torque-drag", "Torque and drag", [rel for rel, _ in docs])
    for rel, d in docs:
        folder = rel.rpartition("/")[0]
        prefix = folder + "/" if folder else ""
        page.add(f"<h3>{page.text(rel, 'title')}</h3>")
        page.add("<p>" + page.text(rel, "model") + "-string model, bit at "
                 + page.num(rel, "bit_depth_m", ".1f") + " m MD (TVD " + page.num(rel, "tvd_bit_m", ".1f")
                 + " m), WOB " + page.num(rel, "wob_n", ".1f", 1e-3) + " kN, torque on bit "
                 + page.num(rel, "bit_torque_nm", ".2f", 1e-3) + " kN·m.</p>")
        rows = [[_e(op.replace("_", " ")),
                 page.num(rel, f"operations.{op}.hook_load_n", ".1f", 1e-3),
                 page.num(rel, f"operations.{op}.surface_torque_nm", ".2f", 1e-3),
                 page.num(rel, f"max_side_force_n_per_m.{op}", ".0f")]
                for op in d["operations"]]
        page.add(_table(["operation", "hook load (kN)", "surface torque (kN·m)",
                         "largest side force (N/m)"], rows))
        if isinstance(d.get("buckling"), dict):
            page.add("<p>Buckling of the string lying in the hole (stiff string, drilling): WOB "
                     + page.num(rel, "buckling.wob_n", ".1f", 1e-3) + " kN, starting at "
                     + page.num(rel, "buckling.md_m", ".0f") + " m MD in " + page.text(rel, "buckling.section")
                     + "; compression there " + page.num(rel, "buckling.compression_n", ".1f", 1e-3)
                     + " kN against Dawson–Paslay " + page.num(rel, "buckling.dawson_paslay_n", ".1f", 1e-3)
                     + " kN and the curved-hole criterion " + page.num(rel, "buckling.curved_hole_n", ".1f", 1e-3)
                     + " kN" + ("" if d["buckling"].get("resolved") else
                               " (not resolved by the mesh: elements longer than the buckle's half-wavelength)")
                     + ".</p>")
        page.add('<div class="grid">')
        for name in ("well_path.png", "well_3d.png"):
            page.figure(prefix + name, "The well path: plan view and vertical section."
                        if name == "well_path.png" else "The well path in 3D.")
        for name in d.get("figures") or []:
            caption = ("Broomstick chart: hook load against bit depth tripping out (pick-up) and in "
                       "(slack-off) at each friction factor, and rotating off bottom."
                       if "broomstick" in name else
                       "Effective tension, torque and side force along the string, per operation.")
            page.figure(prefix + str(name), caption)
        page.add("</div>")
    page.end()




def _content(markup: str) -> str:
    """Markup without grid wrappers and white space between tags (layout, not content)."""
    return re.sub(r">\s+<", "><", re.sub(r'<div class="grid">|</div>', "", markup))


def section_html(page_text: str, ident: str) -> str:
    """The content of section ``ident`` of a page."""
    match = re.search(rf'<section id="{re.escape(ident)}">.*?</section>', page_text, re.S)
    assert match, f"no section {ident!r}"
    return _content(match.group(0))


def legacy_section(root, draw, *args) -> str:
    """The section a legacy layout ``draw`` makes of the folder ``root``."""
    page = _Page(root)
    draw(page, *args)
    return _content("\n".join(page.parts))
