"""Config parsing and validation (src/dsfem/config.py)."""

import copy
import dataclasses
import math
import tomllib
from pathlib import Path

import pytest

from dsfem.model.config import (
    Config, ConfigError, Controller, Friction, Material, config_from_dict, load_config,
)
from conftest import EXAMPLES, PAPER



@pytest.fixture
def paper_dict():
    with PAPER.open("rb") as fh:
        return tomllib.load(fh)


MINIMAL = {
    "material": {"density": 7850, "youngs_modulus": 210e9, "shear_modulus": 76.923e9},
    "sections": [{"name": "pipe", "length": 100, "outer_diameter": 0.127, "inner_diameter": 0.095, "elements": 4}],
}


def test_paper_example_values():
    cfg = load_config(PAPER)
    assert isinstance(cfg, Config) and cfg.source == str(PAPER) and cfg.title
    assert cfg.material == Material(7850.0, 210e9, 76.923e9)
    assert (cfg.environment.gravity, cfg.environment.mud_density) == (9.81, 0.0)
    pipe, collar = cfg.sections
    assert (pipe.name, pipe.length, pipe.outer_diameter, pipe.inner_diameter, pipe.elements) == (
        "drill pipe", 1000.0, 0.127, 0.095, 18)
    assert (collar.name, collar.length, collar.outer_diameter, collar.inner_diameter, collar.elements) == (
        "drill collar", 200.0, 0.2286, 0.0762, 6)
    assert pipe.material is cfg.material and collar.material is cfg.material
    assert cfg.total_length == 1200.0 and cfg.n_elements == 24
    assert (cfg.top.lateral, cfg.top.rpm, cfg.top.model, cfg.top.controller) == ("clamped", 110.0, "constant_speed", None)
    assert cfg.top.omega == pytest.approx(11.519, abs=1e-3)  # not the 10.5 rad/s printed in the paper
    assert cfg.top.torque_limit == math.inf and cfg.top.inertia is None
    bit = cfg.bit
    assert (bit.lateral, bit.axial, bit.wob, bit.formation_stiffness, bit.depth_of_cut) == (
        "clamped", "free", 100e3, 25e6, 0.001)
    assert bit.friction.law == "paper"
    assert bit.friction.as_dict() == {"mu_k": 0.04, "alpha1": 2.0, "alpha2": 1.0}
    assert bit.friction.param("alpha1") == 2.0
    with pytest.raises(KeyError):
        bit.friction.param("mu_static")
    assert not cfg.damping.any


def test_section_properties():
    pipe = load_config(PAPER).sections[0]
    od, id_ = 0.127, 0.095
    assert pipe.area == pytest.approx(math.pi * (od**2 - id_**2) / 4, rel=1e-12)
    assert pipe.area == pytest.approx(5.5795e-3, rel=1e-4)
    assert pipe.second_moment == pytest.approx(math.pi * (od**4 - id_**4) / 64, rel=1e-12)
    assert pipe.polar_moment == pytest.approx(2 * pipe.second_moment, rel=1e-12)


def test_all_examples_load():
    drives = {p.stem: load_config(p).top for p in EXAMPLES.glob("*.toml")}
    assert set(drives) >= {"khulief2007", "stiff_pi", "soft_speed", "torque_feedback"}
    assert drives["stiff_pi"].controller == Controller("stiff", 5e4, 5e4)
    assert drives["soft_speed"].controller == Controller("soft", None, None)
    assert drives["torque_feedback"].controller == Controller("torque_feedback", None, None)
    for name in ("stiff_pi", "soft_speed", "torque_feedback"):
        assert (drives[name].model, drives[name].inertia, drives[name].torque_limit) == ("drive", 500.0, 60e3)


def test_defaults():
    cfg = config_from_dict(MINIMAL)
    assert cfg.title == "" and cfg.source is None
    assert (cfg.environment.gravity, cfg.environment.mud_density) == (9.81, 0.0)
    assert (cfg.top.lateral, cfg.top.rpm, cfg.top.model, cfg.top.torque_limit) == ("clamped", 0.0, "constant_speed", math.inf)
    assert (cfg.bit.lateral, cfg.bit.axial, cfg.bit.wob, cfg.bit.formation_stiffness, cfg.bit.depth_of_cut) == (
        "clamped", "free", 0.0, 0.0, 0.0)
    assert cfg.bit.friction == Friction("paper", (("mu_k", 0.04), ("alpha1", 2.0), ("alpha2", 1.0)))
    assert not cfg.damping.any and cfg.damping.modal_ratio == 0.0
    assert isinstance(cfg.sections[0].elements, int) and isinstance(cfg.sections[0].length, float)


