"""Campbell diagram (dsfem.analysis.modes.campbell): frequency window, mode branches, critical speeds,
the CLI's files and JSON, and the figure."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import dsfem
from dsfem.cli import main
from dsfem.analysis.modes import campbell
from dsfem.analysis import modes as modal
from conftest import PAPER

SPEEDS = np.linspace(0.0, 200.0, 21)


@pytest.fixture(scope="module")
def diagram(paper):
    return modal.campbell(paper, SPEEDS, orders=(1, 3))


def test_first_torsional_mode_meets_1x_at_16_3_rpm(diagram):
    """f_T1 = 0.2714 Hz, so the 1× line f = rpm/60 meets it at 16.3 rpm."""
    hits = [c for c in diagram.critical_speeds() if c["mode"] == "T1" and c["order"] == 1]
    assert len(hits) == 1
    c = hits[0]
    assert c["family"] == "torsional" and c["whirl"] is None
    assert c["frequency_hz"] == pytest.approx(0.2714, abs=5e-5)
    assert round(c["rpm"], 1) == 16.3
    assert c["rad_s"] == pytest.approx(c["rpm"] * np.pi / 30, rel=1e-12)


def test_window_holds_every_mode_below_the_top_excitation(paper, diagram):
    """Default window: 3× at 200 rpm = 10 Hz, + 10 %. Every mode of the full eigenproblem below
    it is a branch, torsional and axial included (0.27, 0.64, 1.61, 2.74, 3.14 Hz)."""
    assert diagram.fmax_hz == pytest.approx(1.1 * 3 * 200 / 60)
    top = modal.modes(paper, rpm=200.0)
    inside = np.sort(top.frequencies_hz[top.frequencies_hz <= diagram.fmax_hz])
    at_top = np.sort([b.frequencies_hz[-1] for b in diagram.branches])
    np.testing.assert_allclose(at_top, inside, rtol=1e-12)
    families = {b.family for b in diagram.branches}
    assert families == {"torsional", "axial", "lateral"}
    firsts = {b.name: b.frequencies_hz[0] for b in diagram.branches if b.number <= 3}
    for name, f in [("T1", 0.2714), ("A1", 0.6378), ("T2", 1.611), ("A2", 2.748), ("T3", 3.157)]:
        assert firsts[name] == pytest.approx(f, abs=2e-3)


def test_branches_follow_one_mode_and_whirl_is_labelled(diagram):
    """Torsional and axial frequencies do not depend on the speed (no gyroscopic term), lateral
    pairs start together at 0 rpm and split with the forward member above the backward."""
    lateral = {}
    for b in diagram.branches:
        if b.family == "lateral":
            assert b.whirl in ("forward", "backward")
            lateral.setdefault(b.number, {})[b.whirl] = b.frequencies_hz
        else:
            assert b.whirl is None
            np.testing.assert_allclose(b.frequencies_hz, b.frequencies_hz[0], rtol=1e-9)
    assert lateral and all(set(p) == {"forward", "backward"} for p in lateral.values())
    for pair in lateral.values():
        assert pair["forward"][0] == pytest.approx(pair["backward"][0], rel=1e-8)
        assert np.all(pair["forward"][1:] > pair["backward"][1:])
    for i in range(1, SPEEDS.size):  # the sorted per-speed labels carry the whirl
        assert all((w is not None) == (f == "lateral")
                   for f, w in zip(diagram.families[i], diagram.whirl[i]))


def test_torsional_and_axial_critical_speeds_are_60_f_over_order(diagram):
    """Independent of the interpolation: a speed-independent mode f meets order n at 60 f / n,
    once, for every such speed inside the range; nothing else is listed for it."""
    listed = {(c["mode"], c["order"]): c["rpm"] for c in diagram.critical_speeds()
              if c["family"] != "lateral"}
    expected = {}
    for b in diagram.branches:
        if b.family == "lateral":
            continue
        for n in diagram.orders:
            r = 60.0 * b.frequencies_hz[0] / n
            if r <= SPEEDS[-1]:
                expected[(b.name, n)] = r
    assert set(listed) == set(expected)
    for key, r in expected.items():
        assert listed[key] == pytest.approx(r, rel=1e-9)


def test_lateral_critical_speeds_lie_on_their_mode(paper, diagram):
    """At a listed lateral critical speed, the eigenproblem solved there puts that mode on the
    order line (interpolation error of the 10 rpm grid, far below the line width)."""
    lateral = [c for c in diagram.critical_speeds() if c["family"] == "lateral"]
    assert len(lateral) > 50
    for c in lateral[::25]:
        again = campbell(paper, [c["rpm"]], orders=diagram.orders, fmax_hz=diagram.fmax_hz)
        f = {b.name: b.frequencies_hz[0] for b in again.branches}[c["mode"]]
        assert f == pytest.approx(c["order"] * c["rpm"] / 60.0, abs=1e-5)
        assert f == pytest.approx(c["frequency_hz"], abs=1e-5)


def test_count_and_fmax_narrow_the_window(paper):
    c = modal.campbell(paper, [0.0, 100.0], count=5, orders=(1,))
    assert len(c.branches) == 5 and c.frequencies_hz.shape == (2, 5)
    np.testing.assert_allclose(c.frequencies_hz[1], modal.modes(paper, rpm=100, count=5).frequencies_hz,
                               rtol=1e-12)
    narrow = modal.campbell(paper, [0.0, 100.0], orders=(1,), fmax_hz=0.3)
    assert narrow.fmax_hz == 0.3
    assert max(np.nanmin(b.frequencies_hz) for b in narrow.branches) <= 0.3
    assert "T1" in {b.name for b in narrow.branches}
    with pytest.raises(ValueError, match="orders"):
        modal.campbell(paper, [0.0, 100.0], orders=(0,))


def test_cli_writes_critical_speeds_csv_and_json(tmp_path, capsys):
    out = tmp_path / "camp"
    assert main(["campbell", str(PAPER), "--rpm", "0:200:21", "--orders", "1,3", "--out", str(out),
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"rpm", "orders", "fmax_hz", "modes", "critical_speeds"}
    assert doc == json.loads((out / "campbell.json").read_text())
    with (out / "critical_speeds.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(doc["critical_speeds"]) > 100
    for row, c in zip(rows, doc["critical_speeds"]):
        assert (row["mode"], row["family"], row["whirl"] or None) == (c["mode"], c["family"], c["whirl"])
        assert float(row["order"]) == c["order"]
        assert float(row["rpm"]) == pytest.approx(c["rpm"], abs=1e-6)
    t1 = [r for r in rows if r["mode"] == "T1" and float(r["order"]) == 1]
    assert len(t1) == 1 and round(float(t1[0]["rpm"]), 1) == 16.3
    names = {m["mode"] for m in doc["modes"]}
    assert {"T1", "A1", "L1F", "L1B"} <= names
    assert (out / "campbell.png").read_bytes()[:4] == b"\x89PNG"


def test_cli_campbell_needs_out_or_json(capsys):
    assert main(["campbell", str(PAPER), "--rpm", "0:100:2"]) == 2
    assert "--out" in capsys.readouterr().err


def test_figure_colours_families_and_marks_every_crossing(diagram):
    from matplotlib.colors import to_hex

    from dsfem.io.plots import FAMILY_COLOR, _pyplot

    fig = diagram.plot()
    ax = fig.axes[0]
    labels = ax.get_legend_handles_labels()[1]
    for label in ("torsional", "axial", "lateral, forward whirl", "lateral, backward whirl"):
        assert label in labels
    colours = {to_hex(FAMILY_COLOR[f]) for f in ("torsional", "axial", "lateral")}
    assert len(colours) == 3
    assert ax.get_ylim() == pytest.approx((0.0, diagram.fmax_hz))
    fig.canvas.draw()
    rad_s = [a for a in ax.child_axes if a.get_xlabel() == "rad/s"]
    assert len(rad_s) == 1
    np.testing.assert_allclose(rad_s[0].get_xlim(), np.array(ax.get_xlim()) * np.pi / 30)
    # one single-point marker line per critical speed (plus three legend proxies without data)
    points = [ln for ln in ax.lines if len(ln.get_xdata()) == 1 and ln.get_marker() in "^vo"]
    assert len(points) == len(diagram.critical_speeds())
    _pyplot().close(fig)


def test_free_top_drive_rigid_rotation_is_not_a_branch():
    """Undamped with a top drive, 0 rpm gives a 0 Hz rigid-body rotation (eigh, round-off) that
    the state-space route at speed does not: it must not shift the torsional branches."""
    from dsfem.model.drillstring import Model

    drive = dsfem.load(PAPER.with_name("soft_speed.toml")).config.with_damping(rayleigh_beta=0.0)
    model = Model(drive)
    assert model.has_top_drive and not model.damped
    still = modal.modes(model, rpm=0)
    assert still.families[0] == "torsional" and still.frequencies_hz[0] < 1e-5
    c = modal.campbell(model, [0.0, 100.0, 200.0], orders=(1,))
    torsional = [b for b in c.branches if b.family == "torsional"]
    assert torsional and torsional[0].frequencies_hz[0] > 0.1
    for b in torsional:
        np.testing.assert_allclose(b.frequencies_hz, b.frequencies_hz[1], rtol=1e-6)
