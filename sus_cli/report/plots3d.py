"""3-D pictures of a model at equilibrium and of its mode shapes.

Bodies are drawn from their shapes (box, cylinder, truncated cone; a small cube when a
body has none), wires as lines between their flexure points, floats and blade tips as
dots, and blades as thin tapered plates ending at their tips. A model file gives a
blade's tip but not its root, so the plate is schematic: it lies in the host's
horizontal plane and runs from the tip towards the host's vertical axis, its root moving
with the host and its tip with the tip frame, so a mode's blade deflection shows.

A mode picture shows the equilibrium faint and the displaced model solid, from several
viewpoints. Axes are labelled in the model's own frame, lower case as its coordinates
are named (``model.conventions.FRAMES[frame].axis_names``: x, y, z for LIGO; z, x, y
for Virgo/KAGRA along the internal x, y, z); the vertical is up in both. Every picture is
written atomically, and an existing file is refused unless ``force``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..mechanics.kinematics import Context, OffsetFrame
from ..model.conventions import FRAMES
from .files import check_writable, write_atomic
from .plot_canvas import new_figure

VIEWS = {"front": (5, 0), "side": (5, -90), "top": (89, -90), "iso": (22, -55)}
BLADE_COLOUR = "#4d4d4d"
COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"]


def _pose(frame, x, order):
    ctx = Context(x, list(frame.deps), order)
    origin, rot = frame.pose(ctx)
    return origin.val, rot.val


def scene(model, x: np.ndarray) -> dict:
    """World geometry (internal axes) of the model at coordinates x."""
    c = model.compiled
    bodies = []
    for k, b in enumerate(c.bodies):
        origin, rot = _pose(b.frame, x, c.order)
        bodies.append({"id": b.id, "label": b.label or b.id, "origin": origin, "rot": rot, "shape": b.shape,
                       "colour": COLOURS[k % len(COLOURS)]})
    wires = []
    eq = model.equilibrium()
    for w in c.wires:
        t = eq.solved(w.term)   # the wire with its solved flexure shifts
        p1, p2 = t.ends()
        o1, r1 = _pose(t.frame1, x, c.order)
        o2, r2 = _pose(t.frame2, x, c.order)
        wires.append((o1 + r1 @ p1, o2 + r2 @ p2))
    floats = []
    for name in c.floats:
        origin, _ = _pose(c.frames[name], x, c.order)
        floats.append(origin)
    support, _ = _pose(c.support.frame, x, c.order)
    return {"bodies": bodies, "wires": wires, "floats": floats, "support": support,
            "blades": [_blade_plate(root, tip, x, c.order) for root, tip in blades(model)]}


def blades(model) -> list[tuple]:
    """(root, tip) frames of each blade spring: the root an OffsetFrame on the host, at the tip's rest point."""
    return [(s.frame_a, s.frame_b) for s in model.compiled.springs
            if s.blade and isinstance(s.frame_a, OffsetFrame)]


def _blade_plate(root: OffsetFrame, tip, x, order) -> np.ndarray:
    """A tapered plate (triangle: root edge, tip point) in world coordinates.

    In the host's axes the plate lies horizontal, from the tip's rest point towards the
    host's vertical axis (along the host's x when the tip is on that axis); its length is
    half the tip's distance from the axis, at least 4 cm, and its root is as wide as a
    third of its length."""
    at = root.at
    radial = np.array([at[0], at[1], 0.0])
    r = float(np.linalg.norm(radial))
    u = radial / r if r > 1e-9 else np.array([1.0, 0.0, 0.0])
    length = max(0.5 * r, 0.04)
    n = np.array([-u[1], u[0], 0.0])
    corners_local = [at - length * u + length / 6 * n, at - length * u - length / 6 * n]
    ctx = Context(x, list(root.base.deps), order)
    o, rot = root.base.pose(ctx)
    corners = [o.val + rot.val @ p for p in corners_local]
    tip_point, _ = _pose(tip, x, order)
    return np.array([corners[0], corners[1], tip_point])


