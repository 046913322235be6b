"""What the river carries in: log lengths and diameters from distributions, and a supply hydrograph
of logs or of wood volume per second, each against its exact answer; bad tables refused in one line; a run releases
the logs when the supply says, each log built to its own diameter."""

import math

import numpy as np
import pytest

from taichi_driftwood.build import build_simulation, validate
from taichi_driftwood.config import Scene, SceneError
from taichi_driftwood.logs.shapes import LogShape, element_diameters
from taichi_driftwood.site import log_diameters, log_lengths, log_volumes, release_times
from taichi_driftwood.site.supply import supply_times

SCENE = """
[scene]
name = "supply"
[grid]
kind = "straight"
length = 120.0
width = 20.0
ds = 4.0
nj = 6
[bed]
slope = 0.01
[boundary.xi_min]
kind = "inflow_discharge"
discharge = 40.0
[boundary.xi_max]
kind = "normal_depth"
[initial]
kind = "uniform"
[logs]
count = 6
lengths = [4.0, 6.0]
[logs.release]
s_start = 20.0
s_end = 32.0
eta_from = 0.3
eta_to = 0.7
start = 1.0
[run]
duration = 14.0
"""  # a little channel, 6 logs of 4 and 6 m released at t = 1 s


def scene_with(**release):
    lines = "".join(f"\n{k} = {v}" for k, v in release.items())
    return Scene.from_text(SCENE.replace("start = 1.0", "start = 1.0" + lines))


def logs_with(text: str, count: int = 6):
    """The scene's [logs] with ``text`` in place of its lengths line, and ``count`` logs."""
    import re
    return Scene.from_text(re.sub(r"lengths = \[[^\]]*\]", text, SCENE).replace("count = 6", f"count = {count}"))


def test_a_constant_rate_supplies_a_log_every_one_over_rate_seconds():
    times = release_times(scene_with(rate="[[0.0, 2.0]]").logs)
    assert np.allclose(times, 1.0 + (np.arange(6) + 1) / 2.0, rtol=0, atol=1e-12)


def test_a_constant_wood_supply_lets_each_log_in_once_its_volume_has_come():
    q = 0.05  # m3 of wood per second
    logs = scene_with(volume_rate=f"[[0.0, {q}]]").logs
    volume = 0.25 * math.pi * 0.2 ** 2 * np.resize([4.0, 6.0], 6)  # cylinders of 4 and 6 m, 0.2 m thick
    assert np.allclose(log_volumes(logs), volume, rtol=1e-15)
    assert np.allclose(release_times(logs), 1.0 + np.cumsum(volume) / q, rtol=0, atol=1e-12)


def test_a_rising_rate_supplies_as_its_integral_says():
    # rate R t / T: N(t) = R t^2 / (2 T), so log k enters at sqrt(2 T (k + 1) / R); the last rate held after T
    r, t_end = 4.0, 2.0
    times = supply_times(np.array([[0.0, 0.0], [t_end, r]]), np.arange(1.0, 8.0))
    exact = np.where(np.arange(1.0, 8.0) <= 0.5 * r * t_end, np.sqrt(2 * t_end * np.arange(1.0, 8.0) / r),
                     t_end + (np.arange(1.0, 8.0) - 0.5 * r * t_end) / r)
    assert np.allclose(times, exact, rtol=0, atol=1e-12)
    # a falling limb: rate 6 to 0 over 2 s supplies 6 logs, the k-th where 6 tau - 1.5 tau^2 = k
    falling = supply_times(np.array([[0.0, 6.0], [2.0, 0.0]]), np.array([1.0, 3.0, 6.0, 7.0]))
    tau = (6.0 - np.sqrt(36.0 - 6.0 * np.array([1.0, 3.0, 6.0]))) / 3.0
    assert np.allclose(falling[:3], tau, rtol=0, atol=1e-9) and math.isinf(falling[3])


@pytest.mark.parametrize("release, message", [
    ({"rate": "[[1.0, 2.0]]"}, r"^logs\.release\.rate\[1\] = \[1\.0, 2\.0\]: the first row must be at t = 0"),
    ({"rate": "[[0.0, 1.0], [0.0, 2.0]]"}, r"^logs\.release\.rate\[2\] = \[0\.0, 2\.0\]: times must rise strictly"),
    ({"rate": "[[0.0, -1.0]]"}, r"^logs\.release\.rate\[1\] = \[0\.0, -1\.0\]: negative rate"),
    ({"rate": "[[0.0, 1.0]]", "interval": 2.0}, r"^logs\.release\.interval = 2\.0: give interval or rate, not both$"),
    ({"rate": "[[0.0, 2.0], [1.0, 0.0]]"}, r"^logs\.release\.rate: supplies 1 logs and then none; logs\.count = 6 "
                                           r"needs more$"),
    ({"rate": "[[0.0, 1.0]]", "volume_rate": "[[0.0, 0.1]]"}, r"^logs\.release\.volume_rate: give rate or "
                                                              r"volume_rate, not both$"),
    ({"volume_rate": "[[0.0, 0.1]]", "interval": 2.0}, r"^logs\.release\.interval = 2\.0: give interval or "
                                                       r"volume_rate, not both$"),
    ({"volume_rate": "[[0.0, -0.1]]"}, r"^logs\.release\.volume_rate\[1\] = \[0\.0, -0\.1\]: negative rate; allowed "
                                       r"m3 per second >= 0$"),
])
def test_a_bad_supply_is_refused_in_one_line(release, message):
    with pytest.raises(SceneError, match=message):
        scene_with(**release)


