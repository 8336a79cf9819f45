"""The static state of the string at rest now lives in :mod:`dsfem.model.statics` (the model
layer, below the analyses that start from it); this module re-exports it under its old name."""

from dsfem.model.statics import (  # noqa: F401
    PROFILE_COLUMNS,
    StaticsError,
    StaticState,
    buckling_wob,
    static_state,
    write_static,
)
