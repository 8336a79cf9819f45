"""The results page (dsfem.io.report, `dsfem run` / `dsfem report DIR`): it parses, every figure is
embedded, every number it quotes equals its source, and a headless browser draws it."""

import base64
import csv
import json
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

import dsfem
from dsfem.cli import main
from dsfem.analysis.modes import BucklingError, check_stable_statics
from dsfem.model.drillstring import Model
from dsfem.io.report import build_report
from conftest import EXAMPLES, PAPER

VOID = {"meta", "img", "br", "hr", "link", "input", "source", "wbr", "col", "area", "base"}


def coarse(src: Path, dst: Path) -> Path:
    """The example with a coarse mesh (12 + 3 elements; the transients excite node 10) so a
    whole run takes seconds."""
    text = src.read_text()
    assert text.count("elements = 18") == 1 and text.count("elements = 6") == 1
    dst.write_text(text.replace("elements = 6", "elements = 3").replace("elements = 18", "elements = 12"))
    return dst


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """`dsfem run` on a coarse paper string plus one controller example, as `make run` does."""
    root = tmp_path_factory.mktemp("results")
    cfg = coarse(PAPER, root.parent / "paper_coarse.toml")
    assert main(["run", str(cfg), "--duration", "3", "--out", str(root)]) == 0
    soft = coarse(EXAMPLES / "soft_speed.toml", root.parent / "soft_coarse.toml")
    ctrl = root / "control" / "soft_speed"
    assert main(["simulate", str(soft), "--duration", "3", "--window", "2", "--out", str(ctrl)]) in (0, 1)
    assert main(["stability", str(soft), "--wob", "0:250e3:4", "--rpm", "20:220:4", "--out", str(ctrl)]) == 0
    return root


def page_of(root: Path) -> str:
    return build_report(root)


# ----------------------------------------------------------------------------- parsing


class _Nesting(HTMLParser):
    """Strict nesting: every non-void element closed, in order."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors = [], []

    def handle_starttag(self, tag, attrs):
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        pass

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1:]}")
        else:
            self.stack.pop()


def tree(text: str) -> ET.Element:
    assert text.startswith("<!DOCTYPE html>\n")
    return ET.fromstring(text.split("\n", 1)[1])


def test_page_parses_as_html_and_as_xml(results):
    text = (results / "report.html").read_text()  # written by `dsfem run` itself
    checker = _Nesting()
    checker.feed(text)
    checker.close()
    assert checker.errors == [] and checker.stack == []
    root = tree(text)
    ids = [s.get("id") for s in root.iter("section")]
    assert ids[:5] == ["model", "modes", "campbell", "transients", "stickslip"]
    # `dsfem run` wrote the page before the controller example existed; rebuilt, it has it
    assert "control" not in ids
    assert "control" in [s.get("id") for s in tree(page_of(results)).iter("section")]


# ----------------------------------------------------------------------------- figures


def test_every_figure_is_embedded_and_nothing_is_fetched(results):
    text = page_of(results)
    root = tree(text)
    images = list(root.iter("img"))
    assert len(images) >= 15
    for img in images:
        src = img.get("src")
        assert src.startswith("data:image/png;base64,")
        data = base64.b64decode(src.split(",", 1)[1], validate=True)
        assert data == (results / img.get("data-file")).read_bytes()
    shown = {img.get("data-file") for img in images}
    for name in ("campbell.png", "mode_shapes.png", "stickslip_full/fig14_bit_speed.png",
                 "stickslip_reduced/fig16_phase_plane.png",
                 "transient_initial-velocity/lateral_node.png",
                 "control/soft_speed/stability.png", "control/soft_speed/top_drive.png"):
        assert name in shown
    assert not list(root.iter("script")) and not list(root.iter("link"))
    for el in root.iter():
        for attr in ("src", "href", "action", "poster"):
            v = el.get(attr)
            assert v is None or v.startswith(("data:", "#")), (el.tag, v)
    assert "url(" not in text and "@import" not in text


# ----------------------------------------------------------------------------- numbers


def _source_value(root: Path, rel: str, key: str):
    if rel.endswith(".csv"):  # counts of a stability map, recomputed here
        with (root / rel).open() as fh:
            rows = list(csv.DictReader(fh))
        # a buckled point has no steady state (NaN growth): neither stable nor unstable
        return {"points": len(rows),
                "buckled_points": sum(r["buckled"] == "1" for r in rows),
                "unstable_points": sum(float(r["growth_rate_1_s"]) >= 1e-9 for r in rows)}[key]
    data = json.loads((root / rel).read_text())
    for part in key.split("."):
        data = data[int(part)] if isinstance(data, list) else data[part]
    return data


def quote_errors(root: Path, text: str) -> list[str]:
    """Every tagged number or string that differs from its source, and every digit in the
    text of the page that is neither tagged nor the page's own fixed wording."""
    errors = []
    page = tree(text)
    quoted = 0
    for el in page.iter("span"):
        cls = el.get("class", "")
        if cls not in ("q", "t"):
            continue
        quoted += 1
        value = _source_value(root, el.get("data-src"), el.get("data-key"))
        if cls == "t":
            expect = str(value)
        else:
            scale = float(el.get("data-scale"))
            expect = format(value if scale == 1.0 else value * scale, el.get("data-fmt"))
        if (el.text or "") != expect:
            errors.append(f"{el.get('data-src')}:{el.get('data-key')}: page {el.text!r}, source {expect!r}")
    if quoted < 100:
        errors.append(f"only {quoted} quoted values")

    def untagged(el):
        if el.tag in ("style", "title", "code") or el.get("class") in ("q", "t", "fixed", "na") \
                or "fixed" in (el.get("class") or "").split():
            yield el.tail or ""
            return
        yield el.text or ""
        for child in el:
            yield from untagged(child)
        yield el.tail or ""

    body = page.find("body")
    loose = re.findall(r"[^\s]*\d[^\s]*", " ".join(untagged(body)))
    if loose:
        errors.append(f"untagged numbers: {loose[:10]}")
    return errors


