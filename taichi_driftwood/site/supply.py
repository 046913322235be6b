"""What the river carries in: each log's length (the scene's list in turn, or drawn from a distribution
with the release seed), its diameter (the scene's one, or drawn likewise) and when each log enters the water (all at the start, one every interval, or
by a supply hydrograph of logs per second). NumPy, once, before anything is compiled."""

from __future__ import annotations

import functools
import math

import numpy as np

# the random streams (seed, STREAM) beside the placement's (seed): each draw leaves the others unchanged
LENGTH_STREAM = 1
DIAMETER_STREAM = 2


def log_lengths(logs) -> np.ndarray:
    """(count,) the length of each log [m] of a [logs] section."""
    if logs.lengths is not None:
        return np.resize(np.asarray(logs.lengths, dtype=np.float64), logs.count)
    return _drawn(logs.length_distribution, logs.count, logs.release.seed, LENGTH_STREAM).copy()


def log_diameters(logs) -> np.ndarray:
    """(count,) the diameter of each log [m] of a [logs] section."""
    if logs.diameter_distribution is None:
        return np.full(logs.count, logs.diameter)
    return _drawn(logs.diameter_distribution, logs.count, logs.release.seed, DIAMETER_STREAM).copy()


@functools.lru_cache(maxsize=8)
def _drawn(dist, count: int, seed: int, stream: int) -> np.ndarray:
    """``count`` values from ``dist``; normal and lognormal draws outside [min, max] are drawn again."""
    rng = np.random.default_rng([seed, stream])
    if dist.kind == "uniform":
        return rng.uniform(dist.low, dist.high, count)
    out = np.empty(0)
    while len(out) < count:
        need = count - len(out)
        batch = int(math.ceil(1.2 * need / dist.kept_fraction)) + 8
        if dist.kind == "normal":
            x = rng.normal(dist.mean, dist.std, batch)
        else:
            mu, sigma = dist.log_parameters
            x = rng.lognormal(mu, sigma, batch)
        out = np.concatenate([out, x[(x >= dist.min) & (x <= dist.max)][:need]])
    return out


def log_volumes(logs) -> np.ndarray:
    """(count,) the wood volume of each log [m3]: a cylinder of its length and diameter."""
    return 0.25 * math.pi * log_diameters(logs) ** 2 * log_lengths(logs)


def release_times(logs) -> np.ndarray:
    """(count,) when each log enters the water [s]: log k at start + k interval; with a supply rate, at
    the time the rate's integral from start reaches k + 1; with a volume rate, where it reaches the
    volume of logs 0..k."""
    rel, k = logs.release, np.arange(logs.count, dtype=np.float64)
    if rel.supply is None:
        return rel.start + rel.interval * k
    name, table = rel.supply
    supplied = k + 1.0 if name == "rate" else np.cumsum(log_volumes(logs))
    return rel.start + supply_times(np.asarray(table, dtype=np.float64), supplied)


def supply_times(rate: np.ndarray, supplied: np.ndarray) -> np.ndarray:
    """Times [s] at which the integral of the piecewise-linear ``rate`` (n, 2: t, logs per second; the
    last rate held after the last row) reaches each of ``supplied``; inf where it never does."""
    t, r = rate[:, 0], rate[:, 1]
    total = np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(t))])  # at each row
    out = np.full(supplied.shape, np.inf)
    row = np.searchsorted(total, supplied, side="left") - 1  # the segment in which each is reached
    for k, (n, j) in enumerate(zip(supplied, row)):
        if j < 0:
            out[k] = t[0]
        elif j >= len(t) - 1:  # after the last row, at its rate
            if r[-1] > 0:
                out[k] = t[-1] + (n - total[-1]) / r[-1]
        else:  # within segment j: r[j] tau + slope tau^2 / 2 = n - total[j], the root in [0, dt]
            left, slope = n - total[j], (r[j + 1] - r[j]) / (t[j + 1] - t[j])
            out[k] = t[j] + 2.0 * left / (r[j] + math.sqrt(max(r[j] ** 2 + 2.0 * slope * left, 0.0)))
    return out