def test_a_wood_supply_that_ends_before_the_logs_have_come_is_refused_in_one_line():
    # 0.1 m3/s falling to 0 over 10 s supplies 0.5 m3; the six logs (30 m of 0.2 m logs) hold 0.94 m3
    with pytest.raises(SceneError, match=r"^logs\.release\.volume_rate: supplies 0\.5 m3 of wood and then none; the 6 "
                                         r"logs hold 0\.9425 m3$"):
        validate(scene_with(volume_rate="[[0.0, 0.1], [10.0, 0.0]]"))


def test_lengths_drawn_from_a_distribution_keep_its_bounds_and_moments_and_the_seed_fixes_them():
    n = 20000
    uniform = logs_with('[logs.length_distribution]\nkind = "uniform"\nlow = 2.0\nhigh = 4.0', n)
    x = log_lengths(uniform.logs)
    assert x.min() >= 2.0 and x.max() < 4.0 and abs(x.mean() - 3.0) < 4 * (2 / math.sqrt(12)) / math.sqrt(n)
    wide = logs_with('[logs.length_distribution]\nkind = "lognormal"\nmean = 3.0\nstd = 0.6\nmin = 0.5\nmax = 50.0', n)
    y = log_lengths(wide.logs)  # the truncation keeps all but ~1e-11 of it: the moments are the given ones
    assert abs(y.mean() - 3.0) < 4 * 0.6 / math.sqrt(n) and abs(y.std() / 0.6 - 1) < 0.05
    cut = logs_with('[logs.length_distribution]\nkind = "normal"\nmean = 3.0\nstd = 1.0\nmin = 2.5\nmax = 3.5', n)
    z = log_lengths(cut.logs)
    assert z.min() >= 2.5 and z.max() <= 3.5 and len(z) == n
    assert np.array_equal(log_lengths(cut.logs), z)  # the release seed fixes them
    assert cut.logs.length_distribution.kept_fraction == pytest.approx(math.erf(0.5 / math.sqrt(2)), rel=1e-12)


@pytest.mark.parametrize("text, message", [
    ('[logs.length_distribution]\nkind = "uniform"\nlow = 4.0\nhigh = 2.0',
     r"^logs\.length_distribution\.high = 2\.0: must exceed low = 4 m$"),
    ('[logs.length_distribution]\nkind = "normal"\nmean = 3.0\nstd = 0.1\nmin = 4.0\nmax = 5.0',
     r"^logs\.length_distribution\.min = 4\.0: \[min, max\] holds 0 of the distribution; allowed at least 0\.001$"),
    ('[logs.length_distribution]\nkind = "normal"\nmean = 3.0\nstd = 0.1', r"^logs\.length_distribution\.min: required"),
    ('lengths = [2.0]\n[logs.length_distribution]\nkind = "uniform"\nlow = 2.0\nhigh = 4.0',
     r"^logs\.lengths = \[2\.0\]: give the logs' lengths or length_distribution \(exactly one\)$"),
])
def test_a_bad_length_distribution_is_refused_in_one_line(text, message):
    with pytest.raises(SceneError, match=message):
        logs_with(text)


def test_a_run_releases_the_logs_as_the_supply_says():
    scene = Scene.from_text(SCENE.replace("start = 1.0", "start = 1.0\nrate = [[0.0, 0.0], [2.0, 2.0]]"))
    sim = build_simulation(scene, site=validate(scene))
    # N(t) = t^2 / 2 from start to 2 logs at 2 s, then 2 per second: log k enters where N = k + 1
    expected = 1.0 + np.array([math.sqrt(2.0), 2.0, 2.5, 3.0, 3.5, 4.0])
    assert np.allclose(sim.coupling.release_times, expected, rtol=0, atol=1e-12)
    sim.run(until=2.7)
    assert int(np.sum(~sim.coupling.waiting)) == 1  # in the water
    sim.run(until=3.2)
    assert int(np.sum(~sim.coupling.waiting)) == 2


DIAMETERS = '[logs.diameter_distribution]\nkind = "uniform"\nlow = 0.2\nhigh = 0.6'
LENGTHS = '[logs.length_distribution]\nkind = "uniform"\nlow = 3.0\nhigh = 6.0'


