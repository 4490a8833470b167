"""The managed (lifecycle) node over DDS: its transitions, silence while inactive, configure."""

from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from support.ros_harness import battery, Harness, twist

from uav_power_estimator.core.config import load_config, read_parameter_file
from uav_power_estimator.core.gong import total_power
from uav_power_estimator.ros.lifecycle_node import ManagedPowerEstimatorNode

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

#: How long a test waits for a condition (discovery, an answer); ends when it holds.
DEADLINE_S = 30.0


def _call(tester, client, request):
    assert client.wait_for_service(timeout_sec=DEADLINE_S), client.srv_name
    future = client.call_async(request)
    assert tester.spin_until(future.done), f'{client.srv_name}: no answer'
    return future.result()


def _transition(tester, client, transition_id):
    request = ChangeState.Request()
    request.transition = Transition(id=transition_id)
    return _call(tester, client, request).success


def _state(tester, client):
    return _call(tester, client, GetState.Request()).current_state.id


def _feed(tester, node, seconds):
    """Publish velocity and battery messages for ``seconds``, spinning."""
    start = node.get_clock().now().nanoseconds * 1e-9
    steps = int(seconds / 0.05)
    for k in range(steps):
        t = start + 0.05 * k
        tester.velocity.publish(twist(t, 3.0, 4.0, 0.0))
        tester.battery.publish(battery(t, 22.0, -20.0))
        tester.spin_for(0.05)


def test_transitions_silence_while_inactive_and_configuration_at_configure(repo_root):
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')
    values.update({'diagnostics.rate_hz': 20.0, 'lifecycle': True})
    mass = values.pop('airframe.mass_kg')  # required: configure fails until it is set
    node = ManagedPowerEstimatorNode(parameter_overrides=[
        Parameter(k, value=v) for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    name = node.get_fully_qualified_name()
    change = tester.node.create_client(ChangeState, f'{name}/change_state')
    get = tester.node.create_client(GetState, f'{name}/get_state')
    setter = tester.node.create_client(SetParameters, f'{name}/set_parameters')
    try:
        # Unconfigured: nothing subscribed, nothing published.
        assert _state(tester, get) == State.PRIMARY_STATE_UNCONFIGURED
        tester.spin_for(0.5)
        assert tester.battery.get_subscription_count() == 0
        assert tester.node.count_publishers('power/predicted') == 0
        # A configure without the airframe's mass fails, and the node stays unconfigured.
        assert not _transition(tester, change, Transition.TRANSITION_CONFIGURE)
        assert _state(tester, get) == State.PRIMARY_STATE_UNCONFIGURED
        assert tester.battery.get_subscription_count() == 0
        # Set it, and a payload, while unconfigured: configure reads them.
        request = SetParameters.Request()
        request.parameters = [
            ParameterMsg(name='airframe.mass_kg', value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=float(mass))),
            ParameterMsg(name='airframe.payload_kg', value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=0.5))]
        assert all(r.successful for r in _call(tester, setter, request).results)
        assert _transition(tester, change, Transition.TRANSITION_CONFIGURE)
        assert _state(tester, get) == State.PRIMARY_STATE_INACTIVE
        assert tester.wait_for_matching(), 'the configured node did not match its topics'
        # Inactive: the inputs are taken, nothing is published, not even diagnostics.
        _feed(tester, node, 1.0)
        assert tester.received['power/predicted'] == []
        assert tester.received['power/measured'] == []
        assert tester.received['diagnostics'] == []
        # Active: it publishes, with the payload set before configure.
        assert _transition(tester, change, Transition.TRANSITION_ACTIVATE)
        assert _state(tester, get) == State.PRIMARY_STATE_ACTIVE
        assert tester.spin_until(lambda: (_feed(tester, node, 0.2)
                                          or tester.received['power/predicted']
                                          and tester.received['diagnostics']))
        config = load_config(repo_root / 'config' / 'paper_table1.yaml',
                             ['airframe.payload_kg=0.5'])
        expected = float(total_power(config.airframe, 5.0, 0.0, variant='paper'))
        assert tester.received['power/predicted'][-1] == pytest.approx(expected, rel=1e-9)
        # Deactivated: silent again.
        assert _transition(tester, change, Transition.TRANSITION_DEACTIVATE)
        tester.spin_for(0.3)
        tester.clear()
        _feed(tester, node, 1.0)
        assert tester.received['power/predicted'] == []
        assert tester.received['diagnostics'] == []
        # Cleaned up: unconfigured, its topics gone.
        assert _transition(tester, change, Transition.TRANSITION_CLEANUP)
        assert _state(tester, get) == State.PRIMARY_STATE_UNCONFIGURED
        assert tester.spin_until(lambda: tester.battery.get_subscription_count() == 0)
        assert tester.spin_until(
            lambda: tester.node.count_publishers('power/predicted') == 0)
        # And configured again, as often as a manager likes.
        assert _transition(tester, change, Transition.TRANSITION_CONFIGURE)
        assert _transition(tester, change, Transition.TRANSITION_ACTIVATE)
        assert tester.spin_until(lambda: (_feed(tester, node, 0.2)
                                          or tester.received['power/predicted']))
        assert _transition(tester, change,
                           Transition.TRANSITION_ACTIVE_SHUTDOWN)
        assert _state(tester, get) == State.PRIMARY_STATE_FINALIZED
    finally:
        tester.destroy()
        node.destroy_node()