def _faces(shape, origin, rot, size_hint):
    """Polygons (list of (k, 3) arrays) of a body's shape in world coordinates."""
    if shape is None:
        shape = {"kind": "box", "size": np.full(3, size_hint)}
    if shape["kind"] == "box":
        h = shape["size"] / 2
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        quads = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
        pts = origin + corners @ rot.T
        return [pts[list(q)] for q in quads]
    axis = shape["axis"] / np.linalg.norm(shape["axis"])
    u = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    n = 28
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    half = shape["length"] / 2
    ring1 = (-half * axis)[None] + shape["radius1"] * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
    ring2 = (half * axis)[None] + shape["radius2"] * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
    r1, r2 = origin + ring1 @ rot.T, origin + ring2 @ rot.T
    sides = [np.array([r1[i], r1[(i + 1) % n], r2[(i + 1) % n], r2[i]]) for i in range(n)]
    return sides + [r1, r2]


def extent(sc) -> tuple[np.ndarray, float]:
    pts = [b["origin"] for b in sc["bodies"]] + [p for w in sc["wires"] for p in w] + [sc["support"]]
    pts = np.array(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return (lo + hi) / 2, max(np.max(hi - lo), 1e-3)


def _label_anchors(bodies, size_hint) -> list[tuple[np.ndarray, str]]:
    """Where each body's label goes: beside it on the +y side (internal transverse axis).

    Bodies whose centres nearly coincide (a mass inside its recoil mass) are one group:
    their labels share the indent of the widest and are stacked downwards."""
    groups: list[list[dict]] = []
    for b in bodies:
        for g in groups:
            if np.linalg.norm(b["origin"] - g[0]["origin"]) < 3 * size_hint:
                g.append(b)
                break
        else:
            groups.append([b])
    out = []
    for g in groups:
        reach = max(max(np.max(np.abs(p - b["origin"])) for p in _faces(b["shape"], b["origin"], b["rot"], size_hint))
                    for b in g)
        for k, b in enumerate(g):
            out.append((g[0]["origin"] + np.array([0, 1.2 * reach, -2.2 * k * size_hint]), b["label"]))
    return out


def _draw(ax, sc, *, alpha, linewidth, labels, size_hint, faint=False):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    for b in sc["bodies"]:
        polys = [p[:, [0, 1, 2]] for p in _faces(b["shape"], b["origin"], b["rot"], size_hint)]
        colour = "#bbbbbb" if faint else b["colour"]
        coll = Poly3DCollection(polys, facecolor=colour, edgecolor="none" if faint else "#333333",
                                linewidth=0.2, alpha=alpha)
        try:  # the limits are set from the scene, not autoscaled (autoscaling can overflow on new axes)
            ax.add_collection3d(coll, autolim=False)
        except TypeError:  # pragma: no cover - matplotlib < 3.9
            ax.add_collection3d(coll)
    if labels:
        for anchor, text in _label_anchors(sc["bodies"], size_hint):
            ax.text(*anchor, text, fontsize=7, ha="left", zorder=1000)
    for plate in sc.get("blades", []):
        colour = "#aaaaaa" if faint else BLADE_COLOUR
        coll = Poly3DCollection([plate], facecolor=colour, edgecolor=colour, linewidth=0.4, alpha=alpha)
        try:
            ax.add_collection3d(coll, autolim=False)
        except TypeError:  # pragma: no cover - matplotlib < 3.9
            ax.add_collection3d(coll)
    if sc.get("blades"):   # a thick centre line: seen edge-on, a plate vanishes
        centres = [((plate[0] + plate[1]) / 2, plate[2]) for plate in sc["blades"]]
        _segments(ax, centres, color="#aaaaaa" if faint else BLADE_COLOUR, lw=2.6 * linewidth, alpha=alpha,
                  solid_capstyle="butt")
    if sc["wires"]:
        _segments(ax, sc["wires"], color="#999999" if faint else "black", lw=linewidth, alpha=alpha)
    if sc["floats"]:
        f = np.array(sc["floats"])
        ax.scatter(*f.T, s=6 if faint else 10, color="#999999" if faint else "#d62728", alpha=alpha, depthshade=False)


def _segments(ax, segments, **style):
    """Straight 3-D lines, one for each (p1, p2), as one Line3D broken by NaN points: one
    artist instead of one a segment (~40 in a quad: ~0.5 ms each to build and draw), and
    without ax.plot's argument parsing and autoscaling (the limits are set by label_axes).
    Lines are drawn before the bodies, which cover them, as separate lines were."""
    from mpl_toolkits.mplot3d.art3d import Line3D

    points = np.full((3 * len(segments), 3), np.nan)
    points[0::3] = [p1 for p1, _ in segments]
    points[1::3] = [p2 for _, p2 in segments]
    ax.add_line(Line3D(*points.T, **style))


CUSTOM_VIEW_ZOOM = 0.88   # an ELEV,AZIM view's scene drawn this much smaller in its axes: its axis labels stay
                          # inside the margins measured for the named views (at 30,-40 the z label stood
                          # beyond the right edge; tight_layout does not see 3-D axis labels either)


def label_axes(ax, centre, span, frame, elev=None, azim=None, zoom: float = 1.0):
    """Limits, labels (model-frame names) and ticks; the axis pointing at the viewer gets no tick labels.

    Seen end-on (front, side and top views), an axis is foreshortened to a few pixels and
    its tick labels would pile up on each other. ``zoom``: the scene's size within the axes
    (matplotlib's box-aspect zoom; below 1 leaves room for axis labels off the named views)."""
    from matplotlib.ticker import FixedLocator, NullFormatter

    names = FRAMES[frame].axis_names
    half = span * 0.55
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    axes = (ax.xaxis, ax.yaxis, ax.zaxis)
    if elev is None:
        elev, azim = ax.elev, ax.azim
    e, a = np.radians(elev), np.radians(azim)
    # the direction from the scene to the viewer: an axis along it points at (+) or away from (−) the viewer
    towards_viewer = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    for k, (axis, setter) in enumerate(zip(axes, (ax.set_xlabel, ax.set_ylabel, ax.set_zlabel))):
        axis.set_major_locator(FixedLocator(_ticks(*axis.get_view_interval())))
        if abs(towards_viewer[k]) > 0.9:
            axis.set_major_formatter(NullFormatter())
            where = "towards viewer" if towards_viewer[k] > 0 else "away from viewer"
            setter(f"{names[k]} ({where})" if k < 2 else "", fontsize=6, labelpad=-8)
        else:
            setter(f"{names[k]} (m)", fontsize=7)
    ax.tick_params(labelsize=6)
    try:
        ax.set_box_aspect((1, 1, 1), zoom=zoom)
    except AttributeError:  # pragma: no cover - old matplotlib
        pass


def _ticks(lo: float, hi: float) -> np.ndarray:
    """At most 5 round ticks (MaxNLocator(5)), those within [lo, hi] (with the axis's own
    tolerance): an axis draws only those, but would build a tick for each one its
    locator returns (~1 ms each, 12 of 48 in a quad picture lie outside)."""
    from matplotlib.ticker import MaxNLocator

    ticks = MaxNLocator(5).tick_values(lo, hi)
    tolerance = 1e-10 * (hi - lo)
    return ticks[(ticks >= lo - tolerance) & (ticks <= hi + tolerance)]


def mode_displacement(model, mode) -> np.ndarray:
    """The mode shape over all coordinates: vars from the shape, floats relaxed statically."""
    return model.equilibrium().matrices.extend(mode.shape)


def default_scale(model, v: np.ndarray, span: float) -> float:
    """Scale of the shape so that the point of a body that moves most moves 4 % of the model's size."""
    x = model.equilibrium().x
    eps = 1e-7
    a, b = scene(model, x), scene(model, x + eps * v)
    hint = span * 0.03
    move = 0.0
    for ba, bb in zip(a["bodies"], b["bodies"]):
        pa = np.vstack(_faces(ba["shape"], ba["origin"], ba["rot"], hint))
        pb = np.vstack(_faces(bb["shape"], bb["origin"], bb["rot"], hint))
        move = max(move, np.max(np.linalg.norm(pb - pa, axis=1)))
    return 0.04 * span * eps / move if move > 0 else 0.0


def _setup(model, mode_index: int | None, amplitude: float | None):
    """Equilibrium scene, its centre and size, and (for a mode) the mode, shape and scale."""
    x = model.equilibrium().x
    base = scene(model, x)
    centre, span = extent(base)
    mode = v = None
    scale = 0.0
    if mode_index is not None:
        mode = model.modes()[mode_index - 1]
        v = mode_displacement(model, mode)
        scale = default_scale(model, v, span) if amplitude is None else amplitude
    return x, base, centre, span, mode, v, scale


def default_views(mode_index: int | None) -> list[str]:
    """The views drawn when none are asked for: three for a mode, two for the model at rest."""
    return ["front", "side", "iso"] if mode_index else ["iso", "front"]


def plot(model, path: Path, mode_index: int | None = None, amplitude: float | None = None,
         views: list[str] | None = None, *, force: bool = False) -> float:
    """A picture of the model at equilibrium, or of one mode, from several viewpoints.

    Bodies are labelled in every view of an equilibrium picture and in the first view of
    a mode picture. Returns the scale the unit-norm mode shape was drawn with (0 without
    a mode)."""
    from .plots import save_figure

    path = check_writable(path, force)
    c = model.compiled
    x, base, centre, span, mode, v, scale = _setup(model, mode_index, amplitude)
    size_hint = span * 0.03
    views = views or default_views(mode_index)
    fig = new_figure(4.2 * len(views), 5.2)
    title = f"{c.name} at equilibrium"
    displaced = None
    if mode is not None:
        displaced = scene(model, x + scale * v)
        from .tables import format_dominant

        kind = format_dominant(mode.dominant(model.coordinates, 0.3)[:3])
        title = f"{c.name} mode {mode.index}: {mode.frequency:.4g} Hz  {kind}"
    for k, view in enumerate(views):
        ax = fig.add_subplot(1, len(views), k + 1, projection="3d")
        ax.set_autoscale_on(False)   # label_axes sets the limits; autoscaling after each line cost ~60 ms
        if displaced is None:
            _draw(ax, base, alpha=0.85, linewidth=1.0, labels=True, size_hint=size_hint)
        else:
            _draw(ax, base, alpha=0.18, linewidth=0.6, labels=False, size_hint=size_hint, faint=True)
            _draw(ax, displaced, alpha=0.9, linewidth=1.0, labels=k == 0, size_hint=size_hint)
        elev, azim = VIEWS.get(view, (20, -60)) if isinstance(view, str) else view
        ax.view_init(elev=elev, azim=azim)
        label_axes(ax, centre, span, c.frame, elev, azim, zoom=1.0 if isinstance(view, str) else CUSTOM_VIEW_ZOOM)
        ax.set_title(view if isinstance(view, str) else f"elev {elev}, azim {azim}", fontsize=8)
    fig.suptitle(title, fontsize=10)
    _margins(fig, len(views))
    save_figure(fig, path, force=force)
    return float(scale)


def _margins(fig, views: int) -> None:
    """Margins in inches as tight_layout finds them for these pictures (0.15 in around, the
    title's 0.44 in at the top; measured on the bundled models, 2 and 3 views), without its
    extra pass over every 3-D artist (~130 ms)."""
    width, height = fig.get_size_inches()
    left, right, bottom, top, gap = 0.15, 0.3, 0.15, 0.44, 0.32
    axes_width = (width - left - right - (views - 1) * gap) / views
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height, top=1 - top / height,
                        wspace=gap / axes_width)