def test_friction_law_defaults():
    karnopp = config_from_dict({**MINIMAL, "bit": {"friction": {"law": "karnopp"}}}).bit.friction
    assert karnopp.as_dict() == {"mu_static": 0.06, "mu_kinetic": 0.04, "stribeck_speed": 1.0, "stick_band": 1e-3}
    detournay = config_from_dict({**MINIMAL, "bit": {"friction": {"law": "detournay", "bit_radius": 0.1}}}).bit.friction
    assert detournay.param("bit_radius") == 0.1 and detournay.param("intrinsic_energy") == 60e6
    assert detournay.param("regularization_speed") == 0.1


def test_drive_without_controller_table_defaults_to_auto_tuned_stiff():
    cfg = config_from_dict({**MINIMAL, "top": {"model": "drive", "inertia": 500}})
    assert cfg.top.controller == Controller("stiff", None, None)


def test_per_section_material_override(paper_dict):
    paper_dict["sections"][1]["material"] = {"density": 8000, "youngs_modulus": 200e9, "shear_modulus": 80e9}
    cfg = config_from_dict(paper_dict)
    assert cfg.sections[0].material == Material(7850.0, 210e9, 76.923e9)
    assert cfg.sections[1].material == Material(8000.0, 200e9, 80e9)
    # partial override: missing keys come from [material]
    paper_dict["sections"][1]["material"] = {"density": 7900}
    assert config_from_dict(paper_dict).sections[1].material == Material(7900.0, 210e9, 76.923e9)


def test_material_may_be_omitted_if_every_section_has_one(paper_dict):
    steel = paper_dict.pop("material")
    for section in paper_dict["sections"]:
        section["material"] = dict(steel)
    cfg = config_from_dict(paper_dict)
    assert cfg.material is None
    assert all(s.material == Material(7850.0, 210e9, 76.923e9) for s in cfg.sections)
    assert config_from_dict(cfg.to_dict()) == cfg


def test_round_trip_and_sweep_helpers():
    cfg = load_config(EXAMPLES / "stiff_pi.toml")
    assert config_from_dict(cfg.to_dict(), source=cfg.source) == cfg
    swept = [cfg.with_bit(wob=w).with_top(rpm=r) for w in (50e3, 100e3) for r in (60, 120)]
    assert [(c.bit.wob, c.top.rpm) for c in swept] == [(50e3, 60.0), (50e3, 120.0), (100e3, 60.0), (100e3, 120.0)]
    assert cfg.bit.wob == 100e3  # the original is untouched
    assert cfg.with_damping(modal_ratio=0.02).damping.any
    soft = cfg.with_top(controller=Controller("soft", None, None))
    assert soft.top.controller.type == "soft"
    assert cfg.with_top(model="constant_speed", controller=None).top.controller is None
    karnopp = cfg.with_bit(friction={"law": "karnopp", "mu_static": 0.08})
    assert karnopp.bit.friction.param("mu_static") == 0.08


@pytest.mark.parametrize("call, path, word", [
    (lambda c: c.with_bit(wob=-1.0), "bit.wob", ">= 0"),
    (lambda c: c.with_top(rpm=float("nan")), "top.rpm", "finite"),
    (lambda c: c.with_top(speed=3), "top.speed", "unknown key"),
    (lambda c: c.with_damping(modal_ratio=1.0), "damping.modal_ratio", "< 1"),
    (lambda c: c.with_top(model="constant_speed"), "top.controller", '"drive"'),
])
def test_sweep_helpers_validate(call, path, word):
    with pytest.raises(ConfigError) as info:
        call(load_config(EXAMPLES / "stiff_pi.toml"))
    message = str(info.value)
    assert path in message and word in message and "\n" not in message


def _set(*keys_value):
    *keys, value = keys_value

    def mutate(d):
        for key in keys[:-1]:
            d = d.setdefault(key, {}) if isinstance(key, str) else d[key]
        d[keys[-1]] = value
    return mutate


def _drop(*keys):
    def mutate(d):
        for key in keys[:-1]:
            d = d[key]
        del d[keys[-1]]
    return mutate


