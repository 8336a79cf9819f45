"""Stick-slip in a borehole (docs/theory/borehole.md): what simulate, the sweeps and the CLI report
about the lateral motion, and that a wall lets a string past its free buckling load be simulated."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import EXAMPLES
from dsfem.analysis.severity import SweepSettings, point_task
from dsfem.analysis.stickslip import simulate
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.drillstring import BucklingError, Model


def _bha(**bit):
    """examples/bha_whirl.toml on a coarser pipe mesh (the collar keeps its 5 m elements, so the
    stabilizer still has its node; the monitored collar nodes are renumbered to match)."""
    data = load_config(EXAMPLES / "bha_whirl.toml").to_dict()
    fewer = data["sections"][0]["elements"] - 6
    data["sections"][0]["elements"] = 6
    data["output"]["nodes"] = [k - fewer for k in data["output"]["nodes"]]
    data["bit"].update(bit)
    return config_from_dict(data)


@pytest.fixture(scope="module")
def whirling():
    return simulate(Model(_bha()), duration=6.0, window_s=3.0)


def test_summary_reports_whirl_and_contact_per_monitored_node(whirling, tmp_path):
    s = whirling.summary()
    nodes = _bha().output.nodes
    assert set(s["whirl"]) == {str(k) for k in nodes} == set(s["whirl_frequency_hz"])
    assert all(v in ("forward", "backward", "none", "chaotic") for v in s["whirl"].values())
    for key in ("contact_fraction", "max_contact_force_n", "impacts_per_s"):
        assert s[key] is not None and s[key] >= 0
    # the imbalance turns with the string and moves the collar off the axis (in the example's
    # 2° hole it lies on the low side and rocks)
    assert any(e["orbit_rms_m"] > 1e-5 for e in s["lateral"]["nodes"].values())
    paths = whirling.write(tmp_path)
    names = {p.name for p in paths}
    assert {"orbits.png", "contact_force.png", "timeseries.csv", "summary.json"} <= names
    header = (tmp_path / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header == list(whirling.columns)
    assert f"contact_force_node{nodes[-1]}_n" in header
    assert json.loads((tmp_path / "summary.json").read_text())["whirl"] == s["whirl"]


def test_default_monitored_nodes_are_the_stabilizers_and_the_lowest_free_node():
    from dsfem.analysis.whirl import monitored_nodes
    from dsfem.model.borehole import Borehole

    data = _bha().to_dict()
    del data["output"]
    model = Model(config_from_dict(data))
    hole = Borehole(model)
    free = [k + 1 for k in range(model.n_nodes) if not model.fixed[k, 1]]
    assert monitored_nodes(model, hole) == tuple(sorted({hole.stabilizers[0].node, free[-1]}))


def test_a_wall_holds_a_string_past_its_free_buckling_load():
    """Past the free buckling WOB a string in empty space is refused; in the hole it runs."""
    cfg = _bha(wob=1.2 * Model(_bha()).buckling_wob)
    data = cfg.to_dict()
    for s in data["sections"]:
        del s["hole_diameter"]
    del data["stabilizers"], data["output"]
    with pytest.raises(BucklingError):
        simulate(Model(config_from_dict(data)), duration=1.0, window_s=0.5)
    res = simulate(Model(cfg), duration=1.0, window_s=0.5)
    assert res.response.ok and res.summary()["max_contact_force_n"] is not None


def test_sweep_points_in_a_hole_are_simulated_past_buckling_with_lateral_severity():
    cfg = _bha()
    wob = 1.2 * Model(cfg).buckling_wob
    out = point_task({"wob_n": wob, "rpm": 110.0, "controller": "constant_speed"}, cfg.to_dict(),
                     {"duration_s": 2.0, "window_s": 1.0, "start": "rest", "dt_out_s": 0.01})
    assert out["solver_status"] == "ok"
    assert {"contact_fraction", "max_contact_force_n", "impacts_per_s"} <= set(out)
    assert SweepSettings  # the settings dict above is SweepSettings' fields
