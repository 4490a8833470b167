"""The power_estimator node in-process: real rclpy over DDS (shared memory only)."""

import math

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters, SetParametersAtomically
from rclpy.parameter import Parameter
from support.ros_harness import battery, Harness, path, pose, status_values, twist, wind

from uav_power_estimator.core.config import build_power_model, load_config, read_parameter_file
from uav_power_estimator.core.gong import hover_power, total_power
from uav_power_estimator.ros.node import PowerEstimatorNode

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

#: How long a test waits for a condition (discovery, an answer); ends when it holds.
DEADLINE_S = 30.0


@pytest.fixture()
def table1_values(repo_root):
    return read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')


@pytest.fixture()
def start(table1_values):
    created = []

    def build(**overrides):
        values = dict(table1_values)
        values.update({'diagnostics.rate_hz': 20.0, 'estimator.stale_timeout_s': 1.0})
        values.update({k.replace('__', '.'): v for k, v in overrides.items()})
        node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                       for k, v in values.items()])
        tester = Harness(extra_nodes=[node])
        created.append((node, tester))
        assert tester.wait_for_matching(), 'DDS discovery did not match the topics'
        return node, tester

    yield build
    for node, tester in created:
        tester.destroy()
        node.destroy_node()


def _send(tester, key, make, count=1, timeout=DEADLINE_S):
    """Publish (re-stamped) until ``key`` has received ``count`` more values."""
    target = len(tester.received[key]) + count
    t = [0.0]

    def publish_and_check():
        make_msg = make(t[0])
        for msg in make_msg if isinstance(make_msg, list) else [make_msg]:
            getattr(tester, 'velocity' if hasattr(msg, 'twist') else 'battery').publish(msg)
        t[0] += 0.001
        tester.spin_for(0.05)
        return len(tester.received[key]) >= target
    assert tester.spin_until(publish_and_check, timeout), f'no {key} received'
    return tester.received[key][-1]


def _now(node):
    return node.get_clock().now().nanoseconds * 1e-9


def test_predicted_power_equals_core_model(start, repo_root):
    node, tester = start()
    config = load_config(repo_root / 'config' / 'paper_table1.yaml')
    t0 = _now(node)
    predicted = _send(tester, 'power/predicted', lambda dt: twist(t0 + dt, 3.0, 4.0, 1.0))
    expected = float(total_power(config.airframe, 5.0, 1.0, variant='paper'))
    assert predicted == pytest.approx(expected, rel=1e-12)
    predicted = _send(tester, 'power/predicted', lambda dt: twist(t0 + 1 + dt, 0, 0, 0))
    assert predicted == pytest.approx(hover_power(config.airframe), rel=1e-12)


def test_measured_power_and_time_remaining_by_hand(start):
    node, tester = start(battery__reserve_fraction=0.2, battery__nominal_voltage_v=22.2)
    t0 = _now(node)
    _send(tester, 'power/predicted', lambda dt: twist(t0 + dt, 0.0, 0.0, 0.0))
    hover = node.estimator.model.hover_power_w
    measured = _send(tester, 'power/measured',
                     lambda dt: battery(t0 + 0.05 + dt, 22.0, -hover / 22.0,
                                        percentage=0.75, design_capacity=4.5))
    # BatteryState holds float32: the node multiplies the values it received.
    assert measured == pytest.approx(22.0 * float(np.float32(hover / 22.0)), rel=1e-12)
    time_left = tester.received['endurance/time_remaining'][-1]
    usable = (0.75 - 0.2) * 4.5 * 22.2 * 3600.0
    assert time_left == pytest.approx(usable / hover, rel=1e-6)
    assert tester.received['endurance/range_remaining'][-1] == pytest.approx(0.0)

    # Positive current (many drivers): auto sign takes the magnitude.
    measured = _send(tester, 'power/measured',
                     lambda dt: battery(t0 + 1 + dt, 20.0, 12.5, charge=2.0, capacity=4.5))
    assert measured == pytest.approx(250.0)
    time_left = tester.received['endurance/time_remaining'][-1]
    usable = 2.0 * 20.0 * 3600.0 - 0.2 * 4.5 * 22.2 * 3600.0
    ratio = node.estimator.power_estimate_w() / hover
    assert time_left == pytest.approx(usable / (hover * ratio), rel=1e-6)


