"""Slices of pavings with matplotlib (the optional ``plot`` extra: ``pip install matplotlib``)."""

from __future__ import annotations

import numpy as np

from ._gough import CLASS_NAMES

#: Face colours of the classes, by name.
DEFAULT_COLORS = {
    "inner": "#4caf50",
    "outer": "#e0e0e0",
    "boundary": "#ffb300",
    "pending": "#9e9e9e",
}


def plot_slice(paving, z, ax=None, classes=None, colors=None, title=None):
    """Draws the boxes of ``paving`` that meet the plane at height ``z`` (mm), as rectangles
    ``[x0, x1] × [y0, y1]`` coloured by class, and returns the matplotlib Axes.

    ``classes``: class names to draw (default: every class present, outer boxes only if the
    paving kept them). ``colors``: a dict overriding ``DEFAULT_COLORS``. ``ax``: the Axes to draw
    on (default: a new figure). The boxes and their classes are the library's; this function
    only selects the ones whose z edge contains ``z`` and draws them.
    """
    try:
        import matplotlib.pyplot as plt
        from matplotlib.collections import PatchCollection
        from matplotlib.patches import Patch, Rectangle
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "plot_slice needs matplotlib: pip install matplotlib (or the gough[plot] extra)"
        ) from e

    z = float(z)
    boxes = np.asarray(paving.boxes)
    codes = np.asarray(paving.classes)
    palette = dict(DEFAULT_COLORS)
    if colors:
        palette.update(colors)
    if classes is None:
        classes = list(CLASS_NAMES)
    unknown = [c for c in classes if c not in CLASS_NAMES]
    if unknown:
        raise ValueError(f"unknown class names {unknown!r} (known: {', '.join(CLASS_NAMES)})")
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    at_z = (boxes[:, 4] <= z) & (z <= boxes[:, 5])
    handles = []
    # Outer first, then inner, pending, boundary on top.
    for name in sorted(classes, key=("outer", "inner", "pending", "boundary").index):
        code = CLASS_NAMES.index(name)
        sel = boxes[at_z & (codes == code)]
        if len(sel) == 0:
            continue
        rects = [Rectangle((b[0], b[2]), b[1] - b[0], b[3] - b[2]) for b in sel]
        ax.add_collection(
            PatchCollection(rects, facecolor=palette[name], edgecolor="none", linewidth=0)
        )
        handles.append(Patch(facecolor=palette[name], label=f"{name} ({len(sel)})"))
    (x0, x1), (y0, y1), _ = paving.region
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    if title is None:
        title = f"{paving.command} ({paving.method}), z = {z:g} mm, eps {paving.eps:g} mm"
    ax.set_title(title)
    if handles:
        ax.legend(handles=handles, loc="upper right", fontsize="small")
    return ax