def test_every_number_equals_its_source(results):
    assert quote_errors(results, page_of(results)) == []


def test_a_wrong_number_is_caught(results):
    """The check above can fail: change one quoted value, or add an untagged one."""
    text = page_of(results)
    hook = json.loads((results / "summary.json").read_text())["hook_load_n"]
    right = f">{hook / 1e3:.1f}</span>"
    assert right in text
    wrong = text.replace(right, f">{hook / 1e3 + 0.1:.1f}</span>", 1)
    assert any("hook_load_n" in e for e in quote_errors(results, wrong))
    loose = text.replace("<h2>Natural frequencies</h2>", "<h2>Natural frequencies 42</h2>")
    assert any("untagged" in e for e in quote_errors(results, loose))


def test_model_summary_and_critical_speeds_on_the_page(results):
    page = tree(page_of(results))
    summary = json.loads((results / "summary.json").read_text())
    model_text = "".join(page.find(".//section[@id='model']").itertext())
    assert f"{summary['hook_load_n'] / 1e3:.1f} kN" in model_text
    assert f"{summary['buckling_wob_n'] / 1e3:.1f} kN" in model_text
    assert "drill collar" in model_text
    camp = json.loads((results / "campbell.json").read_text())
    t1 = [c for c in camp["critical_speeds"] if c["mode"] == "T1" and c["order"] == 1][0]
    rows = ["|".join(td_text.strip() for td_text in ("".join(td.itertext()) for td in tr.iter("td")))
            for tr in page.find(".//section[@id='campbell']").iter("tr")]
    assert any(r.startswith(f"{t1['rpm']:.1f}") and "|T1|torsional|" in r for r in rows)


# ----------------------------------------------------------------------------- convergence


def test_convergence_table_only_when_present(results, tmp_path):
    assert "onvergence" not in page_of(results)
    folder = tmp_path / "res"
    shutil.copytree(results, folder)
    (folder / "convergence").mkdir()
    doc = {"levels": [{"elements": 24, "peak_ratio": 2.269, "metrics": {"period_s": 3.819}},
                      {"elements": 48, "peak_ratio": 2.2702, "metrics": {"period_s": 3.8187}}],
           "verdict": "converged", "reason": "peak ratio and period move by < 0.1 % from 24 to 48"}
    (folder / "convergence" / "paper.json").write_text(json.dumps(doc))
    (folder / "convergence" / "notes.json").write_text(json.dumps({"no": "levels"}))  # not a table
    text = page_of(folder)
    sec = tree(text).find(".//section[@id='convergence']")
    assert sec is not None
    assert ["".join(th.itertext()) for th in sec.iter("th")] == ["elements", "peak_ratio",
                                                                  "metrics.period_s"]
    cells = ["".join(td.itertext()) for td in sec.iter("td")]
    assert cells == ["24", "2.269", "3.819", "48", "2.27", "3.819"]
    assert len(list(sec.iter("table"))) == 1
    assert "converged" in "".join(sec.itertext()) and doc["reason"] in "".join(sec.itertext())
    assert quote_errors(folder, text) == []


# ----------------------------------------------------------------------------- CLI


