"""One BLAS thread for loops of many small dense problems (stability maps).

OpenBLAS splits even a 70 x 70 eigenproblem over its threads; on a loaded machine the threads
wait on each other and one small eigenproblem costs ten times its single-threaded time. This
context manager sets the OpenBLAS libraries that numpy and scipy loaded to one thread and
restores their counts afterwards. Where it cannot find them (no /proc/self/maps, another BLAS)
it does nothing."""

from __future__ import annotations

import ctypes
import re
from contextlib import contextmanager

#: (setter, getter) symbol names of the OpenBLAS builds numpy and scipy wheels ship
_SYMBOLS = (("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"),
            ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads"),
            ("openblas_set_num_threads", "openblas_get_num_threads"))


def _openblas_handles() -> list[tuple]:
    """(set, get) function pairs of every OpenBLAS library loaded in this process."""
    try:
        with open("/proc/self/maps") as fh:
            paths = sorted(set(re.findall(r"(/\S*openblas\S*\.so\S*)", fh.read())))
    except OSError:
        return []
    handles = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for setter, getter in _SYMBOLS:
            if hasattr(lib, setter) and hasattr(lib, getter):
                handles.append((getattr(lib, setter), getattr(lib, getter)))
                break
    return handles


@contextmanager
def single_threaded_blas():
    """Run the block with every loaded OpenBLAS on one thread; restore the counts after."""
    handles = _openblas_handles()
    saved = []
    for set_threads, get_threads in handles:
        get_threads.restype = ctypes.c_int
        saved.append(int(get_threads()))
        set_threads(ctypes.c_int(1))
    try:
        yield
    finally:
        for (set_threads, _), count in zip(handles, saved):
            set_threads(ctypes.c_int(count))
