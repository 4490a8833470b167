"""fit and fleet read the bags' topics they are told to; a flight log has none to name."""

from pathlib import Path
import subprocess

from uav_power_estimator.core.config import build_power_model, load_config
from uav_power_estimator.sources.bags.synthetic import standard_segments, synthetic_messages
from uav_power_estimator.sources.bags.writer import open_bag_writer

REPO = Path(__file__).resolve().parents[2]
TABLE1 = REPO / 'config' / 'paper_table1.yaml'
#: The shipped PX4 ULog (MIT, data/logs/README.md).
ULOG = REPO / 'data' / 'logs' / 'px4_6s_quad_esc_status.ulg'
OVERRIDE = 'model.vertical_variant=continuous'


def _run(cmd, *args):
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True, timeout=600)


def test_the_fleet_reads_the_topics_it_is_told_to(uav_power_cmd, tmp_path):
    """Bags with a second, non-mavros velocity need --velocity-topic, then fit as without."""
    model = build_power_model(load_config(TABLE1, [OVERRIDE]))
    plain, doubled = tmp_path / 'plain', tmp_path / 'doubled'
    plain.mkdir()
    doubled.mkdir()
    for i in range(3):
        with open_bag_writer(plain / f'f{i}', storage='mcap') as one, \
                open_bag_writer(doubled / f'f{i}', storage='mcap') as two:
            for topic, msgtype, log_ns, message in synthetic_messages(
                    model, standard_segments(), noise_w=3.0, seed=i):
                one.write(topic, msgtype, log_ns, message)
                two.write(topic, msgtype, log_ns, message)
                if msgtype == 'geometry_msgs/msg/TwistStamped':
                    two.write('/ap/twist/filtered', msgtype, log_ns + 1, message)
    common = ['--params', TABLE1, '--param', OVERRIDE, '--write', 'generic',
              '--min-height', 3, '--choose', 'lead', '--choose-flights', 2]
    refused = _run(uav_power_cmd, 'fleet', doubled, *common, '--out', tmp_path / 'refused')
    assert refused.returncode == 2, refused.stderr
    assert 'several geometry_msgs/msg/TwistStamped' in refused.stderr
    assert '--velocity-topic' in refused.stderr
    # A flight log among the bags has no topics to name: the options leave it be.
    told = _run(uav_power_cmd, 'fleet', doubled, ULOG, *common, '--out', tmp_path / 'told',
                '--velocity-topic', '/mavros/local_position/velocity_local', '--pages')
    alone = _run(uav_power_cmd, 'fleet', plain, ULOG, *common, '--out', tmp_path / 'alone')
    assert told.returncode == 0 and alone.returncode == 0, told.stderr + alone.stderr
    assert 'fleet: 4 flights, 4 read, 0 failed' in told.stdout, told.stdout
    assert 'no page' not in told.stderr, told.stderr
    assert len(list((tmp_path / 'told' / 'flights').glob('*.html'))) == 4
    assert (tmp_path / 'told' / 'fitted.yaml').read_text() == \
        (tmp_path / 'alone' / 'fitted.yaml').read_text()


def test_fit_names_the_bags_topics_and_refuses_them_for_logs_alone(uav_power_cmd, tmp_path):
    model = build_power_model(load_config(TABLE1, [OVERRIDE]))
    bag = tmp_path / 'doubled'
    with open_bag_writer(bag, storage='mcap') as two:
        for topic, msgtype, log_ns, message in synthetic_messages(
                model, standard_segments(), noise_w=3.0, seed=1):
            two.write(topic, msgtype, log_ns, message)
            if msgtype == 'geometry_msgs/msg/TwistStamped':
                two.write('/ap/twist/filtered', msgtype, log_ns + 1, message)
    common = ['--params', TABLE1, '--param', OVERRIDE, '--write', 'generic', '--min-height', 3,
              '--choose', 'none', '--velocity-topic', '/ap/twist/filtered']
    mixed = _run(uav_power_cmd, 'fit', bag, ULOG, *common, '--out', tmp_path / 'mixed.yaml')
    assert mixed.returncode == 0, mixed.stderr
    alone = _run(uav_power_cmd, 'fit', ULOG, *common, '--out', tmp_path / 'alone.yaml')
    assert alone.returncode == 2 and 'a flight log has no topics to choose' in alone.stderr, \
        alone.stderr
    assert len(alone.stderr.strip().splitlines()) == 1
    assert not (tmp_path / 'alone.yaml').exists()