def animate(model, path: Path, mode_index: int, amplitude: float | None = None, frames: int = 24,
            view=(22, -55), *, force: bool = False) -> Path:
    """An animated GIF of one mode oscillating (matplotlib's Pillow writer), written atomically."""
    path = check_writable(path, force)
    from matplotlib.animation import FuncAnimation, PillowWriter

    c = model.compiled
    x, base, centre, span, mode, v, scale = _setup(model, mode_index, amplitude)
    size_hint = span * 0.03
    fig = new_figure(5, 5.5, dpi=100)   # the frames are written at the figure's resolution
    ax = fig.add_subplot(projection="3d")

    def frame(i):
        ax.cla()
        ax.set_autoscale_on(False)   # as in plot(): the limits come from label_axes
        phase = np.sin(2 * np.pi * i / frames)
        _draw(ax, base, alpha=0.15, linewidth=0.5, labels=False, size_hint=size_hint, faint=True)
        _draw(ax, scene(model, x + phase * scale * v), alpha=0.9, linewidth=1.0, labels=False, size_hint=size_hint)
        ax.view_init(*view)
        label_axes(ax, centre, span, c.frame, *view)
        ax.set_title(f"{c.name} mode {mode.index}: {mode.frequency:.4g} Hz", fontsize=9)
        return []

    frame(0)  # axes limits set before the animation draws anything
    anim = FuncAnimation(fig, frame, frames=frames, init_func=lambda: frame(0), blit=False)

    def save(tmp):
        # mplot3d's projection can overflow on an intermediate draw (seen now and then in its
        # proj3d.dot); the frames themselves are finite, so keep numpy quiet while saving
        with np.errstate(over="ignore", invalid="ignore"):
            anim.save(tmp, writer=PillowWriter(fps=12))

    return write_atomic(path, save, force=force)
