"""Legends placed at matplotlib's ``best`` place, chosen once (Figures 8–10 companions).

With ``loc="best"`` matplotlib searches the ten fixed places of a legend in its axes
(corners, sides, centre) for the one whose box covers the fewest plotted vertices, at
every layout pass and every draw: a figure laid out, then saved as PNG and PDF each
cropped to its content, is searched five times, and with the control stage's 20 000
samples × 7 joints per axes that search is a good part of the cost of its figures.
:func:`pin_best` runs matplotlib's own search once, on the finished layout, and pins the
legend to the place it found, so every later pass draws it there without searching.
"""

from __future__ import annotations

from matplotlib.legend import Legend

#: matplotlib's codes of the ten fixed places, in the order its search tries them.
CORNERS = tuple(code for code in Legend.codes.values() if code != 0)


def pin_best(legend: Legend) -> int:
    """Pins a legend placed at ``best`` to the corner matplotlib's search picks now.

    Call it once the figure's layout (``tight_layout``) is final, on a 2D axes' legend (a
    3D axes projects its lines only when drawn, so its search must wait). The corner is found by
    matplotlib's own search (the legend's extent while at ``best``) and recognised among
    the fixed corners by its extent, the first in code order as the search breaks ties.

    Returns:
        The location code pinned.
    """
    renderer = legend.figure.canvas.get_renderer()
    found = legend.get_window_extent(renderer).bounds
    for code in CORNERS:
        legend.set_loc(code)
        if legend.get_window_extent(renderer).bounds == found:
            return code
    legend.set_loc("best")  # not at a corner (an axes legend always is): search every draw
    return 0
