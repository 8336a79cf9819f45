"""Generated numba kernels == their SymPy expressions: the generated code equals the derivation.

Every spec of derive/kernels.py is covered (a new kernel is picked up automatically). The
reference is the SymPy expression itself, lambdified with mpmath at 30 digits: no CSE, no
generated code, no float printing in between. Agreement is asked to 1e-12 relative to the
largest entry of each output, at 24 random, physically scaled parameter sets and states.
"""

from __future__ import annotations

import importlib
import inspect
import json
import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from conftest import ROOT  # noqa: E402

sys.path.insert(0, str(ROOT / "derive"))

import kernels as K  # noqa: E402
import symbolic as S  # noqa: E402

SPECS = K.kernel_specs()  # the derivation (~15 s) runs once, at collection
SPEC_IDS = [s.name for s in SPECS]
N_SETS = 24
RTOL = 1e-12
TRANSLATIONS = [i for i, n in enumerate(S.DOF_NAMES) if n[:-1] in ("u", "v", "w")]


def random_props(rng):
    """One physically scaled set of element properties, in PROP_NAMES order."""
    I = 10.0 ** rng.uniform(-6.0, np.log10(2e-4))
    values = {
        "l": rng.uniform(1.0, 60.0),
        "rho": 7850.0 * rng.uniform(0.95, 1.05),
        "A": 10.0 ** rng.uniform(-3.0, np.log10(5e-2)),
        "I": I,
        "J": 2.0 * I,
        "E": 2e11 * rng.uniform(0.95, 1.05),
        "G": 8e10 * rng.uniform(0.95, 1.05),
        "P1": rng.uniform(-1e6, 1e6),
        "P2": rng.uniform(-1e6, 1e6),
        "c_axial": rng.uniform(0.0, 100.0),
        "c_lateral": rng.uniform(0.0, 100.0),
        "c_torsional": rng.uniform(0.0, 100.0),
    }
    return np.array([values[n] for n in S.PROP_NAMES])


def random_state(rng, length):
    """Nodal displacements 1e-3..1e-2 m with either sign; rotations of the same size over l."""
    mag = 10.0 ** rng.uniform(-3.0, -2.0, 12) * rng.choice([-1.0, 1.0], 12)
    scale = np.array([1.0 if i in TRANSLATIONS else 1.0 / length for i in range(12)])
    return mag * scale


@pytest.fixture(scope="module")
def samples():
    rng = np.random.default_rng(20070558)  # JSV 299 (2007) 540-558
    out = []
    for _ in range(N_SETS):
        props = random_props(rng)
        e = random_state(rng, props[0])
        ed = 1e-2 * rng.standard_normal(12)
        out.append({"props": props, "e": e, "ed": ed})
    return out


def _arguments(spec):
    table = {"props": list(S.PROPS), "e": list(S.e), "ed": list(S.ed)}
    return [table[name] for name in spec.inputs]


@pytest.fixture(scope="module")
def references():
    """mpmath evaluators of every spec's expression, built once for the module."""
    return {spec.name: sp.lambdify(_arguments(spec), spec.expr, modules="mpmath") for spec in SPECS}


def _kernel(spec):
    module = importlib.import_module(f"dsfem.generated.{spec.module}")
    return getattr(module, spec.name)


def _call(spec, sample):
    out = np.full(spec.shape, np.nan)  # NaN-filled: the kernel must write every entry
    _kernel(spec)(*[sample[name] for name in spec.inputs], out)
    return out


def _reference(references, spec, sample):
    with mpmath.workdps(30):
        args = [[mpmath.mpf(float(x)) for x in sample[name]] for name in spec.inputs]
        value = references[spec.name](*args)
        rows = value.tolist() if isinstance(value, mpmath.matrix) else [[value]]
        return np.array([[float(x) for x in row] for row in rows]).reshape(spec.shape)


@pytest.mark.parametrize("spec", SPECS, ids=SPEC_IDS)
def test_kernel_matches_sympy(spec, samples, references):
    for k, sample in enumerate(samples):
        got = _call(spec, sample)
        assert np.all(np.isfinite(got)), f"{spec.name}: entries left unwritten (NaN) at set {k}"
        want = _reference(references, spec, sample)
        scale = np.max(np.abs(want))
        assert scale > 0.0, f"{spec.name}: reference is identically zero at set {k}"
        err = np.max(np.abs(got - want)) / scale
        assert err <= RTOL, (
            f"{spec.name}, set {k}: max |kernel - sympy| / max|sympy| = {err:.3e} > {RTOL:.0e}; "
            f"worst entry {np.unravel_index(np.argmax(np.abs(got - want)), spec.shape)}"
        )


