"""Time writing the paper case's stick-slip figures: matplotlib's savefig against
dsfem.io.plots.save, alternating in one process (their ratio holds on a loaded machine).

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
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeats):
            for name, write in (("savefig", savefig), ("save", plots.save)):
                figures = result.figures()
                start = time.perf_counter()
                for fig_name, fig in figures.items():
                    write(fig, Path(tmp) / f"{fig_name}.png")
                times[name].append(time.perf_counter() - start)
    old, new = (statistics.median(times[k]) for k in ("savefig", "save"))
    print(f"{len(figures)} figures, median of {args.repeats}: savefig {old:.2f} s, "
          f"save {new:.2f} s, ratio save/savefig {new / old:.2f}")


if __name__ == "__main__":
    main()
