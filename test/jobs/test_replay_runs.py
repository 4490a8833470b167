"""
Replay computes its velocity samples in runs; its CSV is byte for byte the one-at-a-time one.

On a real flight of the shipped sample (an mcap bag), on a rosbag2 sqlite3 bag and on the
shipped PX4 ULog: the CSV that replay writes (velocity samples held back, decoded and
computed at once, :mod:`uav_power_estimator.core.velocity_run`) equals the CSV written when
every velocity sample goes through ``Estimator.add_velocity`` on its own, as in the node.
"""

import pytest

from support.sample_flights import cruise_flights
from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.core.mission.plan import read_mission
from uav_power_estimator.core.velocity_run import RunFeeder
from uav_power_estimator.jobs import replay
from uav_power_estimator.sources.bags import reader
from uav_power_estimator.sources.bags.synthetic import standard_segments, write_flight
from uav_power_estimator.sources.bags.writer import battery_state, open_bag_writer, twist_stamped


class _OneAtATime:
    """A RunFeeder that feeds each sample at once: the node's path."""

    def __init__(self, estimator, handlers):
        self.handlers = dict(handlers, velocity=estimator.add_velocity)

    def feed(self, kind, sample):
        handler = self.handlers.get(kind)
        if handler is not None:
            handler(sample)

    def finish(self):
        pass


def _one_at_a_time(bag_reader, topics, path, handlers, *, estimator, stats=None,
                   progress=None):
    reader.feed_samples(bag_reader, topics, path,
                        dict(handlers, velocity=estimator.add_velocity), stats=stats,
                        progress=progress)


def _both(monkeypatch, path, config, tmp_path, mission=None):
    feeders = []

    def recording(*args, **kwargs):
        feeders.append(RunFeeder(*args, **kwargs))
        return feeders[-1]
    with monkeypatch.context() as patch:
        patch.setattr(replay, 'RunFeeder', recording)
        patch.setattr(reader, 'RunFeeder', recording)
        runs = replay.replay_bag(path, config, tmp_path / 'runs.csv', mission=mission)
    assert any(any(feeder.computed_at_once) for feeder in feeders), \
        'no run was computed at once'
    with monkeypatch.context() as patch:
        patch.setattr(replay, 'feed_in_runs', _one_at_a_time)
        patch.setattr(replay, 'RunFeeder', _OneAtATime)
        one = replay.replay_bag(path, config, tmp_path / 'one.csv', mission=mission)
    assert runs == one
    return (tmp_path / 'runs.csv').read_bytes(), (tmp_path / 'one.csv').read_bytes()


def test_a_real_flight_replays_byte_for_byte_in_runs(repo_root, tmp_path, monkeypatch):
    _number, bag, config = next(iter(cruise_flights(repo_root)))
    runs, one = _both(monkeypatch, bag, config, tmp_path)
    assert runs.count(b'\n') > 500
    assert runs == one


def test_a_real_flight_with_its_plan_replays_byte_for_byte_in_runs(
        repo_root, tmp_path, monkeypatch):
    # The pose and the fix are held in the runs at their places, for the mission's energies.
    number, bag, config = next(iter(cruise_flights(repo_root)))
    mission = read_mission(repo_root / 'data' / 'sample' / f'flight_{number:03d}.plan')
    runs, one = _both(monkeypatch, bag, config, tmp_path, mission)
    header = runs.split(b'\n', 1)[0].decode()
    assert 'mission_energy_remaining_wh' in header
    assert runs == one


def test_a_sqlite3_bag_replays_byte_for_byte_in_runs(repo_root, tmp_path, monkeypatch):
    config = load_config(repo_root / 'config' / 'dji_matrice100.yaml')
    write_flight(tmp_path / 'bag', build_power_model(config), standard_segments() * 2,
                 storage='sqlite3', pose=False)
    runs, one = _both(monkeypatch, tmp_path / 'bag', config, tmp_path)
    assert runs.count(b'\n') > 500
    assert runs == one


@pytest.mark.parametrize('learning', ['true', 'false'])
def test_a_real_ulog_replays_byte_for_byte_in_runs(repo_root, tmp_path, monkeypatch, learning):
    config = load_config(repo_root / 'config' / 'dji_matrice100.yaml',
                         [f'learning.enabled={learning}'])
    log = repo_root / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'
    runs, one = _both(monkeypatch, log, config, tmp_path)
    assert runs.count(b'\n') > 20
    assert runs == one


def test_the_runs_tell_their_progress_for_every_message(repo_root, tmp_path):
    config = load_config(repo_root / 'config' / 'dji_matrice100.yaml')
    write_flight(tmp_path / 'bag', build_power_model(config), standard_segments(),
                 storage='sqlite3', pose=False)
    told, rows = [], []
    estimator = replay._estimator(config)
    with reader.open_bag(tmp_path / 'bag') as bag:
        topics = reader.find_topics(bag, tmp_path / 'bag')
        expected = sum(c.msgcount for c in topics.connections())
        reader.feed_in_runs(bag, topics, tmp_path / 'bag',
                            {'battery': lambda s: rows.append(estimator.add_battery(s))},
                            estimator=estimator, progress=told.append)
    assert sum(told) == expected > reader.PROGRESS_EVERY
    assert len(told) == expected // reader.PROGRESS_EVERY + 1
    assert len(rows) > 100 and estimator.accepted_counts()['velocity'] > 500


def test_messages_off_the_common_layout_and_undecodable_ones_replay_the_same(
        repo_root, tmp_path, monkeypatch):
    # Among 600 velocity messages: a truncated one (undecodable), and two of another
    # frame_id (another length: decoded one by one), beside 120 battery messages.
    twist, battery = 'geometry_msgs/msg/TwistStamped', 'sensor_msgs/msg/BatteryState'
    serialize = reader.jazzy_typestore().serialize_cdr
    path = tmp_path / 'odd'
    with open_bag_writer(path, storage='sqlite3') as bag:
        for i in range(600):
            stamp = 100.0 + 0.02 * i
            frame = 'a much longer frame id' if i in (100, 333) else 'map'
            data = bytes(serialize(twist_stamped(stamp, 5.0 + 0.01 * i, 1.0, 0.1 * (i % 7),
                                                 frame_id=frame), twist))
            if i == 250:
                data = data[:20]
            bag.write_raw('/velocity', twist, int(stamp * 1e9), data)
            if i % 5 == 4:
                bag.write_raw('/battery', battery, int((stamp + 0.005) * 1e9), bytes(
                    serialize(battery_state(stamp + 0.005, 24.0 - 0.001 * i, -20.0), battery)))
    config = load_config(repo_root / 'config' / 'dji_matrice100.yaml')
    runs, one = _both(monkeypatch, path, config, tmp_path)
    assert runs == one and runs.count(b'\n') == 121
    summary = replay.replay_bag(path, config, tmp_path / 'again.csv')
    assert summary.undecodable == 1
    assert summary.messages == {'velocity': 599, 'battery': 120}
