"""Every figure bcaco draws, on matplotlib's Agg canvas (no pyplot state, no display).

- :mod:`.plotting`: grid maps and paths (Figs. 7–8), and the helpers every figure uses (:func:`new_figure`,
  :func:`check_plot_path`, :func:`write_figure`);
- :mod:`.scene_plot`: real scenes from the map image to the path (Figs. 9/12);
- :mod:`.smoothing_figure`: original path, global B-spline and LQ-S (Fig. 5);
- :mod:`.report_figures`: the benchmark report's figures (Figs. 3, 6–8, 13);
- :mod:`.animate`: animations of a recorded run (:func:`animate`, ``bcaco plan --animate``).

matplotlib is imported only inside functions of this package, so importing it (or :mod:`bcaco`, or the
CLI) does not load matplotlib.
"""

from .animate import animate
from .plotting import check_plot_path, new_figure, plot_result, save_plot, write_figure
from .scene_plot import plot_scene, save_scene_plot

__all__ = [
    "animate",
    "check_plot_path",
    "new_figure",
    "plot_result",
    "plot_scene",
    "save_plot",
    "save_scene_plot",
    "write_figure",
]