def test_mavros_unknown_current_is_unmeasured(start):
    node, tester = start(battery__energy_wh=100.0)
    t0 = _now(node)
    _send(tester, 'power/predicted', lambda dt: twist(t0 + dt, 0.0, 0.0, 0.0))
    measured = _send(tester, 'power/measured',
                     lambda dt: battery(t0 + 0.05 + dt, 22.0, 0.01, percentage=-0.01))
    assert math.isnan(measured)


def _wait_level(tester, level, timeout=DEADLINE_S):
    tester.clear()
    ok = tester.spin_until(lambda: tester.latest_status() is not None
                           and tester.latest_status().level == level, timeout)
    status = tester.latest_status()
    assert ok, f'level {level!r} not reached; last: {status.level if status else None!r} ' \
               f'{status.message if status else ""}'
    return status


def test_diagnostics_levels(start):
    node, tester = start(battery__energy_wh=100.0,
                         diagnostics__time_remaining_warn_s=600.0)
    status = _wait_level(tester, DiagnosticStatus.STALE)
    assert 'no velocity received' in status.message

    def feed(percentage):
        def make(dt):
            t = _now(node)
            return [twist(t, 0.0, 0.0, 0.0),
                    battery(t + 0.001, 22.0, -hover / 22.0, percentage=percentage)]
        return make
    hover = node.estimator.model.hover_power_w
    _send(tester, 'power/measured', feed(0.9))
    status = _wait_level(tester, DiagnosticStatus.OK)
    values = status_values(status)
    for key in ('predicted_power_w', 'measured_power_w', 'residual_w',
                'ratio_measured_over_predicted', 'state_of_energy', 'time_remaining_s',
                'range_remaining_m', 'hover_endurance_s', 'best_endurance_speed_mps',
                'best_endurance_s', 'best_range_speed_mps', 'best_range_m',
                'rejected.velocity', 'rejected.battery'):
        assert key in values
    assert float(values['measured_power_w']) == pytest.approx(hover, rel=1e-3)

    _send(tester, 'power/measured', feed(0.25))  # about 450 s left < 600 s
    status = _wait_level(tester, DiagnosticStatus.WARN)
    assert 'flight time left' in status.message

    tester.velocity.publish(twist(_now(node), float('nan'), 0.0, 0.0))
    status = _wait_level(tester, DiagnosticStatus.ERROR)
    assert status_values(status)['rejected.velocity.non_finite'] == '1'

    status = _wait_level(tester, DiagnosticStatus.STALE)  # nothing for 1 s
    assert 'stale' in status.message


def _set_parameters(tester, node, *, atomically=False, **values):
    service = SetParametersAtomically if atomically else SetParameters
    suffix = 'set_parameters_atomically' if atomically else 'set_parameters'
    client = tester.node.create_client(service, f'{node.get_fully_qualified_name()}/{suffix}')
    assert client.wait_for_service(timeout_sec=DEADLINE_S)
    request = service.Request()
    for name, value in values.items():
        kind = (ParameterType.PARAMETER_INTEGER if isinstance(value, int)
                else ParameterType.PARAMETER_DOUBLE)
        pv = ParameterValue(type=kind)
        if kind == ParameterType.PARAMETER_INTEGER:
            pv.integer_value = value
        else:
            pv.double_value = value
        request.parameters.append(ParameterMsg(name=name.replace('__', '.'), value=pv))
    future = client.call_async(request)
    assert tester.spin_until(future.done, DEADLINE_S)
    tester.node.destroy_client(client)
    result = future.result()
    return [result.result] if atomically else result.results


