"""Missions in the pure core: plans, the simulation by hand, energy, progress, the return."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.core.dataset import AlignedFlight
from uav_power_estimator.core.errors import InputError
from uav_power_estimator.core.geodesy import enu_from_geodetic, Geodetic, geodetic_from_enu
from uav_power_estimator.core.mission.calibrate import error_model, flight_kinematics
from uav_power_estimator.core.mission.energy import (
    fastest_leg_mps, mission_energy, optimal_mission_speed, Physics, segment_energies, verdict,
    Wind)
from uav_power_estimator.core.mission.monitor import MissionMonitor
from uav_power_estimator.core.mission.plan import (
    parse_qgc_plan, parse_waypoint_csv, parse_waypoint_yaml, path_mission, qgc_plan,
    read_mission)
from uav_power_estimator.core.mission.return_home import ReturnEstimator
from uav_power_estimator.core.mission.route import turn_points
from uav_power_estimator.core.mission.settings import MissionSettings
from uav_power_estimator.core.mission.simulate import (
    AIRBORNE_HEIGHT_M, hold, landing, simulate, take_off, trapezoid)
from uav_power_estimator.core.mission.touchdown import measured_energy_j, touchdown_span
from uav_power_estimator.core.mission.tracker import MissionTracker, remaining_path_m

ROOT = Path(__file__).resolve().parents[2]
SURVEY = ROOT / 'test' / 'data' / 'survey.plan'
HOME = Geodetic(47.3977419, 8.5455938, 488.0)


@pytest.fixture(scope='module')
def config():
    """Load the shipped Matrice 100 (fitted power model, default mission flying)."""
    return load_config(ROOT / 'config' / 'dji_matrice100.yaml')


def plan_text(items, **mission):
    """Return a QGroundControl plan around ``items``, as QGC writes one."""
    document = {'fileType': 'Plan', 'groundStation': 'QGroundControl', 'version': 1,
                'mission': dict({'version': 2, 'hoverSpeed': 5, 'firmwareType': 12,
                                 'vehicleType': 2, 'items': items,
                                 'plannedHomePosition': list(HOME)}, **mission)}
    return json.dumps(document)


def item(command, params, frame=3):
    """Return a simple item."""
    return {'type': 'SimpleItem', 'command': command, 'frame': frame, 'params': params,
            'autoContinue': True, 'doJumpId': 1}


# --- plans ---------------------------------------------------------------------------


def test_a_qgc_plan_with_a_survey_reads_as_qgc_flies_it():
    mission = read_mission(SURVEY)
    kinds = [s.kind for s in mission.steps]
    assert kinds == ['takeoff', 'fly', 'hold', 'fly', 'fly', 'fly', 'fly', 'fly', 'hold',
                     'home']
    assert mission.steps[0].up_m == 30.0
    first = mission.steps[1]
    # 0.0009 degrees of latitude north of home, relative altitude (frame 3).
    assert first.east_m == pytest.approx(0.0, abs=1e-6)
    assert first.north_m == pytest.approx(100.1, abs=0.1)
    assert mission.steps[2].hold_s == 5.0
    # hoverSpeed until the change of speed, then 8 m/s for the survey and after.
    assert mission.default_speed_mps == 6.0 and first.speed_mps == 0.0
    assert [s.speed_mps for s in mission.steps[3:8]] == [8.0] * 5
    # The survey's flattened transects, camera triggers passed over and listed.
    assert len([n for n in mission.notes if 'camera' in n]) == 3
    assert any(n.startswith('item 4.1: command 206') for n in mission.notes)
    # The loiter is AMSL (frame 0): 528 m less home's 488 m; then held for 10 s.
    assert mission.steps[7].up_m == pytest.approx(40.0)
    assert mission.steps[8].hold_s == 10.0


@pytest.mark.parametrize('text, message', [
    ('{"fileType": "Plan", ', 'not JSON'),
    (json.dumps({'fileType': 'KML', 'mission': {}}), "fileType is 'KML'"),
    (plan_text([]), 'no items'),
    (plan_text([item(22, [0, 0, 0, None, 0, 0, 30]),
                item(16, [0, 0, 0, None, None, None, 30])]), 'item 1: a waypoint without'),
    (plan_text([item(178, [1, 0, -1, 0, 0, 0, 0], frame=2)]), 'a speed must be'),
    (plan_text([item(178, [1, -3, -1, 0, 0, 0, 0], frame=2)]), 'a speed must be'),
    (plan_text([item(22, [0, 0, 0, None, 0, 0, 30])], hoverSpeed=0), 'hoverSpeed'),
    (plan_text([item(22, [0, 0, 0, None, 0, 0, 30]),
                item(17, [0, 0, 0, None, 47.4, 8.5, 30])]), 'item 1: command 17 is not'),
    (plan_text([item(16, [0, 0, 0, None, 47.4, 8.5, 30], frame=1)]), 'frame 1 is not'),
])
def test_bad_plans_are_one_line_naming_what_is_wrong(text, message):
    with pytest.raises(InputError, match=message) as caught:
        parse_qgc_plan(text, source='bad.plan')
    assert str(caught.value).startswith('bad.plan: ')
    assert '\n' not in str(caught.value)


def test_a_plan_that_does_not_land_returns_home():
    mission = parse_qgc_plan(plan_text([item(22, [0, 0, 0, None, 0, 0, 20]),
                                        item(16, [0, 0, 0, None, 47.398, 8.546, 20])]))
    assert mission.steps[-1].kind == 'home'
    assert any('does not land' in note for note in mission.notes)


def test_waypoint_files_csv_and_yaml_agree():
    csv_mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps,hold_s\n'
                                     '0,0,20,5,0\n100,0,20,5,3\n100,50,30,4,\n')
    yaml_mission = parse_waypoint_yaml(
        'waypoints:\n  - {east_m: 0, north_m: 0, up_m: 20, speed_mps: 5}\n'
        '  - {east_m: 100, north_m: 0, up_m: 20, speed_mps: 5, hold_s: 3}\n'
        '  - {east_m: 100, north_m: 50, up_m: 30, speed_mps: 4}\n')
    assert csv_mission.steps == yaml_mission.steps
    assert [s.kind for s in csv_mission.steps] == ['takeoff', 'fly', 'fly', 'hold', 'fly',
                                                   'land']


@pytest.mark.parametrize('text, message', [
    ('east_m,north_m,up_m\n0,0,20\n', 'no column speed_mps'),
    ('east_m,north_m,up_m,speed_mps\n0,0,20,0\n', 'speed_mps 0'),
    ('east_m,north_m,up_m,speed_mps\n0,0,20,abc\n', 'not a number'),
    ('east_m,north_m,up_m,speed_mps\n', 'no waypoints'),
])
def test_bad_waypoint_files(text, message):
    with pytest.raises(InputError, match=message):
        parse_waypoint_csv(text, source='w.csv')


def test_qgc_plan_writer_round_trips():
    points = [geodetic_from_enu(100.0, 50.0, 0.0, HOME), HOME]
    mission = parse_qgc_plan(json.dumps(qgc_plan(HOME, points, altitude_m=40.0,
                                                 speed_mps=7.0)))
    fly = [s for s in mission.steps if s.kind == 'fly']
    assert (fly[0].east_m, fly[0].north_m) == pytest.approx((100.0, 50.0), abs=1e-6)
    assert fly[0].speed_mps == 7.0 and mission.steps[-1].kind == 'land'


def test_geodesy_round_trip_and_scale():
    point = geodetic_from_enu(1234.5, -678.9, 12.0, HOME)
    east, north, up = enu_from_geodetic(point.latitude_deg, point.longitude_deg,
                                        point.altitude_m, HOME)
    assert (east, north, up) == pytest.approx((1234.5, -678.9, 12.0), abs=1e-6)
    # One degree of latitude at 47 deg is 111.2 km on WGS 84.
    assert enu_from_geodetic(48.0, 8.0, 0.0, Geodetic(47.0, 8.0))[1] == \
        pytest.approx(111_200.0, rel=2e-3)


def test_turn_points_keep_the_corners_of_a_track():
    x = np.concatenate([np.linspace(0, 100, 50), np.full(50, 100.0)])
    y = np.concatenate([np.zeros(50), np.linspace(0, 80, 50)])
    y = y + np.random.default_rng(1).normal(0.0, 1.0, y.size)
    kept = turn_points(x, y, tolerance_m=5.0)
    assert kept[0] == 0 and kept[-1] == 99 and len(kept) == 3
    assert abs(kept[1] - 49) <= 2


# --- the simulation by hand ----------------------------------------------------------


def test_a_straight_leg_takes_length_over_speed_plus_the_ramps():
    length, speed, accel = 200.0, 8.0, 2.0
    segment = trapezoid((0, 0, 10), (length, 0, 10), peak=speed, accel=accel)
    # Rest to rest: L / v + v / a (each ramp loses v / (2 a) against the cruise).
    assert segment.duration_s == pytest.approx(length / speed + speed / accel)
    assert segment.distance_at(segment.duration_s) == pytest.approx(length)
    assert segment.time_at(length / 2) == pytest.approx(segment.duration_s / 2)


def test_a_short_leg_peaks_lower():
    segment = trapezoid((0, 0, 0), (10, 0, 0), peak=8.0, accel=2.0)
    assert segment.peak == pytest.approx(math.sqrt(2.0 * 10.0))  # v^2 / a = L
    assert segment.duration_s == pytest.approx(2.0 * math.sqrt(10.0 / 2.0))
    assert segment.t_cruise == 0.0


def test_climbing_legs_keep_the_vertical_speed_within_its_limit():
    settings = MissionSettings(climb_speed_mps=2.0, speed_fraction=1.0)
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps\n0,0,10,10\n'
                                 '100,0,110,10\n')
    flight = simulate(mission, settings)
    climb = flight.segments[1]
    assert climb.peak * climb.direction[2] == pytest.approx(2.0)


def test_take_off_and_landing_by_hand():
    settings = MissionSettings(climb_speed_mps=3.0, descent_speed_mps=2.0,
                               land_speed_mps=1.0, land_slow_height_m=10.0,
                               vertical_acceleration_mps2=1.0)
    climb = take_off(30.5, settings=settings)
    v0 = math.sqrt(2.0 * 1.0 * AIRBORNE_HEIGHT_M)
    assert climb.length_m == pytest.approx(30.0) and climb.v0 == pytest.approx(v0)
    ramps = (3.0 - v0) + 3.0  # up from v0 and down to rest at 1 m/s^2
    cruise = (30.0 - (3.0 ** 2 - v0 ** 2) / 2.0 - 3.0 ** 2 / 2.0) / 3.0
    assert climb.duration_s == pytest.approx(ramps + cruise)
    fast, slow = landing((0, 0, 50.0), settings=settings)
    assert (fast.v1, slow.v0, slow.v1) == (1.0, 1.0, 1.0)
    assert slow.duration_s == pytest.approx((10.0 - AIRBORNE_HEIGHT_M) / 1.0)
    assert fast.duration_s == pytest.approx(2.0 + (40.0 - 2.0 - 1.5) / 2.0 + 1.0)


# --- energy --------------------------------------------------------------------------


def test_hold_and_cruise_energy_by_hand(config):
    physics = Physics.of(config)
    model = build_power_model(config)
    assert segment_energies([hold((0, 0, 10), 60.0)], physics)[0] == \
        pytest.approx(60.0 * model.hover_power_w)
    windy = Physics(physics.model, physics.mass_kg, physics.kinetic_gain, Wind(3.0, 4.0))
    assert segment_energies([hold((0, 0, 10), 60.0)], windy)[0] == \
        pytest.approx(60.0 * model.power(5.0, 0.0)[0])
    leg = trapezoid((0, 0, 10), (500, 0, 10), peak=8.0, accel=2.0)
    cruise = model.power(8.0, 0.0)[0] * leg.t_cruise
    ramps = segment_energies([leg], physics)[0] - cruise
    # The ramps take 8 s between hover and cruise power (kinetic energy in and out).
    assert model.hover_power_w * 8.0 * 0.95 < ramps < model.power(8.0, 0.0)[0] * 8.0 * 1.05


def test_wind_from_the_north_blows_south():
    wind = Wind.from_meteorological(5.0, 0.0)
    assert (wind.east_mps, wind.north_mps) == pytest.approx((0.0, -5.0))


def test_energy_error_model_and_verdict(config):
    mission = read_mission(SURVEY)
    energy = mission_energy(mission, config)
    # The plan's error model: the limited plans' when a leg is above the speed limit.
    mean, p95 = config.mission.error_model(fastest_leg_mps(energy.flight))
    assert (mean, p95) == ((config.mission.limited_error_mean, config.mission.limited_error_p95)
                           if fastest_leg_mps(energy.flight)
                           > config.mission.cruise_speed_limit_mps > 0.0
                           else (config.mission.energy_error_mean,
                                 config.mission.energy_error_p95))
    assert energy.expected_j == pytest.approx(energy.simulated_j * (1.0 + mean))
    assert energy.upper_j == pytest.approx(energy.simulated_j * (1.0 + p95))
    assert energy.leg_energy_j.sum() == pytest.approx(energy.simulated_j)
    v = verdict(energy, config, state_of_charge=0.5)
    full = config.battery.energy_wh * 3600.0
    assert v.usable_j == pytest.approx(full * (0.5 - config.battery.reserve_fraction))
    assert v.feasible == (energy.upper_j <= v.usable_j)
    model = error_model([100.0] * 20, [100.0 + i for i in range(20)])
    assert model['mean'] == pytest.approx(0.095) and model['p95'] == pytest.approx(0.19)


def test_the_optimal_speed_is_no_worse_than_any_other(config):
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps\n0,0,30,5\n'
                                 '800,0,30,5\n800,600,30,5\n0,0,30,5\n')
    speed, energy = optimal_mission_speed(mission, config)
    for other in (3.0, 6.0, 9.0, 12.0, speed - 0.5, speed + 0.5):
        if 0.5 <= other <= config.airframe.max_forward_speed_mps:
            assert energy <= mission_energy(mission, config,
                                            speed_mps=other).simulated_j + 1e-6


# --- in flight -----------------------------------------------------------------------


def test_progress_along_a_route_that_comes_back_home(config):
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps\n0,0,30,8\n200,0,30,8\n'
                                 '0,0,30,8\n')
    energy = mission_energy(mission, config)
    tracker = MissionTracker(energy, Physics.of(config))
    total = energy.simulated_j
    assert tracker.update((0, 0, 0.0), 0.0) == pytest.approx(total, rel=1e-3)
    # Climbing at home: not the end of the way back, though both pass over home.
    left_in_climb = tracker.update((0.5, 0.0, 15.0), 5.0)
    assert 0.5 * total < left_in_climb < total
    out = tracker.update((100.0, 0.0, 30.0), 25.0)
    tracker.update((200.0, 0.0, 30.0), 40.0)
    back = tracker.update((100.0, 0.0, 30.0), 60.0)
    assert back < out  # the same point, on the way back
    assert remaining_path_m(tracker) == pytest.approx(100.0 + 30.0 - AIRBORNE_HEIGHT_M,
                                                      abs=0.5)
    tracker.update((0.0, 0.0, 15.0), 100.0)  # landing
    left = tracker.update((0.0, 0.0, AIRBORNE_HEIGHT_M), 120.0)
    assert left == pytest.approx(0.0, abs=1.0)
    assert tracker.finished


def test_progress_never_runs_ahead_of_the_time_flown(config):
    mission = parse_waypoint_csv('east_m,north_m,up_m,speed_mps\n0,0,30,8\n300,0,30,8\n'
                                 '300,300,30,8\n0,0,30,8\n')
    energy = mission_energy(mission, config)
    tracker = MissionTracker(energy, Physics.of(config))
    tracker.update((0, 0, 0.0), 0.0)
    # A wobble in the climb onto the line of the last leg, 3 s after take-off: the last
    # leg is more than a minute of flight ahead.
    tracker.update((20.0, 20.0, 25.0), 3.0)
    assert tracker.segments[tracker.index].leg <= 1  # the take-off or the first leg


def test_the_return_estimate_matches_a_simulated_return(config):
    import dataclasses
    # The return flies no stop (mission.stop_time_s, docs/missions.md); the path does.
    config = dataclasses.replace(config, mission=dataclasses.replace(config.mission,
                                                                     stop_time_s=0.0))
    physics = Physics.of(config)
    estimator = ReturnEstimator(config, physics)
    position = (300.0, -400.0, 60.0)
    home = path_mission([(0.0, 0.0, 60.0)])
    simulated = mission_energy(home, config, start=position,
                               physics=physics)
    # The path flies home at the default speed; the estimator at its return speed.
    speed = estimator.speed_mps
    same = mission_energy(path_mission([(0.0, 0.0, 60.0)]),
                          config, start=position, physics=physics, speed_mps=speed)
    assert estimator.energy(position) == pytest.approx(same.simulated_j, rel=0.01)
    assert simulated.simulated_j > 0.0
    assert estimator.energy((0.0, 0.0, AIRBORNE_HEIGHT_M)) == pytest.approx(0.0, abs=1.0)


def test_a_vehicle_descending_over_home_lands_where_it_is(config):
    physics = Physics.of(config)
    estimator = ReturnEstimator(config, physics)
    settings = config.mission
    near = (3.0, -2.0, 50.0)  # within the return's braking distance of home
    # Hovering there, the return flies the last metres home, then lands from rest.
    flight, land = estimator.energy_parts(near)
    assert flight > 0.0
    nominal = float(segment_energies(landing(near, settings=settings), physics).sum())
    assert land == pytest.approx(nominal, rel=0.02)
    # Descending, it lands where it is, at its descent speed (faster than the fitted one).
    top = config.airframe.max_descent_speed_mps
    fast = settings.descent_speed_mps + 0.5 * (top - settings.descent_speed_mps)
    flight, land = estimator.energy_parts(near, vertical_mps=-fast)
    assert flight == 0.0
    at_speed = float(segment_energies(landing(near, settings=settings, descent_mps=fast),
                                      physics).sum())
    assert land == pytest.approx(at_speed, rel=0.02)
    assert land != pytest.approx(nominal, rel=0.02)
    # Slower than the fitted speed: the fitted one (it is still speeding up).
    slow = estimator.energy_parts(near, vertical_mps=-1.0)[1]
    assert slow == pytest.approx(nominal, rel=0.02)
    # Descending far from home (a descending leg), it still flies home first.
    far = estimator.energy_parts((300.0, 0.0, 50.0), vertical_mps=-fast)
    assert far[0] > 0.0 and far[1] == pytest.approx(nominal, rel=0.02)


def test_the_monitor_places_the_plan_by_the_first_fix(config):
    monitor = MissionMonitor(config)
    mission = read_mission(SURVEY)
    monitor.set_mission(mission)
    at_home = monitor.energies((0.0, 0.0, 0.0), 1.0, 0.0)
    # The local origin 100 m south of the plan's home: the plan lies 100 m north.
    monitor2 = MissionMonitor(config)
    monitor2.set_mission(mission)
    origin = geodetic_from_enu(0.0, -100.0, 0.0, HOME)
    monitor2.set_origin(origin, (0.0, 0.0, 0.0))
    shifted = monitor2.energies((0.0, 100.0, 0.0), 1.0, 0.0)
    assert shifted.remaining_j == pytest.approx(at_home.remaining_j, rel=1e-3)
    assert at_home.remaining_bound_j > at_home.remaining_j
    assert monitor.energies(None, 1.0).remaining_j != monitor.energies(None, 1.0).remaining_j


# --- estimation from flights -----------------------------------------------------------


def synthetic_flight(climb=3.0, descent=2.5, land=1.0, slow=20.0, drift=-3.0, top=60.0):
    """Return samples of a flight: ground, climb to ``top``, cruise, descent, ground."""
    t, z, v, h = [], [], [], []
    stamp, height = 0.0, 0.0
    dt = 0.1

    def add(duration, vertical, horizontal=0.0):
        nonlocal stamp, height
        for _ in range(int(round(duration / dt))):
            t.append(stamp)
            z.append(height)
            v.append(vertical)
            h.append(horizontal)
            stamp += dt
            height += vertical * dt
    slow = min(slow, top)
    add(10.0, 0.0)
    add(top / climb, climb)
    add(60.0, 0.0, 8.0)
    add((top - slow) / descent, -descent)
    add(slow / land, -land)
    add(10.0, 0.0)
    power = np.where(np.asarray(z) > 0.01, 500.0, 5.0)
    z = np.asarray(z) + np.linspace(0.0, drift, len(z))  # the altitude drifts
    n = len(t)
    return AlignedFlight(np.asarray(t), np.asarray(h), np.asarray(v), power, z,
                         np.full(n, 36.0))


def test_kinematics_from_a_flight_recover_its_speeds():
    stats = flight_kinematics(synthetic_flight(drift=0.0), commanded_speed_mps=8.0)
    assert stats.climb_mps == pytest.approx(3.0)
    assert stats.descent_mps == pytest.approx(2.5)
    # From the slowing at 20 m to the span's end at 0.5 m in its time (a sample's step).
    assert stats.land_mps == pytest.approx(1.0, abs=0.02)
    assert stats.slow_height_m == pytest.approx(20.0, abs=3.5)
    assert stats.speed_fraction == pytest.approx(1.0)


def test_the_span_ends_at_touchdown_despite_the_drift():
    flight = synthetic_flight(drift=-3.0)
    span = flight.select(touchdown_span(flight))
    # Ground at both ends left out; the whole descent in, though the altitude drifted 3 m.
    assert span.vertical_speed_mps[-1] < 0.0
    assert span.stamp_s[0] == pytest.approx(10.0, abs=0.5)
    assert measured_energy_j(flight) == pytest.approx(
        500.0 * (span.stamp_s[-1] - span.stamp_s[0]), rel=0.02)


def test_a_corridor_scan_reads_like_a_survey():
    document = json.loads(SURVEY.read_text())
    document['mission']['items'][4]['complexItemType'] = 'CorridorScan'
    document['mission']['items'][4]['version'] = 2  # a corridor scan's, not a survey's 5
    corridor = parse_qgc_plan(json.dumps(document))
    assert corridor.steps == read_mission(SURVEY).steps
    document['mission']['items'][4]['complexItemType'] = 'StructureScan'
    with pytest.raises(InputError, match='item 4: StructureScan version 2 is not one '
                                         'QGroundControl writes'):
        parse_qgc_plan(json.dumps(document))


@pytest.mark.parametrize('capacity_ah, warn_wh, level, words', [
    (4.5, 1000.0, 'WARN', 'return margin'),   # positive, below the warning
    (0.3, 1.0, 'ERROR', 'return now'),        # negative
    (4.5, 1.0, 'OK', 'estimating'),           # comfortable
])
def test_the_return_margin_in_the_diagnostics(capacity_ah, warn_wh, level, words):
    from uav_power_estimator.core.estimator import Estimator
    from uav_power_estimator.core.samples import BatterySample, PoseSample, VelocitySample
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml',
                         [f'diagnostics.return_margin_warn_wh={warn_wh}',
                          'diagnostics.residual_warn_fraction=10.0'])
    estimator = Estimator(config)
    for i in range(5):
        t = 100.0 + 0.1 * i
        estimator.add_velocity(VelocitySample(t, 0.0, 0.0, 0.0))
        estimator.add_pose(PoseSample(t, 50.0, 0.0, 30.0))
        update = estimator.add_battery(BatterySample(
            t + 0.01, 22.0, -21.0, capacity_ah=capacity_ah, percentage=0.8))
    assert math.isfinite(update.return_margin_j)
    assert (update.return_margin_j < 0.0) == (level == 'ERROR')
    status = estimator.status(100.5)
    assert status.level == level and words in status.message
    assert status.values['return_margin_wh'] == f'{update.return_margin_j / 3600.0:.2f}'


def test_a_mission_that_no_longer_fits_is_an_error_while_the_return_still_fits():
    """Near home the return is cheap, but a long route ahead needs more than is usable."""
    from uav_power_estimator.core.estimator import Estimator
    from uav_power_estimator.core.samples import BatterySample, PoseSample, VelocitySample
    config = load_config(ROOT / 'config' / 'dji_matrice100.yaml',
                         ['diagnostics.return_margin_warn_wh=0.0',
                          'diagnostics.residual_warn_fraction=10.0'])
    estimator = Estimator(config)
    estimator.set_mission(parse_waypoint_csv(
        'east_m,north_m,up_m,speed_mps\n0,0,30,8\n3000,0,30,8\n0,0,30,8\n'))
    for i in range(5):
        t = 100.0 + 0.1 * i
        estimator.add_velocity(VelocitySample(t, 0.0, 0.0, 0.0))
        estimator.add_pose(PoseSample(t, 0.0, 0.0, 30.0))
        update = estimator.add_battery(BatterySample(
            t + 0.01, 22.0, -21.0, capacity_ah=4.5, percentage=0.8))
    assert update.return_margin_j > 0.0  # home is below: the return fits
    status = estimator.status(100.5)
    assert status.level == 'ERROR', status.message
    assert 'the rest of the mission no longer fits' in status.message


def test_the_learned_scales_apply_to_the_legs_and_the_landings_apart(config):
    monitor = MissionMonitor(config)
    monitor.set_mission(read_mission(SURVEY))
    where = (30.0, 40.0, 50.0)
    settings = config.mission
    flight_j, landing_j = monitor._return.energy_parts(where)
    assert flight_j > 0.0 and landing_j > 0.0
    same = monitor.energies(where, 1.0, 0.0, model_scale=1.1)
    apart = MissionMonitor(config)
    apart.set_mission(read_mission(SURVEY))
    split = apart.energies(where, 1.0, 0.0, model_scale=1.1, landing_scale=0.9)
    factor = 1.0 + settings.return_error_mean
    assert same.return_j == pytest.approx((flight_j + landing_j) * 1.1 * factor)
    assert split.return_j == pytest.approx((flight_j * 1.1 + landing_j * 0.9) * factor)
    # The mission's final landing takes the landing's scale too, the rest the level one.
    assert split.remaining_j < same.remaining_j
    assert monitor.return_speed_mps > 0.0


def test_a_waypoint_csv_from_a_spreadsheet_reads_and_a_doubled_column_is_refused():
    text = ('\ufeffeast_m, north_m, up_m, speed_mps, hold_s\n'
            '0, 0, 10, 5, 0\n50, 0, 10, 5, 2\n')
    mission = parse_waypoint_csv(text)
    assert [s.kind for s in mission.steps] == ['takeoff', 'fly', 'fly', 'hold', 'land']
    assert mission.steps[2].east_m == 50.0 and mission.steps[3].hold_s == 2.0
    with pytest.raises(InputError, match='column up_m twice in the header'):
        parse_waypoint_csv('east_m,north_m,up_m,speed_mps,up_m\n0,0,10,5,20\n')