def test_the_console_script_starts_the_managed_node_on_lifecycle_true(repo_root, processes):
    from test_node_process import start_node, stop_node
    process = start_node(processes, '--params-file', repo_root / 'config' / 'paper_table1.yaml',
                         '-p', 'lifecycle:=true')
    tester = Harness()
    get = tester.node.create_client(GetState, '/power_estimator/get_state')
    change = tester.node.create_client(ChangeState, '/power_estimator/change_state')
    try:
        assert _state(tester, get) == State.PRIMARY_STATE_UNCONFIGURED, \
            processes.report(process)
        tester.spin_for(0.5)
        assert tester.battery.get_subscription_count() == 0
        assert _transition(tester, change, Transition.TRANSITION_CONFIGURE)
        assert tester.spin_until(lambda: tester.battery.get_subscription_count() > 0)
    finally:
        tester.destroy()
    code, out, err = stop_node(processes, process)
    assert code == 0, processes.report(process)
    assert 'managed node: unconfigured' in out + err and 'Traceback' not in out + err


def test_the_values_the_node_starts_with_merge_files_and_p_in_order(tmp_path):
    from uav_power_estimator.core.config import starts_managed
    from uav_power_estimator.ros.args import prepare
    managed = tmp_path / 'managed.yaml'
    managed.write_text('/**:\n  ros__parameters:\n    lifecycle: true\n    airframe:\n'
                       '      rotors: 6\n', encoding='utf-8')
    other = tmp_path / 'other.yaml'
    other.write_text('other_node:\n  ros__parameters:\n    lifecycle: false\n',
                     encoding='utf-8')
    cases = [([], False),
             (['--params-file', str(managed)], True),
             (['--params-file', str(managed), '--params-file', str(other)], True),  # not ours
             (['--params-file', str(managed), '-p', 'lifecycle:=false'], False),
             (['-p', 'lifecycle:=true', '--params-file', str(other)], True)]
    for arguments, expected in cases:
        prepared = prepare(['power_estimator', '--ros-args', *arguments])
        try:
            assert starts_managed(prepared.values) is expected, arguments
        finally:
            prepared.cleanup()
    prepared = prepare(['power_estimator', '--ros-args', '--params-file', str(managed)])
    prepared.cleanup()
    assert prepared.values == {'lifecycle': True, 'airframe.rotors': 6}