def test_runtime_parameter_update(start, repo_root):
    node, tester = start()
    t0 = _now(node)
    before = _send(tester, 'power/predicted', lambda dt: twist(t0 + dt, 5.0, 0.0, 0.0))
    results = _set_parameters(tester, node, airframe__payload_kg=0.5)
    assert results[0].successful, results[0].reason
    after = _send(tester, 'power/predicted', lambda dt: twist(t0 + 1 + dt, 5.0, 0.0, 0.0))
    heavier = load_config(repo_root / 'config' / 'paper_table1.yaml',
                          ['airframe.payload_kg=0.5'])
    assert after == pytest.approx(float(total_power(heavier.airframe, 5.0, 0.0,
                                                    variant='paper')), rel=1e-12)
    assert after > before

    # Invalid as a whole: zero rotors, or a negative area next to a valid change.
    results = _set_parameters(tester, node, airframe__rotors=0)
    assert not results[0].successful
    results = _set_parameters(tester, node, atomically=True, airframe__payload_kg=1.0,
                              airframe__rotor_disc_area_m2=-0.1)
    assert not results[0].successful
    assert 'airframe.rotor_disc_area_m2' in ' '.join(r.reason for r in results)
    assert node.get_parameter('airframe.payload_kg').value == 0.5
    assert node.get_parameter('airframe.rotors').value == 4
    unchanged = _send(tester, 'power/predicted', lambda dt: twist(t0 + 2 + dt, 5.0, 0.0, 0.0))
    assert unchanged == pytest.approx(after, rel=1e-12)


def test_flood_of_malformed_messages(start, repo_root):
    node, tester = start()
    t0 = _now(node)
    _send(tester, 'power/predicted', lambda dt: twist(t0 + dt, 1.0, 0.0, 0.0))
    bad = [twist(t0 + 1, float('nan'), 0.0, 0.0), twist(t0 + 1, float('inf'), 0.0, 0.0),
           twist(0.0, 1.0, 0.0, 0.0), twist(t0 + 1, 1e6, 0.0, 0.0),
           twist(t0 - 5, 1.0, 0.0, 0.0)]
    bad_battery = [battery(t0 + 1, -22.0, -10.0), battery(t0 + 1, float('nan'), -10.0),
                   battery(t0 + 1, 22.0, float('inf')), battery(0.0, 22.0, -10.0)]
    for i in range(10_000):
        tester.velocity.publish(bad[i % len(bad)])
        tester.battery.publish(bad_battery[i % len(bad_battery)])
        tester.executor.spin_once(timeout_sec=0.0)
        tester.executor.spin_once(timeout_sec=0.0)
    tester.spin_for(0.5)
    config = load_config(repo_root / 'config' / 'paper_table1.yaml')
    good = _send(tester, 'power/predicted', lambda dt: twist(t0 + 10 + dt, 6.0, 8.0, 0.0))
    assert good == pytest.approx(float(total_power(config.airframe, 10.0, 0.0,
                                                   variant='paper')), rel=1e-12)
    status = _wait_level(tester, DiagnosticStatus.STALE)
    values = status_values(status)
    # Best-effort queues may drop some of the flood; most must have been handled.
    assert int(values['rejected.velocity']) > 5000
    assert int(values['rejected.battery']) > 5000
    assert values['internal_errors'] == '0'


def test_a_callback_that_raises_is_counted_and_the_node_carries_on(start, repo_root):
    node, tester = start()
    t0 = _now(node)
    real = node.estimator

    class Broken:
        """The node's estimator, but its velocity path raises (a compiled one is sealed)."""

        def add_velocity(self, sample):
            raise RuntimeError('a bug in the estimator')

        def __getattr__(self, name):
            return getattr(real, name)

    node.estimator = Broken()
    for i in range(3):
        tester.velocity.publish(twist(t0 + 0.1 * i, 1.0, 0.0, 0.0))
    assert tester.spin_until(lambda: (tester.latest_status() is not None and status_values(
        tester.latest_status()).get('internal_errors') == '3'), DEADLINE_S)
    # No velocity was accepted, so the status is stale; a fresh node would say ERROR.
    assert tester.latest_status().level in (DiagnosticStatus.ERROR, DiagnosticStatus.STALE)
    node.estimator = real
    config = load_config(repo_root / 'config' / 'paper_table1.yaml')
    good = _send(tester, 'power/predicted', lambda dt: twist(t0 + 1 + dt, 3.0, 4.0, 0.0))
    assert good == pytest.approx(float(total_power(config.airframe, 5.0, 0.0,
                                                   variant='paper')), rel=1e-12)


