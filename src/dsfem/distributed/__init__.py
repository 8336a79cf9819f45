"""Ground layer: durable, resumable parameter sweeps on Dask distributed (``engine``: locks,
clusters, atomic per-point records with fsync, resume). Knows tasks, points and folders, never
a model: it imports only ``dsfem.errors`` and ``dsfem.io``, and every layer may use it."""

from dsfem.distributed.engine import (SERIAL, PointStatus, SweepOutcome, dask_setup,
                                      load_records, point_key, run_sweep, write_records_csv)

__all__ = ["SERIAL", "PointStatus", "SweepOutcome", "dask_setup", "load_records", "point_key",
           "run_sweep", "write_records_csv"]
