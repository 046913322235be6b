"""Top-view frames of a run (water depth or speed on the curvilinear grid, logs to scale, piers,
trees, simulated time) and the animated GIF made of them. Headless: matplotlib's Agg canvas only."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402
from PIL import Image  # noqa: E402

FIELDS = {"speed": ("flow speed |u| [m/s]", "viridis"), "depth": ("water depth h [m]", "Blues")}
LOG_FREE, LOG_CAUGHT = "#8b4513", "#d62728"  # drifting logs brown, caught logs red
TREE_COLOUR = "#2e7d32"
MIN_LOG_WIDTH_PT = 0.8  # logs are drawn to scale but never thinner than this, or they vanish
MIN_TREE_SIZE_PT = 2.0  # likewise the diameter of a drawn tree trunk


@dataclass(frozen=True)
class Obstacles2D:
    """What the renderer draws of the fixed obstacles: pier outlines and tree trunks."""

    pier_outlines: list  # list of (k, 2) polygons [m]
    tree_centres: np.ndarray  # (n, 2) [m]
    tree_radii: np.ndarray  # (n,) [m]


def gif_palette(cmap: str) -> Image.Image:
    """The GIF frames' fixed 256 colours: 192 of the colour map, 40 greys (axes, text, piers) and
    the logs' and trees' colours blended onto white in 8 steps (their antialiased edges). Mapping
    each frame onto it is about 40 times cheaper than a median-cut palette per frame
    (docs/performance.md, "The demo"), and every frame of a GIF gets the same colours."""
    colours = [matplotlib.colormaps[cmap](t)[:3] for t in np.linspace(0.0, 1.0, 192)]
    colours += [(g, g, g) for g in np.linspace(0.0, 1.0, 40)]
    for colour in (LOG_FREE, LOG_CAUGHT, TREE_COLOUR):
        rgb = np.array(to_rgb(colour))
        colours += [tuple(rgb + (1.0 - rgb) * w) for w in np.linspace(0.0, 0.875, 8)]
    palette = Image.new("P", (1, 1))
    palette.putpalette([int(round(255 * c)) for colour in colours for c in colour])
    return palette


class TopViewRenderer:
    """Draws frames on one reused figure: ``image`` gives the RGB picture (figures), ``frame`` the
    same mapped onto a fixed palette (GIF frames)."""

    def __init__(self, grid, obstacles: Obstacles2D, field: str = "speed", vmax: float | None = None,
                 width_px: int = 960, dpi: int = 100, window: tuple[float, float, float, float] | None = None):
        if field not in FIELDS:
            raise ValueError(f"render field = {field!r}: allowed values are {sorted(FIELDS)}")
        label, cmap = FIELDS[field]
        self.field = field
        self.palette = gif_palette(cmap)
        x0, x1 = (window[0], window[1]) if window else (grid.x_node.min(), grid.x_node.max())
        y0, y1 = (window[2], window[3]) if window else (grid.y_node.min(), grid.y_node.max())
        pad = 0.03 * max(x1 - x0, y1 - y0)
        aspect = (y1 - y0 + 2 * pad) / (x1 - x0 + 2 * pad)
        self.fig = plt.figure(figsize=(width_px / dpi, max(3.0, width_px / dpi * aspect * 0.85 + 0.8)), dpi=dpi)
        self.ax = self.fig.add_axes([0.06, 0.1, 0.8, 0.82])
        cax = self.fig.add_axes([0.88, 0.1, 0.025, 0.82])
        self.mesh = self.ax.pcolormesh(grid.x_node, grid.y_node, np.zeros(grid.shape), cmap=cmap,
                                       vmin=0.0, vmax=vmax or 1.0, shading="flat")
        self.fig.colorbar(self.mesh, cax=cax, label=label)
        self.vmax_fixed = vmax is not None
        self.ax.set_xlim(x0 - pad, x1 + pad)
        self.ax.set_ylim(y0 - pad, y1 + pad)
        self.ax.set_aspect("equal")
        self.ax.plot(grid.x_node[:, 0], grid.y_node[:, 0], "k-", lw=1.0)
        self.ax.plot(grid.x_node[:, -1], grid.y_node[:, -1], "k-", lw=1.0)
        self.ax.add_collection(PatchCollection([Polygon(p, closed=True) for p in obstacles.pier_outlines],
                                               facecolor="0.3", edgecolor="k", lw=0.5, zorder=3))
        if len(obstacles.tree_centres):  # trunks to scale, but never smaller than a visible dot
            self.fig.canvas.draw()
            size = np.maximum(2.0 * obstacles.tree_radii * self._points_per_metre(), MIN_TREE_SIZE_PT) ** 2
            self.ax.scatter(obstacles.tree_centres[:, 0], obstacles.tree_centres[:, 1], s=size, c=TREE_COLOUR,
                            linewidths=0, zorder=3)
        self.logs = LineCollection([], zorder=4, capstyle="butt")
        self.ax.add_collection(self.logs)
        self.ax.set_xlabel("x [m]")
        self.ax.set_ylabel("y [m]")
        self.title = self.ax.set_title("")

    def _points_per_metre(self) -> float:
        bbox = self.ax.get_window_extent()
        x0, x1 = self.ax.get_xlim()
        return bbox.width / (x1 - x0) * 72.0 / self.fig.dpi

    def frame(self, time: float, flow: dict, logs: dict | None = None) -> Image.Image:
        """One GIF frame: :meth:`image` on the fixed palette of :func:`gif_palette`."""
        return self.image(time, flow, logs).quantize(palette=self.palette, dither=Image.Dither.NONE)

    def image(self, time: float, flow: dict, logs: dict | None = None) -> Image.Image:
        """Draw one picture (RGB). ``flow``: numpy h, u, v (ni, nj). ``logs``: centroid (n,2), angle
        (n,) [rad], length (n,), diameter (n,), released (n,) and caught (n,) booleans, optionally
        retired (n,): logs that left the reach are not drawn."""
        value = np.hypot(flow["u"], flow["v"]) if self.field == "speed" else flow["h"]
        self.mesh.set_array(value.ravel())
        if not self.vmax_fixed:
            self.mesh.set_clim(0.0, max(float(np.nanmax(value)), 1e-6))
        if logs is not None:
            on = np.asarray(logs["released"], dtype=bool) & ~np.asarray(logs.get("retired", False), dtype=bool)
            c, a, half = logs["centroid"][on], logs["angle"][on], 0.5 * logs["length"][on]
            t = np.stack([np.cos(a), np.sin(a)], axis=-1) * half[:, None]
            self.logs.set_segments(np.stack([c - t, c + t], axis=1))
            self.logs.set_linewidths(np.maximum(logs["diameter"][on] * self._points_per_metre(), MIN_LOG_WIDTH_PT))
            self.logs.set_colors(np.where(np.asarray(logs["caught"])[on], LOG_CAUGHT, LOG_FREE))
        minutes, seconds = divmod(time, 60.0)
        self.title.set_text(f"t = {int(minutes):d} min {seconds:04.1f} s")
        self.fig.canvas.draw()
        rgba = np.asarray(self.fig.canvas.buffer_rgba())
        return Image.fromarray(rgba[..., :3])

    def close(self) -> None:
        plt.close(self.fig)


def write_gif(path: str | Path, frames: list, fps: float = 8.0) -> Path:
    """Write the frames as a looping animated GIF."""
    if not frames:
        raise ValueError("write_gif: no frames to write")
    path = Path(path)
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(round(1000.0 / fps)), loop=0,
                   optimize=False, disposal=1)
    return path


def pier_outline(centre, diameter=None, length=None, width=None, angle_deg=0.0, n=24) -> np.ndarray:
    """Polygon of a circular pier (diameter) or a rectangular one (length along angle_deg x width)."""
    cx, cy = centre
    if diameter is not None:
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        return np.stack([cx + 0.5 * diameter * np.cos(t), cy + 0.5 * diameter * np.sin(t)], axis=-1)
    c, s = np.cos(np.deg2rad(angle_deg)), np.sin(np.deg2rad(angle_deg))
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [0.5 * length, 0.5 * width]
    return np.stack([cx + c * corners[:, 0] - s * corners[:, 1], cy + s * corners[:, 0] + c * corners[:, 1]], axis=-1)


def site_obstacles(site) -> Obstacles2D:
    """The piers and trees of a :class:`~taichi_driftwood.site.Site`, as the renderer draws them."""
    outlines = []
    for pier in site.piers:
        p = pier.config
        if p.shape == "circle":
            outlines.append(pier_outline(pier.centre, diameter=p.diameter))
        else:
            outlines.append(pier_outline(pier.centre, length=p.length, width=p.width,
                                         angle_deg=np.degrees(pier.heading)))
    return Obstacles2D(outlines, site.trees, site.tree_radii)


def render_result(path: str | Path, png: str | Path, row: int = -1, field: str = "speed",
                  window: tuple[float, float, float, float] | None = None) -> Path:
    """Top view of a result file at flow snapshot ``row`` with the log row nearest in time."""
    import h5py

    from ..build import validate
    from ..config import Scene
    with h5py.File(path, "r") as f:
        scene = Scene.from_text(f.attrs["scene"])
        t = float(f["snapshots/time"][row])
        flow = {name: f[f"snapshots/{name}"][row] for name in ("h", "u", "v")}
        logs = None
        if "logs" in f:
            g = f["logs"]
            k = int(np.argmin(np.abs(g["time"][:] - t)))
            logs = {"centroid": g["centroid"][k], "angle": g["angle"][k], "length": g["length"][:],
                    "diameter": g["diameter"][:], "released": g["released"][k].astype(bool),
                    "caught": g["caught_by"][k] >= 0,
                    "retired": g["retired"][k].astype(bool) if "retired" in g else False}
    site = validate(scene)
    renderer = TopViewRenderer(site.grid, site_obstacles(site), field=field, vmax=5.0, window=window)
    renderer.image(t, flow, logs).save(png)
    renderer.close()
    return Path(png)