def test_a_learned_file_set_over_the_parameter_file_at_run_time_is_refused(
        table1_values, repo_root, tmp_path):
    params = tmp_path / 'p.yaml'
    params.write_text((repo_root / 'config' / 'paper_table1.yaml').read_text())
    node = PowerEstimatorNode(parameter_files=[str(params)], parameter_overrides=[
        Parameter(k, value=v) for k, v in table1_values.items()])
    try:
        (result,) = node.set_parameters([Parameter('learning.output_file', value=str(params))])
        assert not result.successful
        assert 'would overwrite the input --params-file' in result.reason
        assert node.estimator.config.learning.output_file == ''
        learned = str(tmp_path / 'learned.yaml')
        (result,) = node.set_parameters([Parameter('learning.output_file', value=learned)])
        assert result.successful and node.estimator.config.learning.output_file == learned
    finally:
        node.destroy_node()


def test_wind_topic_makes_velocity_air_relative(start, repo_root):
    node, tester = start(use_wind=True)
    t0 = _now(node)
    config = load_config(repo_root / 'config' / 'paper_table1.yaml')

    def make(dt):
        tester.wind.publish(wind(t0 + dt, 3.0, 0.0, 0.0))
        tester.spin_for(0.02)
        return twist(t0 + dt + 0.001, 8.0, 0.0, 0.0)
    predicted = _send(tester, 'power/predicted', make)
    assert predicted == pytest.approx(float(total_power(config.airframe, 5.0, 0.0,
                                                        variant='paper')), rel=1e-12)


def test_runtime_payload_with_the_fitted_airframe(repo_root):
    """The shipped fitted file over DDS: a new payload scales the prediction by W."""
    path = repo_root / 'config' / 'dji_matrice100.yaml'
    values = read_parameter_file(path)
    values.update({'diagnostics.rate_hz': 20.0})
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    try:
        assert tester.wait_for_matching(), 'DDS discovery did not match the topics'
        t0 = _now(node)
        before = _send(tester, 'power/predicted', lambda dt: twist(t0 + dt, 6.0, 0.0, 0.0))
        results = _set_parameters(tester, node, airframe__payload_kg=0.5)
        assert results[0].successful, results[0].reason
        after = _send(tester, 'power/predicted',
                      lambda dt: twist(t0 + 1.0 + dt, 6.0, 0.0, 0.0))
        loaded = build_power_model(load_config(path, ['airframe.payload_kg=0.5']))
        assert after == pytest.approx(loaded.power(6.0, 0.0)[0], rel=1e-9)
        assert after > before
        # A coefficient update is validated as a fit is: no impossible hover power.
        results = _set_parameters(tester, node, model__forward__c3=0.0)
        assert not results[0].successful
        assert 'fitted hover power' in results[0].reason
        unchanged = _send(tester, 'power/predicted',
                          lambda dt: twist(t0 + 2.0 + dt, 6.0, 0.0, 0.0))
        assert unchanged == pytest.approx(after, rel=1e-12)
    finally:
        tester.destroy()
        node.destroy_node()


# --- missions ------------------------------------------------------------------------


def _fly(tester, t0, position, seconds=0.0, capacity=4.5):
    """Publish a pose, a hovering velocity and a battery sample at ``t0 + seconds``."""
    t = t0 + seconds
    tester.pose.publish(pose(t, *position))
    tester.velocity.publish(twist(t, 0.0, 0.0, 0.0))
    tester.battery.publish(battery(t, 22.0, -20.0, percentage=0.8, capacity=capacity))


