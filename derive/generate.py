"""Print stage and code generation: kernel specs -> numba source in generated/.

    python derive/generate.py            write generated/ (what `make derive` runs)
    python derive/generate.py --check    regenerate into a temporary folder, diff against
                                         generated/, exit 1 with the diff when it is stale

Determinism: symbols are sorted by name, outputs are visited in row-major order, one joint CSE
per kernel, and nothing iterates over a set, so the output is byte-identical across runs and
PYTHONHASHSEED values (tests/test_derive.py checks it).
"""

from __future__ import annotations

import argparse
import difflib
import hashlib
import json
import sys
import tempfile
from pathlib import Path

import jinja2
import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import contact as C  # noqa: E402
import wall as W  # noqa: E402
import kernels as K  # noqa: E402
import symbolic as S  # noqa: E402

ROOT = HERE.parent
TEMPLATE = "kernels.py.j2"
CONTACT_TEMPLATE = "contact_kernels.py.j2"
WALL_TEMPLATE = "wall_kernels.py.j2"
GENERATOR_SOURCES = ("symbolic.py", "kernels.py", "generate.py", "contact.py", "wall.py")
#: the generated module of the constant element matrices and their stack (LINEAR_MATRICES)
LINEAR_MODULE = "element_kernels"
MODULE_DOCS = {
    "element_kernels": "Constant element matrices and load vectors of the rotating 3D drill-string element.",
    "state_kernels": "State-dependent element terms: inertia coupling and nonlinear axial-bending coupling.",
    "contact_kernels": ("Node-to-wall contact of the string in the borehole "
                        "(docs/theory/borehole.md, derive/contact.py)."),
    "wall_kernels": ("Wall friction of the held-lateral model: static and kinetic coefficients "
                     "on a node's axial and torsional DOFs (docs/theory/well_dynamics.md, "
                     "derive/wall.py)."),
}


class _Printer(PythonCodePrinter):
    """Plain Python arithmetic that numba compiles; rationals as float literals."""

    def _print_Rational(self, expr):
        # float(Rational) is correctly rounded, the same double that p/q gives at run time
        return repr(float(expr))

    def _print_Integer(self, expr):
        return repr(float(expr))

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 0 < exp <= 4:
            b = self.parenthesize(base, 100)
            # parenthesised: the Mul printer puts powers in denominators after a bare "/"
            return "(" + "*".join([b] * int(exp)) + ")" if exp > 1 else b
        if exp.is_Integer and -4 <= exp < 0:
            b = self.parenthesize(base, 100)
            return "(1.0/(" + "*".join([b] * int(-exp)) + "))"
        return super()._print_Pow(expr, rational=rational)


_PRINTER = _Printer({"standard": "python3"})


def _p(expr) -> str:
    return _PRINTER.doprint(expr)


def _input_names():
    props = {s: f"props[{i}]" for i, s in enumerate(S.PROPS)}
    state = {q: f"e[{i}]" for i, q in enumerate(S.e)}
    rates = {q: f"ed[{i}]" for i, q in enumerate(S.ed)}
    return props, state, rates


