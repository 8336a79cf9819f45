"""dsfem: finite-element drill-string vibration (Khulief, Al-Sulaiman & Bashmal 2007 and beyond).

The package is layered; each layer imports only the ones below it (tests/test_layers.py):

    dsfem.errors    every error type dsfem raises on purpose
    dsfem.io        files and figures: result formats, plots, the HTML report
    dsfem.distributed  the Dask sweep engine: locks, clusters, durable records, resume
    dsfem.model     config, mesh and assembly, static state, buckling, borehole, eigenproblems
    dsfem.laws      bit-rock friction laws and top-drive control
    dsfem.reduction reduced bases: retained complex modes and residual static modes
    dsfem.dynamics  the compiled system, its workspace, the integrators by name, the driver
    dsfem.analysis  modes, stability, transients, stick-slip, statics, severity maps, convergence
    dsfem.cli       the ``dsfem`` command: parses arguments, calls one analysis, writes its result

The names below are loaded on first use, so that ``import dsfem`` and ``dsfem --help`` stay
fast (numba and the kernels load with the first model).

    model = dsfem.load("examples/khulief2007.toml")
    dsfem.modes(model, rpm=110, count=12).plot()
"""

import importlib

__version__ = "0.1.0"

#: public name -> the module that defines it
_API = {
    "load": "dsfem.model.drillstring",
    "Model": "dsfem.model.drillstring",
    "ConfigError": "dsfem.errors",
    "InputError": "dsfem.errors",
    "modes": "dsfem.analysis.modes",
    "campbell": "dsfem.analysis.modes",
    "simulate": "dsfem.analysis.stickslip",
    "run_transient": "dsfem.analysis.transient",
    "stability_map": "dsfem.analysis.stability",
}

__all__ = [*_API, "__version__"]


def __getattr__(name):
    if name in _API:
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'dsfem' has no attribute {name!r}")