BAD = [  # (id, mutation of the paper dict, field path, word of the allowed range)
    ("negative length", _set("sections", 0, "length", -5.0), "sections[0].length = -5.0", "> 0"),
    ("zero length", _set("sections", 0, "length", 0), "sections[0].length = 0: must be a number > 0", "> 0"),
    ("ID >= OD", _set("sections", 1, "inner_diameter", 0.2286), "sections[1].inner_diameter = 0.2286",
     "below outer_diameter (0.2286 m)"),
    ("negative ID", _set("sections", 1, "inner_diameter", -0.01), "sections[1].inner_diameter", ">= 0"),
    ("elements 0", _set("sections", 0, "elements", 0), "sections[0].elements = 0", "an integer >= 1"),
    ("elements 6.0", _set("sections", 1, "elements", 6.0), "sections[1].elements = 6.0", "an integer >= 1"),
    ("NaN", _set("material", "density", float("nan")), "material.density = nan", "finite number > 0"),
    ("infinity", _set("bit", "wob", float("inf")), "bit.wob = inf", "finite number >= 0"),
    ("explicit inf torque_limit", _set("top", "torque_limit", float("inf")), "top.torque_limit = inf", "> 0"),
    ("unknown top-level key", _set("colour", "red"), "colour: unknown key", "allowed: bit, damping"),
    ("unknown section key", _set("sections", 1, "weight", 3.0), "sections[1].weight: unknown key", "allowed:"),
    ("unknown friction key", _set("bit", "friction", "foo", 1.0),
     "bit.friction.foo: unknown key", "(allowed: alpha1, alpha2, mu_k)"),
    ("other law's key", _set("bit", "friction", "mu_static", 0.06), "bit.friction.mu_static: unknown key", 'belongs to law "karnopp"'),
    ("bad lateral", _set("top", "lateral", "hinged"),
     'top.lateral = "hinged": must be one of "clamped", "pinned", "free"', "one of"),
    ("bad friction law", _set("bit", "friction", "law", "coulomb"), 'bit.friction.law = "coulomb"', "one of"),
    ("string for number", _set("material", "density", "heavy"), 'material.density = "heavy": not a quantity', "kg/m^3"),
    ("boolean for number", _set("bit", "wob", True), "bit.wob = true", "a number >= 0"),
    ("boolean for elements", _set("sections", 0, "elements", True), "sections[0].elements = true", "integer >= 1"),
    ("number for name", _set("sections", 0, "name", 3), "sections[0].name = 3", "a string"),
    ("missing material", _drop("material"), "material: required", "density"),
    ("missing density", _drop("material", "density"), "material.density: required (a number > 0, kg/m^3)", "> 0"),
    ("missing length", _drop("sections", 0, "length"), "sections[0].length: required", "> 0, m"),
    ("mud_density >= density", _set("environment", "mud_density", 7850), "environment.mud_density = 7850",
     "below the string's material density (7850 kg/m^3)"),
    ("negative gravity", _set("environment", "gravity", -9.81), "environment.gravity = -9.81", ">= 0"),
    ("empty sections", _set("sections", []), "sections = []", "non-empty"),
    ("missing sections", _drop("sections"), "sections: required", "non-empty"),
    ("sections not tables", _set("sections", [1, 2]), "sections[0] = 1", "table"),
    ("top not a table", _set("top", 5), "top = 5", "table"),
    ("controller with constant_speed", _set("top", "controller", {"type": "soft"}),
     "top.controller: only allowed", 'top.model = "drive"'),
    ("missing inertia with drive", _set("top", "model", "drive"), "top.inertia: required", "> 0, kg m^2"),
    ("karnopp mu_kinetic > mu_static", _set("bit", "friction", {"law": "karnopp", "mu_kinetic": 0.1}),
     "bit.friction.mu_kinetic = 0.1", "<= mu_static (0.06 m)"),
    ("modal_ratio >= 1", _set("damping", "modal_ratio", 1), "damping.modal_ratio = 1:", ">= 0 and < 1"),
    ("negative damping", _set("damping", "mud_axial", -1), "damping.mud_axial = -1", ">= 0"),
    ("unknown damping key", _set("damping", "viscous", 1), "damping.viscous: unknown key", "rayleigh_alpha"),
    ("negative kp", _set("top", {"model": "drive", "inertia": 500, "controller": {"kp": -1}}), "top.controller.kp = -1", ">= 0"),
    ("title not a string", _set("title", 1), "title = 1", "a string"),
]