def _latest_after(tester, key, count, send, timeout=DEADLINE_S):
    target = len(tester.received[key]) + count

    def step():
        send()
        tester.spin_for(0.05)
        return len(tester.received[key]) >= target and \
            math.isfinite(tester.received[key][-1])
    assert tester.spin_until(step, timeout), f'no finite {key}'
    return tester.received[key][-1]


def test_mission_outputs_from_a_plan_file(start, repo_root, tmp_path):
    plan = repo_root / 'data' / 'sample' / 'flight_110.plan'
    values = read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml')
    values['mission.plan_file'] = str(plan)
    # The plan's energy of the file's model: the learning would scale it.
    values['learning.enabled'] = False
    # The margin below is worked by hand by the reserve rule (the cutoff rule has its own
    # tests, test/ros/test_battery_node.py).
    values['battery.cells'] = 0
    node, tester = start(**{k.replace('.', '__'): v for k, v in values.items()})
    t0 = _now(node)
    clock = [0.0]

    def send(position):
        def publish():
            clock[0] += 0.01
            _fly(tester, t0, position, clock[0])
        return publish
    on_ground = _latest_after(tester, 'mission/energy_remaining', 2, send((0.0, 0.0, 0.0)))
    config = load_config(repo_root / 'config' / 'dji_matrice100.yaml')
    from uav_power_estimator.core.mission.energy import mission_energy
    from uav_power_estimator.core.mission.plan import read_mission
    energy = mission_energy(read_mission(plan), config)
    # The plan's energy, its final landing with the final descents' error model.
    landing = energy.leg_energy_j[-1]
    expected = ((energy.simulated_j - landing) * (1.0 + config.mission.energy_error_mean)
                + landing * (1.0 + config.mission.return_error_mean)) / 3600.0
    assert on_ground == pytest.approx(expected, rel=1e-6)
    back = _latest_after(tester, 'endurance/return_energy', 2, send((100.0, 0.0, 50.0)))
    margin = tester.received['endurance/return_margin'][-1]
    assert 0.0 < back < on_ground and math.isfinite(margin)
    # 80 % of 4.5 Ah at the nominal voltage, less the reserve of the full pack.
    volts = config.battery.nominal_voltage_v or 22.0
    usable = (0.8 - config.battery.reserve_fraction) * 4.5 * volts
    bound = back * (1.0 + config.mission.return_error_p95) / (
        1.0 + config.mission.return_error_mean)
    assert margin == pytest.approx(usable - bound, rel=1e-6)
    assert tester.spin_until(lambda: tester.latest_status() is not None and status_values(
        tester.latest_status()).get('mission_progress', '') != '')
    # No wind measured or learned: the answers flew through still air, and say so.
    assert status_values(tester.latest_status())['mission_wind'] == 'none'


def test_a_bad_plan_file_is_refused_and_the_old_one_kept(start, repo_root, tmp_path):
    node, tester = start()
    bad = tmp_path / 'bad.plan'
    bad.write_text('{"fileType": "Mission"}')
    result = node.set_parameters([Parameter('mission.plan_file', value=str(bad))])[0]
    assert not result.successful and "fileType is 'Mission'" in result.reason
    assert node.get_parameter('mission.plan_file').value == ''


def test_mission_path_topic_and_the_return_margin_warning(start, repo_root):
    node, tester = start(diagnostics__return_margin_warn_wh=8.0)
    t0 = _now(node)
    tester.path.publish(path(t0, [(200.0, 0.0, 30.0), (200.0, 200.0, 30.0)]))
    clock = [0.0]

    def publish():
        clock[0] += 0.01
        # A small pack: 0.8 x 0.3 Ah at 22 V less the reserve, about 4 Wh usable.
        _fly(tester, t0, (0.0, 0.0, 30.0), clock[0], capacity=0.3)
    remaining = _latest_after(tester, 'mission/energy_remaining', 2, publish)
    assert remaining > 0.0
    # The path is taken in by a worker: until it is, the return margin alone may WARN.
    status = tester.spin_until(lambda: tester.latest_status() is not None
                               and tester.latest_status().level == DiagnosticStatus.ERROR)
    message = tester.latest_status()
    assert status, f'no ERROR: {message.message if message else None}'
    assert 'return' in message.message or 'mission' in message.message, message.message
    values = status_values(message)
    assert int(values['accepted.mission_path']) == 1
    assert int(values['accepted.pose']) > 0