def print_kernel(spec: K.KernelSpec) -> dict:
    """Print one kernel: unpack lines, CSE temporaries and stores, as strings."""
    props, state, rates = _input_names()
    if spec.arguments:  # a node kernel with its own argument symbols
        table = {name: {s: f"{name}[{i}]" for i, s in enumerate(syms)} for name, syms in spec.arguments}
        props, state, rates = table["props"], table.get("e", {}), table.get("ed", {})
    allowed = dict(props)
    if "e" in spec.inputs:
        allowed.update(state)
    if "ed" in spec.inputs:
        allowed.update(rates)
    rows, cols = spec.expr.shape
    # outputs to compute, row-major; the mirror of a symmetric matrix is a copy of the store
    slots, exprs = [], []
    for i in range(rows):
        for j in range(cols):
            if spec.symmetric and j < i:
                continue
            slots.append((i, j))
            exprs.append(sp.expand(spec.expr[i, j]) if spec.expand else spec.expr[i, j])
    free = set().union(*[x.free_symbols for x in exprs])
    missing = sorted((str(s) for s in free if s not in allowed), key=str)
    if missing:  # PyDy's rule: refuse to generate code for a symbol no argument provides
        raise ValueError(f"kernel {spec.name}: symbols {missing} are not inputs {spec.inputs}")
    used = sorted(free, key=str)
    temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("t"), order="canonical")
    ops = int(sum(sp.count_ops(v) for _, v in temps) + sum(sp.count_ops(r) for r in reduced))
    unpack = [f"{s} = {allowed[s]}" for s in used]
    temporaries = [f"{name} = {_p(val)}" for name, val in temps]
    index = (lambda i, j: f"out[{i}]") if spec.shape in ((1,), (rows,)) else (lambda i, j: f"out[{i}, {j}]")
    stores = []
    nonzero = set()
    for (i, j), r in zip(slots, reduced):
        target = index(i, j) if not (spec.symmetric and i != j) else f"{index(i, j)} = {index(j, i)}"
        stores.append(f"{target} = {_p(r) if r != 0 else '0.0'}")
        if r != 0:
            nonzero |= {(i, j), (j, i)} if spec.symmetric else {(i, j)}
    return {
        "name": spec.name,
        "doc": spec.doc,
        "signature": ", ".join(list(spec.inputs) + ["out"]),
        "shape": spec.shape,
        "ops": ops,
        "unpack": unpack,
        "temporaries": temporaries,
        "stores": stores,
        "module": spec.module,
        "inputs": list(spec.inputs),
        # a matrix kernel's entries not stored as the literal 0.0, row-major: the others are
        # zero for every input (scatters may skip them)
        "nonzero": repr(tuple(sorted(nonzero))) if len(spec.shape) == 2 else None,
        "constant": spec.name.upper() + "_NONZERO",
    }


