"""Extremes matrix, refusals (issue 5): what cannot run must be refused up front (build.validate, before
anything is compiled) with one line naming the key, the value and what is allowed; and the extremes that
can run must be accepted. Nothing here compiles a kernel.
"""

import re

import pytest

from taichi_driftwood.config import SceneError
from taichi_driftwood.config.presets import PAPER_CONTACTS, stiffer_contacts
from taichi_driftwood.logs import DemParams, LogShape
from taichi_driftwood.logs.timestep import STACK_CONTACTS, stable_dt

from extreme_cases import checked_scene, uniform_channel


def _scene(logs=None, dem=None, width=4.0):
    """Uniform flow 1 m deep at 1 m/s in a straight 60 m channel, with the given [logs] and [dem]."""
    sections = {}
    if logs is not None:
        sections["logs"] = logs
    if dem is not None:
        sections["dem"] = dem
    raw, _ = uniform_channel("refusals", depth=1.0, slope=(1.0 * 0.03) ** 2, manning=0.03, width=width,
                             length=60.0, ds=3.0, nj=4, **sections)
    return raw


def _one_line(err) -> str:
    message = str(err.value)
    assert "\n" not in message
    return message


def _numbers(text):
    return [float(x) for x in re.findall(r"[-+]?\d*\.?\d+(?:[eE][-+]?\d+)?", text)]


# ---- wood density ------------------------------------------------------------------------------------

@pytest.mark.parametrize("density, dem", [(300.0, {"dt": 3.5e-4}), (1200.0, None)])
def test_wood_from_300_to_1200_kg_m3_is_accepted(density, dem):
    """Light wood makes light elements: with balanced's contacts its jam takes at most 3.7e-4 s
    (balanced's own 5e-4 s is refused, naming that bound)."""
    scene = checked_scene(_scene({"count": 1, "lengths": [2.0], "density": density,
                                    "release": {"s_start": 10.0, "s_end": 20.0}}, dem))
    assert scene.logs.density == density


@pytest.mark.parametrize("density", [0.0, 2500.0])
def test_wood_density_outside_its_range_is_refused(density):
    with pytest.raises(SceneError) as err:
        checked_scene(_scene({"count": 1, "lengths": [2.0], "density": density,
                                "release": {"s_start": 10.0, "s_end": 20.0}}))
    assert _one_line(err) == f"logs.density = {density!r}: out of range; allowed 0 < density <= 2000 [kg/m3]"


# ---- logs packed edge to edge at release -------------------------------------------------------------

def test_logs_packed_edge_to_edge_in_the_release_region_are_refused():
    """20 logs of 4 m x 0.2 m fill a 4 m x 4 m release region edge to edge (100 %); the release keeps
    a clear gap of one diameter and accepts at most 30 % (build/validate.py)."""
    with pytest.raises(SceneError) as err:
        checked_scene(_scene({"count": 20, "lengths": [4.0],
                                "release": {"s_start": 10.0, "s_end": 14.0}}))
    assert _one_line(err) == ("logs.count = 20: the logs cover 100% of the release region (16 m2); allowed at "
                              "most 30%: enlarge logs.release or release fewer logs")


# Four logs 6 m long and 1 m thick in a 4 m channel: 25 % of the 24 m x 4 m region, within the 30 % rule,
# yet they fit only end to end in one lane (centres within 0.5 m of the axis, 8 m apart along it) and the
# 24 m region holds three. Found by placing them (build/validate.py), before anything is compiled.
UNPLACEABLE = {"count": 4, "lengths": [6.0], "diameter": 1.0, "release": {"s_start": 10.0, "s_end": 34.0}}


def test_logs_that_cannot_be_placed_are_refused_up_front():
    with pytest.raises(SceneError) as err:
        checked_scene(_scene(UNPLACEABLE))
    message = _one_line(err)
    assert message.startswith("logs.release: could not place log 4 of 4 (6 m)"), message
    assert "s = [10.0, 34.0] m" in message


# ---- the DEM step against the stability bound of the contact law ----------------------------------------

SHAPE = LogShape(2.0, 0.2)
DT_CASES = {  # id: the whole [dem] contact law and step (no preset value left in play)
    "dt_0.01_paper_contacts": dict(PAPER_CONTACTS, dt=0.01),  # above the bed friction's 1.7e-3 s too
    "100x_stiffer_at_paper_dt": dict(PAPER_CONTACTS, k_n=5e7, k_s=1.5e7, dt=5e-4),  # bound 2.9e-4 s in a jam
    # balanced's contacts at 0.71 of the two-body bound, 1.29 of a jam's: on the bend, accumulation
    # ratio 0.78 against 0.88 (docs/performance.md, "Every knob"); refused by the scene check
    "stable_for_two_elements_not_in_a_jam": dict(stiffer_contacts(4.0), dt=7.5e-4),
}


def _bounds(dem):
    """(stable bound of the contact law in a jam's stack of logs, the smaller of it and the
    bed-friction bound) [s]."""
    p = DemParams(**{**dem, "dt": 1e-6})
    contact = stable_dt(p, [SHAPE], contacts=STACK_CONTACTS)
    return contact, min(contact, p.bed_slip_speed / (p.mu_bed * p.g))


@pytest.mark.parametrize("dem", list(DT_CASES.values()), ids=list(DT_CASES))
def test_dem_step_above_the_stable_bound_is_refused_up_front(dem):
    contact, overall = _bounds(dem)
    assert dem["dt"] > overall
    with pytest.raises(SceneError) as err:
        checked_scene(_scene({"count": 1, "lengths": [2.0], "release": {"s_start": 10.0, "s_end": 20.0}}, dem))
    message = _one_line(err)
    assert message.startswith(f"dem.dt = {dem['dt']!r}: ") and "stable" in message and "allowed" in message
    # the bound it names is the one that binds (within the 3 digits printed)
    assert any(abs(x / overall - 1.0) < 5e-3 for x in _numbers(message) if x > 0), (message, overall)


def test_ten_times_stiffer_contacts_with_the_matched_step_are_accepted():
    """k_n = 5e6, k_s = 1.5e6 N/m, dashpots x sqrt(10) (the paper's damping ratio), dt = 5e-4 / sqrt(10) s:
    omega dt as with the paper's constants."""
    dem = dict(stiffer_contacts(10.0), dt=5e-4 / 10 ** 0.5)
    scene = checked_scene(_scene({"count": 1, "lengths": [2.0], "release": {"s_start": 10.0, "s_end": 20.0}},
                                   dem))
    assert (scene.dem.k_n, scene.dem.k_s, scene.dem.dt) == (5e6, 1.5e6, dem["dt"])
    contact, overall = _bounds(dem)
    assert dem["dt"] < overall  # 1.6e-4 s against a bound of 3.7e-4 s in a jam (6.6e-4 s for two elements)
