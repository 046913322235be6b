"""Extremes matrix, refusals (issue 5): what cannot run must be refused up front (Scene.from_dict, before
anything is compiled) with one line naming the key, the value and what is allowed; and the extremes that
can run must be accepted. Nothing here compiles a kernel.
"""

import re

import pytest

from taichi_driftwood.build import build_simulation
from taichi_driftwood.config import Scene, SceneError
from taichi_driftwood.logs import DemParams, LogShape
from taichi_driftwood.logs.params import stable_dt

from extreme_cases import uniform_channel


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

@pytest.mark.parametrize("density", [300.0, 1200.0])
def test_wood_from_300_to_1200_kg_m3_is_accepted(density):
    scene = Scene.from_dict(_scene({"count": 1, "lengths": [2.0], "density": density,
                                    "release": {"s_start": 10.0, "s_end": 20.0}}))
    assert scene.logs.density == density


@pytest.mark.parametrize("density", [0.0, 2500.0])
def test_wood_density_outside_its_range_is_refused(density):
    with pytest.raises(SceneError) as err:
        Scene.from_dict(_scene({"count": 1, "lengths": [2.0], "density": density,
                                "release": {"s_start": 10.0, "s_end": 20.0}}))
    assert _one_line(err) == f"logs.density = {density!r}: out of range; allowed 0 < density <= 2000 [kg/m3]"


# ---- logs packed edge to edge at release -------------------------------------------------------------

def test_logs_packed_edge_to_edge_in_the_release_region_are_refused():
    """20 logs of 4 m x 0.2 m fill a 4 m x 4 m release region edge to edge (100 %); the release keeps
    a clear gap of one diameter and accepts at most 30 % (config/consistency.py)."""
    with pytest.raises(SceneError) as err:
        Scene.from_dict(_scene({"count": 20, "lengths": [4.0],
                                "release": {"s_start": 10.0, "s_end": 14.0}}))
    assert _one_line(err) == ("logs.count = 20: the logs cover 100% of the release region (16 m2); allowed at "
                              "most 30%: enlarge logs.release or release fewer logs")


# Four logs 6 m long and 1 m thick in a 4 m channel: 25 % of the 24 m x 4 m region, accepted by the 30 %
# rule, yet they fit only end to end in one lane (centres within 0.5 m of the axis, 8 m apart along
# it) and the 24 m region holds three.
UNPLACEABLE = {"count": 4, "lengths": [6.0], "diameter": 1.0, "release": {"s_start": 10.0, "s_end": 34.0}}

UNPLACEABLE_REASON = (
    "config/consistency.py _check_logs tests only the plan area (<= 30 % of the region); whether the seeded "
    "release can place the logs is found out only in build_simulation (release.random_cluster raises "
    "ReleaseError after 2000 tries per log, once the flow solver is built), not by Scene.from_dict / "
    "`check`")


@pytest.mark.xfail(reason=UNPLACEABLE_REASON, strict=True, raises=pytest.fail.Exception)  # DID NOT RAISE
def test_logs_that_cannot_be_placed_are_refused_up_front():
    with pytest.raises(SceneError) as err:
        Scene.from_dict(_scene(UNPLACEABLE))
    assert _one_line(err).startswith("logs.")


def test_logs_that_cannot_be_placed_are_refused_with_one_line_when_built():
    with pytest.raises(ValueError) as err:
        build_simulation(Scene.from_dict(_scene(UNPLACEABLE)))
    message = _one_line(err)
    assert message.startswith("logs.release") and "could not place log 4 of 4 (6.0 m)" in message
    assert "s = [10.0, 34.0] m" in message


# ---- the DEM step against the stability bound of the contact law ----------------------------------------

SHAPE = LogShape(2.0, 0.2)
BED_FRICTION_REASON = (
    "build_logs.dem_params -> logs/params.py DemParams.__post_init__: any dem.dt above "
    "bed_slip_speed / (mu_bed g) = 1.7e-3 s is refused first as 'DemParams.bed_slip_speed = 0.01 m/s must "
    "be >= mu_bed g dt = 0.0589 m/s for a stable bed friction', naming an internal constant that no scene "
    "key sets, neither dem.dt nor its allowed range (and only in build_simulation)")
