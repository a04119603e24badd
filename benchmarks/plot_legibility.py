"""Is a sweep's resonance plot legible at its default size? Measured on the drawn figure.

    python benchmarks/plot_legibility.py STORE [--var NAME]

Prints, for the figure that ``flexwing plot STORE --kind resonance`` writes: how far the title
runs past the figure's edges (px, 0 if it fits), and for each text inside the axes (the mode
labels, the notes) how many data points and curve samples lie under it. Works on any
flexwing whose ``resonance`` plot kind saves a matplotlib figure (it captures the figure at
``savefig``), so the same command measures the code before and after a change.
"""

from __future__ import annotations

import argparse

import numpy as np


def capture(store: str, variable: str | None):
    """The Figure that the resonance plot kind draws for ``store``."""
    from matplotlib.figure import Figure

    from flexwing.plots import PLOT_KINDS, open_any

    figures = []
    save = Figure.savefig
    Figure.savefig = lambda self, *a, **k: figures.append(self)
    try:
        kwargs = {} if variable is None else {"variable": variable}
        PLOT_KINDS["resonance"](open_any(store), "unused.png", **kwargs)
    finally:
        Figure.savefig = save
    return figures[0]


def overlaps(fig) -> dict:
    """``title_overflow_px`` and ``{text: (points under it, curve samples under it)}``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig.set_dpi(150)  # as flexwing saves it
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    width = fig.bbox.width
    out = {"title_overflow_px": 0.0, "texts": {}}
    if fig._suptitle is not None:
        box = fig._suptitle.get_window_extent(renderer)
        out["title_overflow_px"] = float(max(0.0, -box.x0, box.x1 - width))
    ax = fig.axes[0]
    lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 0
             and ln.get_transform() == ax.transData]
    texts = [t for t in ax.texts if t.get_text()] + [
        c for c in ax.get_children() if type(c).__name__ == "Annotation"]
    for text in texts:
        box = text.get_window_extent(renderer)
        points = samples = 0
        for line in lines:
            xy = ax.transData.transform(np.column_stack([line.get_xdata(), line.get_ydata()]))
            xy = xy[np.isfinite(xy).all(axis=1)]
            if line.get_marker() not in ("None", None, "", " "):
                points += int(sum(box.contains(x, y) for x, y in xy))
            if line.get_linestyle() not in ("None", "none", "", " ") and len(xy) > 1:
                t = np.linspace(0, 1, 50)
                dense = np.concatenate([a + np.outer(t, b - a) for a, b in zip(xy[:-1], xy[1:])])
                samples += int(sum(box.contains(x, y) for x, y in dense))
        out["texts"][text.get_text()] = (points, samples)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store")
    parser.add_argument("--var", default=None)
    args = parser.parse_args()
    fig = capture(args.store, args.var)
    result = overlaps(fig)
    print(f"figure {fig.bbox.width:.0f} x {fig.bbox.height:.0f} px; title overflow "
          f"{result['title_overflow_px']:.0f} px")
    for text, (points, samples) in result["texts"].items():
        print(f"  {text!r}: {points} points and {samples} curve samples under it")


if __name__ == "__main__":
    main()
