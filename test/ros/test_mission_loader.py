"""The node's mission loader without DDS: paths refused at once, tables built apart."""

import time

import pytest
from rclpy.serialization import serialize_message
from support.ros_harness import path

from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.estimator import Estimator
from uav_power_estimator.core.mission.plan import MAX_FOLLOWED_STEPS
from uav_power_estimator.core.samples import PoseSample
from uav_power_estimator.ros.mission_loader import check_plan_parameter, MissionLoader


@pytest.fixture()
def loader(repo_root):
    estimator = Estimator(load_config(repo_root / 'config' / 'dji_matrice100.yaml'))
    estimator.add_pose(PoseSample(1.0, 0.0, 0.0, 30.0, 1.0))
    lines = []
    return MissionLoader(estimator, info=lines.append, error=lines.append), lines


def _tend_until_ready(missions, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end and missions.state == 'loading':
        missions.tend()
        time.sleep(0.01)
    return missions.state


def test_a_path_is_refused_from_its_count_or_its_values_and_the_old_mission_stays(loader):
    missions, lines = loader
    estimator = missions.estimator
    missions.take_path(serialize_message(path(1.0, [(0.0, 0.0, 30.0), (100.0, 0.0, 30.0)])))
    assert missions.state == 'loading'  # nothing is built in the callback
    assert _tend_until_ready(missions) == 'ready'
    # The stop before the leg (mission.stop_time_s), the leg, the landing's two parts.
    assert estimator.mission_progress.endswith('/4'), estimator.mission_progress
    too_long = path(1.0, [(0.0, 0.0, 30.0)])
    too_long.poses = too_long.poses * MAX_FOLLOWED_STEPS
    missions.take_path(serialize_message(too_long))
    missions.take_path(serialize_message(path(1.0, [(1e150, 0.0, 30.0)])))
    missions.take_path(serialize_message(path(1.0, [(float('nan'), 0.0, 30.0)])))
    missions.take_path(b'\x00\x01\x00\x00\x01')
    assert estimator.rejected_counts() == {
        'mission_path.too_long': 1, 'mission_path.out_of_range': 1,
        'mission_path.non_finite': 1, 'mission_path.undecodable': 1}
    assert missions.state == 'ready' and estimator.mission_progress.endswith('/4')
    values = missions.diagnostic_values()
    assert values['mission_refused'] == 'mission/path: undecodable', values
    assert any(f'{MAX_FOLLOWED_STEPS} poses, more than' in line for line in lines), lines
    assert any('10000 km' in line or '1e+07 m from home' in line for line in lines), lines
    # The next good mission clears the refusal.
    missions.take_path(serialize_message(path(2.0, [(0.0, 50.0, 30.0)])))
    assert _tend_until_ready(missions) == 'ready'
    assert 'mission_refused' not in missions.diagnostic_values()
    missions.shutdown()


def test_a_job_replaced_before_it_finished_is_dropped(loader):
    missions, _lines = loader
    estimator = missions.estimator
    first = path(1.0, [(float(i), 0.0, 30.0) for i in range(0, 3000, 3)])
    missions.take_path(serialize_message(first))
    missions.tend()  # the first job goes to the worker
    missions.take_path(serialize_message(path(1.0, [(0.0, 0.0, 30.0), (5.0, 0.0, 30.0)])))
    assert _tend_until_ready(missions) == 'ready'
    assert estimator.mission_progress.endswith('/4'), estimator.mission_progress  # as above
    missions.shutdown()


def test_a_plan_parameter_is_checked_without_reading_a_large_file(repo_root, tmp_path):
    from uav_power_estimator.core.errors import InputError
    with pytest.raises(InputError, match='not a regular file'):
        check_plan_parameter(str(tmp_path))
    bad = tmp_path / 'bad.plan'
    bad.write_text('{"fileType": "Plan"')
    with pytest.raises(InputError, match='bad.plan'):
        check_plan_parameter(str(bad))
    huge = tmp_path / 'huge.plan'
    huge.write_bytes(b' ' * (5 * 1024 * 1024))
    with pytest.raises(InputError, match='more than a plan can be'):
        check_plan_parameter(str(huge))
    large = tmp_path / 'large.plan'
    large.write_bytes(b'{' + b' ' * (2 * 1024 * 1024))  # read on the worker, not here
    check_plan_parameter(str(large))
    check_plan_parameter(str(repo_root / 'data' / 'sample' / 'flight_020.plan'))
