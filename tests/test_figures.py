"""Writing figures: dsfem.io.plots.save draws a figure once and writes the PNG savefig would."""

from __future__ import annotations

import numpy as np

from dsfem.io import plots


def _speed_figure():
    """A figure as the stick-slip run writes them: constrained layout, a legend, a second axis."""
    t = np.linspace(0.0, 60.0, 6001)
    fig = plots.time_series_figure(t, {"bit": 5.0 + 4.0 * np.sin(3.0 * t),
                                       "table": np.full_like(t, 5.0)},
                                   "angular speed (rad/s)", "Bit speed")
    plots._secondary_speed_axis(fig.axes[0], "rad/s")
    return fig


def test_save_writes_what_savefig_writes_and_closes(tmp_path):
    plt = plots._pyplot()
    reference = _speed_figure()
    reference.savefig(tmp_path / "savefig.png", dpi=plots.DPI, format="png")
    plt.close(reference)
    fig = _speed_figure()
    path = plots.save(fig, tmp_path / "save.png")
    assert path == tmp_path / "save.png"
    assert path.read_bytes() == (tmp_path / "savefig.png").read_bytes()
    assert fig.number not in plt.get_fignums()


def test_save_lays_the_figure_out(tmp_path):
    """The single draw runs the layout engine: the axes moved from the figure's default
    subplot box, as constrained layout moves them."""
    fig = _speed_figure()
    before = fig.axes[0].get_position().bounds
    plots.save(fig, tmp_path / "laid_out.png")
    assert fig.axes[0].get_position().bounds != before