@pytest.mark.parametrize("spec", SPECS, ids=SPEC_IDS)
def test_kernel_signature_and_symmetry(spec, samples):
    """Contract: signature = spec inputs + out; symmetric specs are symmetric in SymPy too."""
    params = list(inspect.signature(_kernel(spec).py_func).parameters)
    assert params == list(spec.inputs) + ["out"]
    if spec.symmetric:
        # the kernel only computes the upper triangle: the expression itself must be symmetric
        assert (spec.expr - spec.expr.T).applyfunc(sp.expand) == sp.zeros(*spec.expr.shape)
        got = _call(spec, samples[0])
        assert np.array_equal(got, got.T)


def test_kernel_ignores_unused_inputs(samples):
    """A kernel reads only the inputs it declares: other state must not leak in."""
    for spec in SPECS:
        declared = set().union(*[set(a) for a in _arguments(spec)])
        assert spec.expr.free_symbols <= declared, spec.name


def test_manifest_lists_every_spec():
    manifest = json.loads((ROOT / "generated" / "manifest.json").read_text())
    listed = {k["name"]: k for k in manifest["kernels"]}
    assert list(listed) == SPEC_IDS
    for spec in SPECS:
        assert listed[spec.name]["module"] == spec.module
        assert listed[spec.name]["inputs"] == list(spec.inputs)
        assert tuple(listed[spec.name]["shape"]) == spec.shape
    assert manifest["prop_names"] == list(S.PROP_NAMES)
    assert manifest["dof_names"] == list(S.DOF_NAMES)


def test_generated_constants_match_derivation():
    from dsfem.generated import DOF_NAMES, PROP_NAMES

    assert PROP_NAMES == S.PROP_NAMES
    assert DOF_NAMES == S.DOF_NAMES


def test_runtime_reads_node_and_bending_coordinates_from_the_contract():
    from dsfem.model import assembly

    assert assembly.NODE_DOFS == S.NODE_DOF_NAMES
    assert assembly.ELEMENT_DOFS == len(S.DOF_NAMES) == 2 * assembly.DOFS_PER_NODE
    bending = [f"{n}{k}" for k in (1, 2) for n in ("v", "w", "theta_y", "theta_z")]
    assert [S.DOF_NAMES[i] for i in assembly._BENDING_LOCAL] == bending


def test_linear_matrix_stack_is_the_named_kernels(samples):
    """LINEAR_MATRICES names the constant matrices (props only, 12x12) in spec order, and
    linear_matrices fills out[k] with exactly the kernel LINEAR_MATRICES[k]: the runtime's
    assembly (dsfem.model.assembly.assemble_linear) reads the order from here."""
    from dsfem import generated as G

    assert G.LINEAR_MATRICES == K.linear_matrix_names(SPECS)
    assert set(G.LINEAR_MATRICES) == {s.name for s in SPECS
                                      if s.inputs == ("props",) and s.shape == (12, 12)}
    manifest = json.loads((ROOT / "generated" / "manifest.json").read_text())
    assert manifest["linear_matrices"] == list(G.LINEAR_MATRICES)
    props = samples[0]["props"]
    stack = np.full((len(G.LINEAR_MATRICES), 12, 12), np.nan)
    G.linear_matrices(props, stack)
    for k, name in enumerate(G.LINEAR_MATRICES):
        one = np.empty((12, 12))
        getattr(G, name)(props, one)
        assert np.array_equal(stack[k], one), name


@pytest.mark.parametrize("spec", [s for s in SPECS if len(s.shape) == 2],
                         ids=[s.name for s in SPECS if len(s.shape) == 2])
def test_nonzero_pattern_is_the_expression_s(spec, samples):
    """<NAME>_NONZERO lists exactly the entries of the matrix that are not identically zero
    in SymPy: a scatter that skips the others (assembly._scatter_pattern) drops only zeros."""
    module = importlib.import_module(f"dsfem.generated.{spec.module}")
    pattern = set(getattr(module, spec.name.upper() + "_NONZERO"))
    want = {(i, j) for i in range(spec.shape[0]) for j in range(spec.shape[1])
            if sp.expand(spec.expr[i, j]) != 0}
    assert pattern == want
    for sample in samples[:4]:
        got = _call(spec, sample)
        outside = np.ones(spec.shape, dtype=bool)
        for i, j in pattern:
            outside[i, j] = False
        assert np.all(got[outside] == 0.0)
