"""The cutoff rule over DDS: a load that rises near the end leaves less than the reserve."""

import math

import pytest
from rclpy.parameter import Parameter
from support.ros_harness import battery, Harness, status_values, twist

from uav_power_estimator.core.battery_circuit import advance, load_current_a
from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
from uav_power_estimator.ros.node import PowerEstimatorNode

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

#: A sagging 6-cell pack of 4.5 Ah (99.9 Wh at 22.2 V) with the generic curve.
PACK = {'battery.cells': 6, 'battery.capacity_ah': 4.5, 'battery.energy_wh': 99.9,
        'battery.nominal_voltage_v': 22.2, 'battery.internal_resistance_ohm': 0.15,
        'battery.reserve_fraction': 0.2, 'battery.reserve_time_s': 120.0,
        'learning.enabled': False, 'estimator.endurance_speed_time_constant_s': 0.0,
        'diagnostics.rate_hz': 20.0, 'estimator.stale_timeout_s': 1.0}
STEP_S = 0.1


def test_a_load_rising_near_the_end_leaves_less_than_the_reserve_rule(repo_root):
    values = dict(read_parameter_file(repo_root / 'config' / 'paper_table1.yaml'), **PACK)
    config = config_from_mapping(values)
    circuit = config.battery.circuit()
    assert circuit is not None
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    try:
        assert tester.wait_for_matching(), 'DDS discovery did not match the topics'
        t0 = node.get_clock().now().nanoseconds * 1e-9
        soc, branch = 0.42, 0.0
        seen = {}
        for k in range(80):
            # Hover first, then the load rises: level flight at 20 m/s.
            speed = 0.0 if k < 40 else 20.0
            t = t0 + k * STEP_S
            power = float(node.estimator.model.power_array(speed, 0.0)[0])
            current = load_current_a(circuit.open_circuit_v(soc) - branch,
                                     circuit.resistance_ohm, power)
            volts = circuit.open_circuit_v(soc) - branch - circuit.resistance_ohm * current
            tester.velocity.publish(twist(t, speed, 0.0, 0.0))
            tester.battery.publish(battery(t, volts, -current, percentage=soc))
            soc, branch = advance(circuit, soc, branch, current, STEP_S)
            tester.spin_for(0.05)
            status = tester.latest_status()
            if status is not None and k in (38, 79):
                seen[k] = status_values(status)
        tester.spin_until(lambda: len(tester.received['battery/state_of_charge']) >= 60)
        published = {key: list(tester.received[key]) for key in (
            'battery/state_of_charge', 'battery/internal_resistance',
            'battery/voltage_at_landing')}
        tester.clear()
        tester.spin_until(lambda: tester.latest_status() is not None)
        seen[79] = status_values(tester.latest_status())
    finally:
        tester.destroy()
        node.destroy_node()
    hover, fast = seen[38], seen[79]
    for values_now in (hover, fast):
        assert values_now['usable_energy_rule'] == 'cutoff_voltage'
    # At hover the pack goes further than the reserve rule allows; at 20 m/s less far.
    assert float(hover['usable_energy_wh']) > float(hover['usable_energy_reserve_rule_wh'])
    assert float(fast['usable_energy_wh']) < float(fast['usable_energy_reserve_rule_wh'])
    assert 'less than the reserve rule' in fast['usable_energy_why']
    assert 'reaches the cutoff 19.80 V' in fast['usable_energy_why']
    assert published['battery/state_of_charge'][-1] == pytest.approx(soc, abs=0.05)
    assert published['battery/internal_resistance'][-1] == pytest.approx(0.15)
    # No position: no return home to land after, so no voltage at touchdown.
    assert all(math.isnan(v) for v in published['battery/voltage_at_landing'])


def test_a_cell_curve_that_does_not_rise_is_refused_at_run_time(repo_root):
    from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    values = dict(read_parameter_file(repo_root / 'config' / 'paper_table1.yaml'), **PACK)
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    tester = Harness(extra_nodes=[node])
    try:
        client = tester.node.create_client(
            SetParameters, f'{node.get_fully_qualified_name()}/set_parameters')
        assert client.wait_for_service(timeout_sec=30.0)
        request = SetParameters.Request()
        for name, volts in (('battery.cell_curve_v.soc_050', 3.0),
                            ('battery.cell_curve_v.soc_050', 3.85)):
            request.parameters = [ParameterMsg(name=name, value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=volts))]
            future = client.call_async(request)
            assert tester.spin_until(future.done, 30.0)
            result = future.result().results[0]
            if volts == 3.0:
                assert not result.successful and 'rise' in result.reason
                assert node.estimator.config.battery.cell_curve_v_soc_050 != 3.0
            else:
                assert result.successful, result.reason
                assert node.estimator.config.battery.cell_curve_v_soc_050 == 3.85
    finally:
        tester.destroy()
        node.destroy_node()