def test_report_command_on_a_simulate_folder(results, tmp_path, capsys):
    folder = results / "control" / "soft_speed"
    out = tmp_path / "soft.html"
    assert main(["report", str(folder), "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    page = tree(out.read_text())
    assert [s.get("id") for s in page.iter("section")] == ["control"]


def test_report_command_errors(tmp_path, capsys):
    assert main(["report", str(tmp_path / "missing")]) == 2
    assert "not a directory" in capsys.readouterr().err
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no dsfem results" in err[0]
    assert not (tmp_path / "report.html").exists()


# ----------------------------------------------------------------------------- buckling WOB


def _buckling_wob_by_eigenproblem(model) -> float:
    """Independent reference: K_g is linear in the tension P(x) = weight below x − W0, so
    K(W0) = K(0) − W0·G with G the geometric stiffness of a unit uniform compression, and the
    buckling WOB is 1/μ_max of G x = μ K(0) x on the lateral DOFs (one dense eigenproblem)."""
    import scipy.linalg as sla

    config = model.config
    unloaded = Model(config.with_bit(wob=0.0), lateral=True)
    unit = Model(config.with_bit(wob=1.0), lateral=True)
    lateral = unloaded.dof_family == "lateral"
    sub = np.ix_(lateral, lateral)
    k0 = unloaded.stiffness[sub]
    mu = sla.eigh(k0 - unit.stiffness[sub], k0, eigvals_only=True)
    return 1.0 / float(mu.max())


def test_buckling_wob_of_the_paper_string_brackets_the_stability_check():
    """docs/theory/borehole.md: about 170.5 kN with the bit held laterally. The model's bisection
    agrees
    with the generalized eigenproblem; just below it the static state is stable, just above it
    check_stable_statics refuses it."""
    model = dsfem.load(PAPER)
    w = model.buckling_wob
    assert w == pytest.approx(170.5e3, rel=2e-3)
    assert w == pytest.approx(_buckling_wob_by_eigenproblem(model), rel=1e-4)
    check_stable_statics(Model(model.config.with_bit(wob=0.999 * w)))
    with pytest.raises(BucklingError):
        check_stable_statics(Model(model.config.with_bit(wob=1.001 * w)))


# ----------------------------------------------------------------------------- browser


@pytest.mark.slow
def test_headless_chromium_draws_the_page(results, tmp_path):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("chromium is not installed (Debian: apt-get install -y chromium)")
    from matplotlib.image import imread

    page = results / "report.html"
    page.write_text(page_of(results))
    shot = tmp_path / "shot.png"
    run = subprocess.run([exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                          "--no-first-run", "--window-size=1200,4000", f"--screenshot={shot}",
                          page.resolve().as_uri()],
                         capture_output=True, text=True, timeout=180, check=False, cwd=tmp_path)
    assert shot.exists(), run.stderr[-2000:]
    pixels = imread(shot)[..., :3]
    assert pixels.shape[:2] == (4000, 1200)
    white = np.all(pixels > 0.97, axis=-1)
    assert white.mean() < 0.9  # text, tables and figures, not a blank page
    dark = np.all(pixels < 0.3, axis=-1)
    assert dark.mean() > 0.005  # text is drawn
    rows_used = (~white).any(axis=1)
    assert rows_used[2000:].mean() > 0.3  # the figures below the first screen were drawn too


# ----------------------------------------------------------------------------- figure units


def test_speed_figures_carry_rpm_and_torque_is_in_kNm(tmp_path):
    """Every speed axis of the stick-slip and top-drive figures has a rev/min axis beside rad/s
    that maps 1 rad/s to 30/π rpm; torque axes are in kN·m with the data in kN·m."""
    from dsfem.io.plots import _pyplot
    from dsfem.analysis.stickslip import simulate

    cfg = coarse(EXAMPLES / "soft_speed.toml", tmp_path / "soft.toml")
    res = simulate(dsfem.load(cfg), duration=2.0, window_s=1.0)
    figs = res.figures()
    speed_axes = 0
    for name, fig in figs.items():
        fig.canvas.draw()
        for ax in fig.axes:
            label = ax.get_ylabel()
            if "rad/s" in label and "rpm" not in name:
                sec = [a for a in ax.child_axes if a.get_ylabel() == "rev/min"]
                assert len(sec) == 1, (name, label)
                np.testing.assert_allclose(sec[0].get_ylim(), np.array(ax.get_ylim()) * 30 / np.pi)
                speed_axes += 1
            if "torque" in label:
                assert "kN·m" in label, (name, label)
                peak = max(np.nanmax(np.abs(ln.get_ydata())) for ln in ax.lines)
                assert peak < 50  # kN·m: the paper's torques are a few kN·m, i.e. thousands of N·m
        _pyplot().close(fig)
    assert speed_axes == 5  # Figs 12, 13, 14, 16 and the top drive's speed panel
    tob = figs["fig15_torque_on_bit"].axes[0].lines[0].get_ydata()
    np.testing.assert_allclose(tob, res.series["tob_nm"] / 1e3)