def test_diameters_drawn_from_a_distribution_keep_its_bounds_and_leave_the_lengths_as_they_were():
    n = 20000
    scene = logs_with(LENGTHS + "\n" + DIAMETERS, n)
    d = log_diameters(scene.logs)
    assert d.min() >= 0.2 and d.max() < 0.6 and abs(d.mean() - 0.4) < 4 * (0.4 / math.sqrt(12)) / math.sqrt(n)
    lengths = log_lengths(scene.logs)  # a stream of its own: the lengths are those drawn without diameters
    assert np.array_equal(lengths, log_lengths(logs_with(LENGTHS, n).logs))
    assert abs(np.corrcoef(lengths, d)[0, 1]) < 4 / math.sqrt(n)  # drawn independently
    assert np.array_equal(log_diameters(logs_with("lengths = [4.0, 6.0]").logs), np.full(6, 0.2))  # one diameter


@pytest.mark.parametrize("text, message", [
    ("diameter = 0.3\n" + DIAMETERS, r"^logs\.diameter = 0\.3: give diameter or diameter_distribution, not both$"),
    ("element_spacing = 0.1\n" + DIAMETERS, r"^logs\.element_spacing = 0\.1: with diameter_distribution each log's "
                                            r"elements are one of its diameters apart; leave element_spacing out$"),
    (DIAMETERS.replace("high = 0.6", "high = 7.0"), r"^logs\.diameter_distribution\.high = 7\.0: out of range; "
                                                   r"allowed diameter <= 5 m$"),
    (DIAMETERS.replace("high = 0.6", "high = 4.5"), r"^logs\.lengths\[1\] = 4\.0: shorter than the diameter; allowed "
                                                   r"length >= the greatest diameter = 4\.5 m$"),
    (DIAMETERS.replace("high = 0.6", "high = 0.1"), r"^logs\.diameter_distribution\.high = 0\.1: must exceed low"),
])
def test_a_bad_diameter_distribution_is_refused_in_one_line(text, message):
    with pytest.raises(SceneError, match=message):
        logs_with("lengths = [4.0, 6.0]\n" + text)


def test_each_log_is_built_to_its_own_diameter_and_the_result_records_it():
    scene = logs_with("lengths = [4.0, 6.0]\n" + DIAMETERS)
    d, lengths = log_diameters(scene.logs), log_lengths(scene.logs)
    assert np.ptp(d) > 0.1
    sim = build_simulation(scene, site=validate(scene))
    logs = sim.coupling.logs
    first, count, radius = logs.first.to_numpy(), logs.count.to_numpy(), logs.radius.to_numpy()
    for k in range(scene.logs.count):
        centres, diameters = element_diameters(LogShape(lengths[k], d[k]))  # a row of touching spheres of d_k
        assert count[k] == len(centres) and np.allclose(radius[first[k]:first[k] + count[k]], 0.5 * d[k], rtol=1e-12)
    sim.run(until=6.0)
    monitor = sim.callbacks["logs"].func
    assert np.array_equal(monitor.diameter, d) and monitor.latest["released"].all()
    assert max(monitor.history.max_overlap) < 0.5 * d.min()


def test_a_validated_scene_with_a_distribution_and_a_supply_reads_back_equal():
    scene = logs_with('[logs.length_distribution]\nkind = "lognormal"\nmean = 5.0\nstd = 1.0\nmin = 3.0\nmax = 8.0\n'
                      + DIAMETERS)
    scene = Scene.from_text(scene.to_toml_text().replace("interval = 0.0", "interval = 0.0\nrate = [[0.0, 1.5]]"))
    again = Scene.from_text(scene.to_toml_text())
    assert again == scene and np.array_equal(log_lengths(again.logs), log_lengths(scene.logs))
    assert np.array_equal(log_diameters(again.logs), log_diameters(scene.logs))
    assert np.array_equal(release_times(again.logs), release_times(scene.logs))


def test_reused_places_let_a_supply_over_time_bring_more_logs_than_the_region_holds():
    many = SCENE.replace("count = 6", "count = 40").replace("start = 1.0", "start = 1.0\ninterval = 0.5")
    with pytest.raises(SceneError, match=r"^logs\.count = 40: the logs cover \d+% of the release region"):
        validate(Scene.from_text(many))  # 40 logs of 4-6 m, 200 m2 of logs, in a region of 12 m x 8 m
    scene = Scene.from_text(many.replace("interval = 0.5", "interval = 0.5\nplaces = \"reused\""))
    site = validate(scene)
    assert len(site.release.centroid) == 40
    together = Scene.from_text(many.replace("interval = 0.5", "places = \"reused\""))  # all at once: as distinct
    with pytest.raises(SceneError, match=r"^logs\.count = 40: the logs cover"):
        validate(together)
    sim = build_simulation(scene, site=site)
    sim.run(until=8.0)  # logs whose places overlap enter one after another, each once the last has gone
    monitor = sim.callbacks["logs"].func
    assert int(np.sum(~sim.coupling.waiting)) >= 8
    assert max(monitor.history.max_overlap) < 0.5 * scene.logs.diameter


@pytest.mark.parametrize("spread", [0.0, 30.0])
def test_the_release_headings_lie_within_their_spread_of_the_flow(spread):
    site = validate(scene_with(heading_spread_deg=spread))  # a straight channel along +x
    angles = np.degrees(site.release.angle)
    assert np.all(np.abs(angles) <= 0.5 * spread + 1e-9) and (spread == 0 or np.ptp(angles) > 0)
