"""Cost of the regenerative bit's 50 x 50 stability map (examples/rgd_pdc.toml), with one BLAS
thread (what delay_stability_map does) and, on a fifth of the grid, with OpenBLAS's default
thread count, in one process: ``.venv/bin/python bench/rgd_stability.py``."""

import contextlib
import time
from pathlib import Path

import numpy as np

from dsfem.analysis import delay_stability as ds
from dsfem.model.config import load_config
from dsfem.model.drillstring import Model

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    model = Model(load_config(ROOT / "examples" / "rgd_pdc.toml"), lateral=False)
    rpm, rop = np.linspace(30, 250, 50), np.linspace(2, 60, 50)
    ds.delay_stability_map(model, rpm[:2], rop_m_per_h=rop[:2])  # warm-up (imports, caches)
    t = time.perf_counter()
    single = ds.delay_stability_map(model, rpm, rop_m_per_h=rop)
    t_single = time.perf_counter() - t
    ds.single_threaded_blas = contextlib.nullcontext  # the BLAS's own thread count
    t = time.perf_counter()
    threaded = ds.delay_stability_map(model, rpm[:10], rop_m_per_h=rop)
    t_threaded = time.perf_counter() - t
    same = np.allclose(single.growth_rate[:, :10], threaded.growth_rate, rtol=1e-10, atol=1e-12)
    print(f"50 x 50 map ({single.modes} modes, {single.nodes} Chebyshev intervals), one BLAS "
          f"thread: {t_single:.2f} s")
    print(f"50 x 10 map, default BLAS threads: {t_threaded:.2f} s (x 5 = {5 * t_threaded:.1f} s "
          f"for 50 x 50); same growth rates: {same}")


if __name__ == "__main__":
    main()