@pytest.mark.parametrize("mutate, path, word", [case[1:] for case in BAD], ids=[case[0] for case in BAD])
def test_bad_input_is_rejected(paper_dict, mutate, path, word):
    mutate(paper_dict)
    with pytest.raises(ConfigError) as info:
        config_from_dict(paper_dict)
    message = str(info.value)
    assert path in message and word in message
    assert "\n" not in message


def test_source_names_the_file_in_validation_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER.read_text().replace("elements = 18", "elements = 18.5"))
    with pytest.raises(ConfigError, match=r"bad\.toml: sections\[0\]\.elements = 18\.5: must be an integer >= 1"):
        load_config(bad)


def test_toml_nan_is_rejected(tmp_path):
    bad = tmp_path / "nan.toml"
    bad.write_text(PAPER.read_text().replace("length = 200 ", "length = nan "))
    with pytest.raises(ConfigError) as info:
        load_config(bad)
    assert "sections[1].length = nan" in str(info.value) and "> 0" in str(info.value)


def test_missing_file(tmp_path):
    missing = tmp_path / "nowhere.toml"
    with pytest.raises(ConfigError) as info:
        load_config(missing)
    assert str(missing) in str(info.value) and "cannot read" in str(info.value)
    assert "\n" not in str(info.value)


def test_toml_syntax_error(tmp_path):
    broken = tmp_path / "broken.toml"
    broken.write_text("[material]\ndensity = = 7850\n")
    with pytest.raises(ConfigError) as info:
        load_config(broken)
    assert str(broken) in str(info.value) and "TOML syntax error" in str(info.value)
    assert "line 2" in str(info.value) and "\n" not in str(info.value)


def test_input_untouched_and_result_frozen(paper_dict):
    before = copy.deepcopy(paper_dict)
    cfg = config_from_dict(paper_dict)
    assert paper_dict == before
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.top.rpm = 1.0


# ----------------------------------------------------------------------------- one table per fact


def _friction_bounds():
    from dsfem.model.options import FRICTION_LAWS

    return [(law.name, p) for law in FRICTION_LAWS.values() for p in law.params]


def test_config_and_kernels_read_one_friction_table():
    """Defaults, parameter order and law ids of the config and of pack_law are the table's."""
    from dsfem.laws.bit import pack_law, param_names
    from dsfem.model.options import FRICTION_LAWS

    for name, law in FRICTION_LAWS.items():
        friction = config_from_dict({**MINIMAL, "bit": {"friction": {"law": name}}}).bit.friction
        law_id, packed = pack_law(name, friction.as_dict())
        assert law_id == law.law_id and param_names(law_id) == law.names == tuple(friction.as_dict())
        assert list(packed) == [p.default for p in law.params] == list(friction.as_dict().values())


@pytest.mark.parametrize("law,param", _friction_bounds(), ids=lambda x: getattr(x, "name", x))
def test_config_and_kernels_agree_on_each_lower_bound(law, param):
    """At its lower bound a parameter is valid for both or for neither (the paper's alpha2 >= 0,
    as the kernel always accepted; the config asked > 0 before the table was shared)."""
    from dsfem.laws.bit import pack_law

    def accepted(check):
        try:
            check()
        except ValueError:
            return False
        return True

    table = {"law": law, param.name: param.lo}
    by_config = accepted(lambda: config_from_dict({**MINIMAL, "bit": {"friction": table}}))
    by_kernel = accepted(lambda: pack_law(law, {param.name: param.lo}))
    assert by_config == by_kernel == (not param.lo_open)


def test_karnopp_rule_is_one_check():
    from dsfem.model.options import bound_violation

    assert bound_violation("karnopp", {"mu_static": 0.06, "mu_kinetic": 0.1}) == ("mu_kinetic", "mu_static")
    assert bound_violation("karnopp", {"mu_static": 0.06, "mu_kinetic": 0.06}) is None
    assert bound_violation("paper", {"mu_k": 0.04, "alpha1": 2.0, "alpha2": 1.0}) is None


def test_controller_types_are_the_control_laws():
    from dsfem.laws.control import CONTROLLERS
    from dsfem.model.config import _CONTROLLER

    assert _CONTROLLER["type"].choices == CONTROLLERS