def input_hash() -> str:
    h = hashlib.sha256()
    # only what the generated text depends on (the audit script is not an input)
    sources = [HERE / n for n in GENERATOR_SOURCES]
    for path in sources + sorted((HERE / "templates").glob("*.j2")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    h.update(sp.__version__.encode())
    return h.hexdigest()


def _environment():
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(HERE / "templates"),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


def render_all() -> dict[str, str]:
    """Return {relative file name: text} for everything in generated/."""
    specs = K.kernel_specs()
    printed = [print_kernel(s) for s in specs]
    linear = K.linear_matrix_names(specs)
    strays = [s.name for s in specs if s.name in linear and s.module != LINEAR_MODULE]
    if strays:
        raise ValueError(f"constant matrices {strays} must live in {LINEAR_MODULE}, "
                         "with the others")
    contact = [print_kernel(s) for s in K.contact_kernel_specs()]
    files = {}
    wall = [print_kernel(s) for s in K.wall_kernel_specs()]
    digest = input_hash()
    env = _environment()
    files["wall_kernels.py"] = env.get_template(WALL_TEMPLATE).render(
        derivation="derive/wall.py, derive/kernels.py",
        template=f"derive/templates/{WALL_TEMPLATE}",
        input_hash=digest,
        sympy_version=sp.__version__,
        total_ops=sum(k["ops"] for k in wall),
        kernels=wall,
        module_doc=MODULE_DOCS["wall_kernels"],
        prop_names=repr(W.WALL_PROP_NAMES),
        dof_names=repr(W.WALL_DOF_NAMES),
    )
    template = env.get_template(TEMPLATE)
    files["contact_kernels.py"] = env.get_template(CONTACT_TEMPLATE).render(
        derivation="derive/contact.py, derive/kernels.py",
        template=f"derive/templates/{CONTACT_TEMPLATE}",
        input_hash=digest,
        sympy_version=sp.__version__,
        total_ops=sum(k["ops"] for k in contact),
        kernels=contact,
        module_doc=MODULE_DOCS["contact_kernels"],
        prop_names=repr(C.CONTACT_PROP_NAMES),
        dof_names=repr(C.CONTACT_DOF_NAMES),
    )
    for module in sorted({p["module"] for p in printed}):
        ks = [p for p in printed if p["module"] == module]
        files[f"{module}.py"] = template.render(
            derivation="derive/symbolic.py, derive/kernels.py",
            template=f"derive/templates/{TEMPLATE}",
            input_hash=digest,
            sympy_version=sp.__version__,
            total_ops=sum(k["ops"] for k in ks),
            kernels=ks,
            module_doc=MODULE_DOCS[module],
            prop_names=repr(S.PROP_NAMES),
            dof_names=repr(S.DOF_NAMES),
            linear_matrices=list(linear) if module == LINEAR_MODULE else [],
            linear_names=repr(linear),
        )
    manifest = {
        "generator": "derive/generate.py",
        "inputs_sha256": digest,
        "sympy": sp.__version__,
        "prop_names": list(S.PROP_NAMES),
        "dof_names": list(S.DOF_NAMES),
        "linear_matrices": list(linear),
        "kernels": [
            {k: p[k] for k in ("name", "module", "inputs", "shape", "ops")} for p in printed
        ],
        "contact_prop_names": list(C.CONTACT_PROP_NAMES),
        "contact_dof_names": list(C.CONTACT_DOF_NAMES),
        "contact_kernels": [
            {k: p[k] for k in ("name", "module", "inputs", "shape", "ops")} for p in contact
        ],
        "wall_prop_names": list(W.WALL_PROP_NAMES),
        "wall_dof_names": list(W.WALL_DOF_NAMES),
        "wall_kernels": [
            {k: p[k] for k in ("name", "module", "inputs", "shape", "ops")} for p in wall
        ],
    }
    files["manifest.json"] = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
    names = ", ".join(p["name"] for p in printed)
    files["__init__.py"] = (
        "# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.\n"
        f"# inputs sha256: {digest}\n"
        '"""Generated numba element kernels (see manifest.json and derive/)."""\n\n'
        + "".join(
            f"from .{m} import {', '.join(p['name'] for p in printed if p['module'] == m)}  # noqa: F401\n"
            for m in sorted({p["module"] for p in printed})
        )
        + f"from .{LINEAR_MODULE} import DOF_NAMES, LINEAR_MATRICES, PROP_NAMES, "
        "linear_matrices  # noqa: F401\n"
        + f"\n# kernels: {names}\n"
        + "# contact kernels (node, not element): dsfem.generated.contact_kernels\n"
        + "# wall friction kernels (node, held lateral): dsfem.generated.wall_kernels\n"
    )
    return files


def write(files: dict[str, str], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (out / name).write_text(text)


def check(files: dict[str, str], target: Path) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        write(files, Path(tmp))
        stale = 0
        present = {p.name for p in target.iterdir() if p.is_file()} if target.exists() else set()
        for name in sorted(set(files) | (present - {"README.md"})):
            new = (Path(tmp) / name).read_text() if name in files else ""
            old = (target / name).read_text() if name in present else ""
            if new != old:
                stale += 1
                diff = difflib.unified_diff(old.splitlines(True), new.splitlines(True),
                                            f"generated/{name} (committed)", f"generated/{name} (derived)")
                sys.stdout.writelines(list(diff)[:200])
    if stale:
        print(f"\ngenerated/ is stale in {stale} file(s): run `make derive` and commit the result.")
        return 1
    print("generated/ is up to date with derive/.")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    ap.add_argument("--out", type=Path, default=ROOT / "generated")
    args = ap.parse_args(argv)
    files = render_all()
    if args.check:
        return check(files, args.out)
    write(files, args.out)
    print(f"wrote {len(files)} files to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