def _learn_in_hover(node, tester, factor, count):
    """Hover at ``factor`` times the node's prediction until ``count`` samples taught."""
    t0 = _now(node)
    hover = node.estimator.model.hover_power_w
    step = [0]

    def publish():
        t = t0 + 0.1 * step[0]
        step[0] += 1
        tester.velocity.publish(twist(t, 0.0, 0.0, 0.0))
        tester.battery.publish(battery(t + 0.01, 22.0, -factor * hover / 22.0))
        tester.spin_for(0.02)
        return node.estimator.learner.samples >= count
    assert tester.spin_until(publish), 'the node did not learn'


def test_learned_state_round_trip_over_dds_and_the_service(start, repo_root, tmp_path):
    from std_srvs.srv import Trigger
    from uav_power_estimator.core.learned_file import read_learned_state
    base = read_parameter_file(repo_root / 'config' / 'dji_matrice100_base.yaml')
    learned = tmp_path / 'learned.yaml'
    first, tester = start(**{k.replace('.', '__'): v for k, v in base.items()},
                          learning__output_file=str(learned))
    _learn_in_hover(first, tester, 1.5, 40)
    adapted = tester.received['power/adapted'][-1]
    assert adapted > 1.2 * first.estimator.model.hover_power_w  # it learned upward
    client = tester.node.create_client(Trigger, '/power_estimator/save_learned')
    assert client.wait_for_service(timeout_sec=DEADLINE_S)
    future = client.call_async(Trigger.Request())
    assert tester.spin_until(future.done), 'no answer from ~/save_learned'
    assert future.result().success, future.result().message
    state = read_learned_state(learned)
    assert state.values == pytest.approx(first.estimator.learned_state().values, rel=1e-12)
    assert state.samples >= 40 and state.learned_on
    tester.destroy()
    first.destroy_node()
    second, tester = start(**{k.replace('.', '__'): v for k, v in base.items()},
                           learning__initial_file=str(learned))
    assert second.estimator.learned_state().values == pytest.approx(state.values, rel=1e-12)
    assert second.estimator.learned_state().sd == pytest.approx(state.sd, rel=1e-12)
    assert tester.spin_until(lambda: tester.latest_status() is not None)
    values = status_values(tester.latest_status())
    assert values['learned_hover_power_scale'] == \
        f'{state.values[0]:.4f} +- {state.sd[0]:.4f}'
    assert values['learned_samples'] == str(state.samples)
    # The feed-forward stays the loaded file's; the adapted is the learned one.
    t0 = _now(second)
    predicted = _send(tester, 'power/predicted', lambda dt: twist(t0 + dt, 0.0, 0.0, 0.0))
    assert predicted == pytest.approx(second.estimator.model.hover_power_w, rel=1e-12)
    adapted = _send(tester, 'power/adapted', lambda dt: [
        twist(t0 + 1 + dt, 0.0, 0.0, 0.0), battery(t0 + 1.01 + dt, 22.0, -0.1)])
    assert adapted == pytest.approx(
        second.estimator.model.hover_power_w * state.values[0], rel=1e-9)


def test_save_learned_without_an_output_file_says_so(start):
    from std_srvs.srv import Trigger
    node, tester = start()
    client = tester.node.create_client(Trigger, '/power_estimator/save_learned')
    assert client.wait_for_service(timeout_sec=DEADLINE_S)
    future = client.call_async(Trigger.Request())
    assert tester.spin_until(future.done)
    assert not future.result().success
    assert 'learning.output_file is not set' in future.result().message
