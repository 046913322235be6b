"""The top view: GIF frames on the fixed palette look like the full-colour picture."""

import numpy as np
from matplotlib.colors import to_rgb

from taichi_driftwood.build import validate
from taichi_driftwood.demo.driftwood import build
from taichi_driftwood.output.render import LOG_CAUGHT, TopViewRenderer, site_obstacles


def test_a_gif_frame_keeps_the_colours_of_the_picture():
    scene = build("forest", quick=True)
    site = validate(scene)
    grid = site.grid
    renderer = TopViewRenderer(grid, site_obstacles(site), field="speed", vmax=5.0)
    shape = grid.shape
    flow = {"u": np.linspace(0.0, 5.0, shape[0])[:, None] * np.ones(shape), "v": np.zeros(shape),
            "h": np.ones(shape)}
    rng = np.random.default_rng(3)
    n = 20
    centres = np.stack([grid.x_node[:-1, :-1].ravel(), grid.y_node[:-1, :-1].ravel()], axis=1)
    logs = {"centroid": centres[rng.integers(0, len(centres), n)] + 2.0, "angle": rng.random(n) * np.pi,
            "length": np.full(n, 10.0), "diameter": np.full(n, 0.6), "released": np.ones(n, bool),
            "caught": np.arange(n) % 2 == 0}
    picture = np.asarray(renderer.image(70.0, flow, logs)).astype(float)
    frame = np.asarray(renderer.frame(70.0, flow, logs).convert("RGB")).astype(float)
    renderer.close()
    error = np.abs(picture - frame)
    assert error.mean() < 1.0 and np.percentile(error, 99) <= 6.0   # 0-255 levels
    red = np.round(255 * np.array(to_rgb(LOG_CAUGHT)))
    assert (np.abs(frame - red).max(axis=-1) == 0).sum() > 50   # the caught logs keep their red exactly