DT_CASES = [  # ([dem] section, marks): a step above what the contact law and the bed friction allow
    pytest.param({"dt": 0.01}, id="dt_0.01_paper_contacts"),
    pytest.param({"k_n": 5e7, "k_s": 1.5e7}, id="100x_stiffer_at_paper_dt"),  # bound 4.3e-4 s < 5e-4 s
]


def _bounds(dem):
    """(dt, stable bound of the contact law, the smaller of it and the bed-friction bound) [s]."""
    p = DemParams(**{**dem, "dt": 1e-6})
    contact = stable_dt(p, [SHAPE])
    return dem.get("dt", DemParams().dt), contact, min(contact, p.bed_slip_speed / (p.mu_bed * p.g))


def _names_a_bound(message, dem):
    _, contact, overall = _bounds(dem)
    return any(abs(x / b - 1.0) < 0.05 for x in _numbers(message) if x > 0 for b in (contact, overall))


@pytest.mark.parametrize("dem", [
    pytest.param(DT_CASES[0].values[0], id=DT_CASES[0].id,
                 marks=pytest.mark.xfail(reason=BED_FRICTION_REASON, strict=True, raises=AssertionError)),
    DT_CASES[1]])
def test_dem_step_above_the_stable_bound_is_refused_when_built(dem):
    """Refused at the latest by build_simulation, in one line naming the step and the bound."""
    dt, contact, overall = _bounds(dem)
    assert dt > overall
    with pytest.raises(ValueError) as err:
        build_simulation(Scene.from_dict(_scene({"count": 1, "lengths": [2.0],
                                                 "release": {"s_start": 10.0, "s_end": 20.0}}, dem)))
    message = _one_line(err)
    assert f"{dt:g}" in message and "stable" in message
    assert _names_a_bound(message, dem), message


DT_REASON = (
    "no scene check compares dem.dt with the stable bound (logs/params.stable_dt, and the bed-friction "
    "limit of DemParams): Scene.from_dict accepts any 0 < dem.dt <= 0.1; the refusal comes only during "
    "build_simulation, after the flow solver is built, from LogSystem.__init__ ('dt = 0.0005 s exceeds "
    "the stable bound 0.000434 s ...') or DemParams (see the dt = 0.01 case), neither naming dem.dt")


@pytest.mark.xfail(reason=DT_REASON, strict=True, raises=pytest.fail.Exception)  # DID NOT RAISE
@pytest.mark.parametrize("dem", DT_CASES)
def test_dem_step_above_the_stable_bound_is_refused_up_front(dem):
    dt, _, _ = _bounds(dem)
    with pytest.raises(SceneError) as err:
        Scene.from_dict(_scene({"count": 1, "lengths": [2.0], "release": {"s_start": 10.0, "s_end": 20.0}}, dem))
    message = _one_line(err)
    assert message.startswith(f"dem.dt = {dt!r}") and "stable" in message
    assert _names_a_bound(message, dem), message


def test_ten_times_stiffer_contacts_with_the_matched_step_are_accepted():
    """k_n = 5e6, k_s = 1.5e6 N/m with dt = 5e-4 / sqrt(10) s: omega dt as with the paper's constants."""
    dem = {"k_n": 5e6, "k_s": 1.5e6, "dt": 5e-4 / 10 ** 0.5}
    scene = Scene.from_dict(_scene({"count": 1, "lengths": [2.0], "release": {"s_start": 10.0, "s_end": 20.0}},
                                   dem))
    assert (scene.dem.k_n, scene.dem.k_s, scene.dem.dt) == (5e6, 1.5e6, dem["dt"])
    _, contact, overall = _bounds(dem)
    assert dem["dt"] < overall  # 1.6e-4 s against a bound of 1.1e-3 s
