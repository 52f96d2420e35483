"""Figures drawn from meshes and stored tables (matplotlib, no screen needed)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from aga_studio.physics.mesh import REGIONS, PanelMesh
from aga_studio.store import atomic_write_bytes

REGION_COLORS = {"nose": "#d62728", "leading_edge": "#ff7f0e", "lower": "#1f77b4",
                 "upper": "#aec7e8", "base": "#7f7f7f"}

# (title, horizontal axis, vertical axis, depth axis that faces the viewer, depth sign)
VIEWS = (("planform (from above)", 0, 1, 2, 1.0),
         ("side", 0, 2, 1, -1.0),
         ("base (from behind)", 1, 2, 0, 1.0))
AXIS_NAMES = ("x, m", "y, m", "z, m")


def pyplot():
    """matplotlib.pyplot on the Agg backend (files, no screen), imported by the code that draws:
    its import costs ~0.5 s, which a listing, a config error or a figure-less run should not pay.
    Every figure of the project gets pyplot here, so that none can start another backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_view(ax, mesh: PanelMesh, h: int, v: int, depth: int, sign: float) -> None:
    """The mesh's panels projected on (h, v), far first (painter's order), each filled in its
    region's colour. One gouraud-shaded triangle mesh (matplotlib's TriMesh, its three vertex
    colours the panel's) rather than a polygon per panel: Agg fills it in one call, where a
    PolyCollection builds a Path object per panel (~10 000 a mesh, 1.9x the whole figure's
    CPU); its limits are set from the vertices, so matplotlib computes no extents of its own."""
    from matplotlib.collections import TriMesh
    from matplotlib.colors import to_rgba_array
    from matplotlib.tri import Triangulation

    assert mesh.region is not None  # set on construction
    triangles = mesh.vertices[mesh.faces]  # (F, 3, 3)
    order = np.argsort(sign * triangles[:, :, depth].mean(axis=1))  # painter: far first
    drawn = triangles[order]
    corners = np.arange(3 * len(drawn)).reshape(-1, 3)
    region_rgba = to_rgba_array([REGION_COLORS[region] for region in REGIONS])
    panels = TriMesh(Triangulation(drawn[:, :, h].ravel(), drawn[:, :, v].ravel(), corners),
                     facecolors=np.repeat(region_rgba[mesh.region[order]], 3, axis=0))
    panels.set_in_layout(False)  # inside the axes' limits
    ax.add_collection(panels, autolim=False)
    ax.set_xlim(triangles[:, :, h].min(), triangles[:, :, h].max())
    ax.set_ylim(triangles[:, :, v].min(), triangles[:, :, v].max())
    ax.set_aspect("equal")
    ax.set_xlabel(AXIS_NAMES[h])
    ax.set_ylabel(AXIS_NAMES[v])


def save_figure(fig, path: Path, crop: bool = False) -> Path:
    """The figure as PNG at `path` (atomic). At its own size, laid out by its own tight_layout;
    `crop` trims it to what is drawn (bbox_inches="tight", which draws the whole figure once
    more only to measure it: ~45 % of a save, measured) for the figures whose equal-aspect axes
    leave margins no layout removes."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=130, bbox_inches="tight" if crop else None)
    pyplot().close(fig)
    atomic_write_bytes(path, buffer.getvalue())
    return path


def three_views(shapes: Sequence[tuple[str, PanelMesh]], path: Path) -> Path:
    """Planform, side and base views of each shape, one row per shape (paper Figs. 2 and 8)."""
    plt = pyplot()
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(len(shapes), 3, figsize=(13, 2.6 * len(shapes) + 0.6),
                             squeeze=False, gridspec_kw={"width_ratios": [3, 3, 1.3]})
    for row, (label, mesh) in enumerate(shapes):
        for col, (title, h, v, depth, sign) in enumerate(VIEWS):
            ax = axes[row, col]
            _draw_view(ax, mesh, h, v, depth, sign)
            ax.set_title(f"{label}: {title}" if col == 0 else title, fontsize=9)
    handles = [Patch(color=REGION_COLORS[r], label=r) for r in REGIONS]
    fig.legend(handles=handles, loc="lower center", ncol=len(REGIONS), frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return save_figure(fig, path)
