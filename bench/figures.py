"""Time writing the paper case's stick-slip figures: matplotlib's savefig against
dsfem.io.plots.save, alternating in one process: wall time and this process's CPU time (the
CPU time is the steadier on a shared machine), medians, and the ratio save/savefig.

    .venv/bin/python bench/figures.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    import dsfem
    from dsfem.analysis.stickslip import simulate
    from dsfem.io import plots

    result = simulate(dsfem.load(ROOT / "examples" / "khulief2007.toml"), duration=60.0)
    plt = plots._pyplot()

    def savefig(fig, path):
        fig.savefig(path, dpi=plots.DPI, format="png")
        plt.close(fig)

    times = {"savefig": [], "save": []}
    cpu = {"savefig": [], "save": []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeats):
            for name, write in (("savefig", savefig), ("save", plots.save)):
                figures = result.figures()
                start, start_cpu = time.perf_counter(), time.process_time()
                for fig_name, fig in figures.items():
                    write(fig, Path(tmp) / f"{fig_name}.png")
                times[name].append(time.perf_counter() - start)
                cpu[name].append(time.process_time() - start_cpu)
    for what, data in (("wall", times), ("CPU", cpu)):
        old, new = (statistics.median(data[k]) for k in ("savefig", "save"))
        print(f"{len(figures)} figures, {what} time, median of {args.repeats}: savefig "
              f"{old:.2f} s, save {new:.2f} s, ratio save/savefig {new / old:.2f}")


if __name__ == "__main__":
    main()
