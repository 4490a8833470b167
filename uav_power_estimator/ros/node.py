"""
The ``power_estimator`` node: a thin rclpy adapter over :class:`.core.estimator.Estimator`.

Subscribes ``velocity`` (geometry_msgs/TwistStamped, world frame), ``battery``
(sensor_msgs/BatteryState), ``static_pressure`` (sensor_msgs/FluidPressure) and
``temperature`` (sensor_msgs/Temperature) and, with ``use_wind``, ``wind``
(geometry_msgs/Vector3Stamped), ``wind_twist`` (geometry_msgs/TwistWithCovarianceStamped:
remap it to mavros's ``wind_estimation``) and, with the px4 profile, ``fmu/out/wind``
(px4_msgs/Wind) and, with ``model.thrust_exponent`` above 0, ``imu`` (sensor_msgs/Imu:
remap it to mavros's ``imu/data``) and, with the px4 profile, ``fmu/out/sensor_combined``;
publishes ``power/predicted``, ``power/adapted``, ``power/measured``,
``endurance/time_remaining``, ``endurance/range_remaining`` (std_msgs/Float64) and
``/diagnostics``; serves ``~/save_learned`` (std_srvs/Trigger).
Every parameter of :data:`.core.parameters.ALL_PARAMETERS` is declared with a
ParameterDescriptor; updates are validated as a whole before they apply.
"""

import faulthandler
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import (
    PoseStamped, TwistStamped, TwistWithCovarianceStamped, Vector3Stamped)
from nav_msgs.msg import Path as PathMsg
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.exceptions import (
    InvalidParameterTypeException, InvalidParameterValueException,
    ParameterUninitializedException)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy)
from rclpy.subscription import Subscription
from rclpy.timer import Timer
from sensor_msgs.msg import BatteryState, FluidPressure, Imu, NavSatFix, Temperature
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from . import args as ros_args
from .descriptors import descriptor_for, PARAMETER_TYPES
from .guard import guarded
from .mission_loader import check_plan_parameter, MissionLoader, POLL_S
from .px4_inputs import Px4Inputs
from ..core.config import (
    config_from_mapping, ModelConfig, NODE_NAME, starts_managed, with_conventions)
from ..core.diagnostics import DIAGNOSTIC_LEVELS
from ..core.errors import InputError, OutputError, ParameterError
from ..core.estimator import Estimator
from ..core.learned_file import (
    check_learned_output, first_flight, initial_state, save_learned)
from ..core.parameters import ALL_PARAMETERS, PARAMETERS_BY_NAME
from ..core.samples import BatterySample, VelocitySample
from ..sources.messages import (
    battery_sample, geo_sample, imu_sample, pose_sample, pressure_sample,
    temperature_sample, twist_wind_sample, velocity_sample, wind_sample)
from ..sources.px4_samples import SAMPLE_CONVENTIONS


#: The Float64 topics published at every accepted battery sample, in this order.
BATTERY_TOPICS = ('power/measured', 'power/adapted', 'endurance/time_remaining',
                  'endurance/range_remaining', 'mission/energy_remaining',
                  'endurance/return_energy', 'endurance/return_margin',
                  'battery/state_of_charge', 'battery/internal_resistance',
                  'battery/voltage_at_landing')


class PowerEstimatorNode(Node):
    """Predicted and measured power, time and range remaining, with diagnostics."""

    def __init__(self, *, parameter_files: Sequence[str] = (), start: bool = True,
                 **kwargs: Any) -> None:
        """
        Declare the parameters, build the estimator, and connect the topics.

        :param parameter_files: the ``--params-file`` files the node was started with,
            which ``learning.output_file`` may never name.
        :param start: build the estimator and connect the topics now (else
            :meth:`bring_up` does, as the managed node's configure does).
        :param kwargs: passed to :class:`rclpy.node.Node` (for example
            ``parameter_overrides`` or ``namespace``).
        :raises ParameterError: when the parameters do not make a valid configuration, or
            ``learning.output_file`` would overwrite an input or cannot be written.
        """
        super().__init__(kwargs.pop('node_name', NODE_NAME), **kwargs)
        self._parameter_files = list(parameter_files)
        self._declare_all()
        self._up = False
        self.add_on_set_parameters_callback(self._validate_update)
        self.add_post_set_parameters_callback(self._apply_update)
        if start:
            self.bring_up()

    @property
    def is_up(self) -> bool:
        """Return whether the estimator is built and the topics connected."""
        return self._up

    def bring_up(self) -> None:
        """
        Build the estimator from the parameters now, and connect the topics.

        :raises ParameterError: as the constructor says.
        """
        config = self._config_from_parameters({})
        try:
            self._check_learned_output(config)
        except OutputError as error:
            raise ParameterError(str(error)) from None
        self.estimator = Estimator(config)
        # A bad learned file stops the start as a bad parameter file does.
        initial = initial_state(config)
        if initial is not None:
            self.estimator.set_learned(initial)
            self.get_logger().info(
                f'learning starts from {config.learning.initial_file}')
        elif first_flight(config):
            self.get_logger().info(
                f'learning starts from the prior: {config.learning.initial_file} does not '
                'exist yet, and this flight writes it (learning.output_file)')
        self._internal_errors = 0
        self._warned = 0

        self._predicted_pub = self.create_publisher(Float64, 'power/predicted', 10)
        # Each battery sample's outputs (the pack's NaN under the reserve rule).
        (self._measured_pub, self._adapted_pub, self._time_pub, self._range_pub,
         self._mission_pub, self._return_pub, self._margin_pub, self._soc_pub,
         self._resistance_pub, self._landing_pub) = (
            self.create_publisher(Float64, topic, 10) for topic in BATTERY_TOPICS)
        # The wind learned in flight (learning.wind_sd_mps above 0), ENU, NaN until known.
        self._wind_pub = self.create_publisher(Vector3Stamped, 'wind/estimated', 10)
        reliability = (ReliabilityPolicy.RELIABLE
                       if config.estimator.sensor_qos_reliability == 'reliable'
                       else ReliabilityPolicy.BEST_EFFORT)
        self._sensor_qos = QoSProfile(
            history=qos_profile_sensor_data.history, depth=qos_profile_sensor_data.depth,
            reliability=reliability, durability=qos_profile_sensor_data.durability)
        self._px4: Optional[Px4Inputs] = None
        if config.estimator.input_profile == 'px4':
            # PX4's uXRCE-DDS bridge publishes best effort, transient local.
            self._px4 = Px4Inputs(
                self, QoSProfile(depth=5, reliability=reliability,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL),
                velocity_source=config.estimator.px4_velocity_source,
                discovery=config.estimator.px4_topic_discovery,
                on_velocity=self._take_velocity, on_battery=self._take_battery,
                on_pose=self.estimator.add_pose, on_global=self.estimator.add_global,
                now_s=self._now_s, guard=self._guarded)
            self.get_logger().info(f'px4 profile: px4_msgs has the layout of PX4 '
                                   f'{self._px4.release}')
        else:
            self._subscribe(TwistStamped, 'velocity', self._on_velocity)
            self._subscribe(BatteryState, 'battery', self._on_battery)
            self._subscribe(PoseStamped, 'pose', self._on_pose)
            self._subscribe(NavSatFix, 'global_position', self._on_global)
        # The air density: mavros publishes these under imu/ (static_pressure,
        # temperature_baro); remap them.
        self._subscribe(FluidPressure, 'static_pressure', self._on_pressure)
        self._subscribe(Temperature, 'temperature', self._on_temperature)
        self.create_service(Trigger, '~/save_learned', self._on_save_learned)
        self._wind_subscription: Optional[Subscription] = None
        self._imu_subscription: Optional[Subscription] = None
        self._ensure_optional_subscriptions(config)
        # Plans are read and mission tables built on a worker thread (.mission_loader).
        self._missions = MissionLoader(self.estimator, info=self.get_logger().info,
                                       error=self.get_logger().error)
        self._mission_timer = self.create_timer(
            POLL_S, self._guarded('mission timer', self._missions.tend))
        # A mission manager publishes the remaining path once per change: latched. Raw,
        # so that its length is known before it is converted.
        self._subscribe(PathMsg, 'mission/path', self._missions.take_path, QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL), raw=True)
        self._plan_file = config.mission.plan_file
        self._missions.load_plan(config.mission.plan_file)
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._diagnostics_timer = self._diagnostics_timer_at(config)
        self._up = True
        self.get_logger().info(
            f'estimating with {config.airframe.rotors} rotors, '
            f'{config.airframe.weight_n:.1f} N, {config.vertical_variant} vertical model')

    # --- parameters -------------------------------------------------------------------

    def _declare_all(self) -> None:
        for spec in ALL_PARAMETERS:
            value = PARAMETER_TYPES[spec.kind] if spec.required else spec.default
            try:
                self.declare_parameter(spec.name, value, descriptor_for(spec))
            except (InvalidParameterTypeException, InvalidParameterValueException,
                    TypeError) as error:
                text = ' '.join(str(error).split())
                raise ParameterError(f'{spec.name}: {text}') from None

    def _current_values(self) -> Dict[str, Any]:
        values: Dict[str, Any] = {}
        for spec in ALL_PARAMETERS:
            try:
                values[spec.name] = self.get_parameter(spec.name).value
            except ParameterUninitializedException:
                continue
        return values

    def _config_from_parameters(self, changes: Dict[str, Any], *, log: bool = True
                                ) -> ModelConfig:
        values = self._current_values()
        values.update(changes)
        config = config_from_mapping(values, source=f'node {self.get_fully_qualified_name()}')
        if config.estimator.input_profile == 'px4':  # samples in the conventions px4 makes
            config = with_conventions(config, SAMPLE_CONVENTIONS)
        if log:  # once per update: when it applies, not when it is only validated
            for warning in config.warnings:
                self.get_logger().warning(warning)
        return config

    def _check_learned_output(self, config: ModelConfig) -> None:
        """Refuse a learned file over a parameter file or the plan, or one not writable."""
        check_learned_output(config, inputs=[
            *(('--params-file', path) for path in self._parameter_files),
            ('mission.plan_file', config.mission.plan_file or None)])

    def _validate_update(self, parameters: List[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in parameters if p.name in PARAMETERS_BY_NAME}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            config = self._config_from_parameters(changes, log=False)
            if 'mission.plan_file' in changes and config.mission.plan_file:
                # A plan that does not read, or is longer than the node follows, is
                # refused in one line (a large one in the diagnostics: .mission_loader).
                check_plan_parameter(config.mission.plan_file)
            self._check_learned_output(config)
        except (ParameterError, InputError, OutputError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_update(self, parameters: List[Parameter]) -> None:
        if not self.is_up or not any(p.name in PARAMETERS_BY_NAME for p in parameters):
            return  # not up: bring_up reads the parameters as they are then
        config = self._config_from_parameters({})
        self.estimator.reconfigure(config)
        self._ensure_optional_subscriptions(config)
        if config.mission.plan_file != self._plan_file:
            self._plan_file = config.mission.plan_file
            self._missions.load_plan(config.mission.plan_file)
        period = 1.0 / config.estimator.diagnostics_rate_hz
        if abs(self._diagnostics_timer.timer_period_ns * 1e-9 - period) > 1e-9:
            self._diagnostics_timer.cancel()
            self.destroy_timer(self._diagnostics_timer)
            self._diagnostics_timer = self._diagnostics_timer_at(config)
        names = ', '.join(p.name for p in parameters)
        self.get_logger().info(f'parameters updated: {names}')

    def _ensure_optional_subscriptions(self, config: ModelConfig) -> None:
        """Subscribe the inputs a configuration reads beyond the two (wind, IMU); once."""
        if config.model.thrust_exponent > 0.0 and self._imu_subscription is None:
            # Fast IMUs: the callback stores a vector; the estimator's mean takes the rest.
            self._imu_subscription = self._subscribe(Imu, 'imu', self._on_imu)
            if self._px4 is not None:
                self._px4.subscribe_imu(self.estimator.add_imu)
        if config.estimator.use_wind and self._wind_subscription is None:
            self._wind_subscription = self._subscribe(Vector3Stamped, 'wind', self._on_wind)
            # mavros's wind_estimation (remap wind_twist to it), and PX4's fmu/out/wind.
            self._subscribe(TwistWithCovarianceStamped, 'wind_twist', self._on_wind_twist)
            if self._px4 is not None:
                self._px4.subscribe_wind(self.estimator.add_wind)

    # --- callbacks --------------------------------------------------------------------

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _report_internal(self, what: str, error: Exception) -> None:
        """Count and log an exception that a callback let out (:mod:`.guard`)."""
        self._internal_errors += 1
        self.get_logger().error(f'{what}: {type(error).__name__}: {error}',
                                throttle_duration_sec=5.0)

    def _guarded(self, what: str, callback: Callable[..., object]) -> Callable[..., None]:
        return guarded(what, callback, self._report_internal)

    def _subscribe(self, kind: Any, topic: str, callback: Callable[[Any], object],
                   qos: Optional[QoSProfile] = None, *, raw: bool = False) -> Subscription:
        """Subscribe through the one guard, with the sensor QoS unless told."""
        what = f'{topic.replace("_", " ").replace("/", " ")} callback'
        return self.create_subscription(kind, topic, self._guarded(what, callback),
                                        qos or self._sensor_qos, raw=raw)

    def _diagnostics_timer_at(self, config: ModelConfig) -> Timer:
        return self.create_timer(1.0 / config.estimator.diagnostics_rate_hz,
                                 self._guarded('diagnostics timer', self._publish_diagnostics))

    def _on_velocity(self, msg: TwistStamped) -> None:
        self._take_velocity(velocity_sample(msg, self._now_s()))

    def _take_velocity(self, sample: VelocitySample) -> None:
        """Feed a velocity sample (of either profile) and publish the prediction."""
        update = self.estimator.add_velocity(sample)
        if update is not None:
            self._predicted_pub.publish(Float64(data=update.predicted_power_w))

    def _on_battery(self, msg: BatteryState) -> None:
        self._take_battery(battery_sample(msg, self._now_s()))

    def _take_battery(self, sample: BatterySample) -> None:
        """Feed a battery sample (of either profile) and publish what it gives."""
        update = self.estimator.add_battery(sample)
        if update is None:
            return
        self._measured_pub.publish(Float64(data=update.measured_power_w))
        self._adapted_pub.publish(Float64(data=update.adapted_power_w))
        self._time_pub.publish(Float64(data=update.time_remaining_s))
        self._range_pub.publish(Float64(data=update.range_remaining_m))
        self._mission_pub.publish(Float64(data=update.mission_energy_remaining_j / 3600.0))
        self._return_pub.publish(Float64(data=update.return_energy_j / 3600.0))
        self._margin_pub.publish(Float64(data=update.return_margin_j / 3600.0))
        self._soc_pub.publish(Float64(data=update.state_of_charge))
        self._resistance_pub.publish(Float64(data=update.internal_resistance_ohm))
        self._landing_pub.publish(Float64(data=update.voltage_at_landing_v))
        if self.estimator.config.learning.wind_sd_mps > 0.0:
            wind = Vector3Stamped()
            wind.header.stamp = self.get_clock().now().to_msg()
            wind.header.frame_id = 'enu'
            wind.vector.x, wind.vector.y = self.estimator.learned_wind_enu()
            wind.vector.z = float('nan')
            self._wind_pub.publish(wind)
        self._log_new_warnings()

    def _on_wind(self, msg: Vector3Stamped) -> None:
        self.estimator.add_wind(wind_sample(msg, self._now_s()))

    def _on_wind_twist(self, msg: TwistWithCovarianceStamped) -> None:
        self.estimator.add_wind(twist_wind_sample(msg, self._now_s()))

    def _on_imu(self, msg: Imu) -> None:
        self.estimator.add_imu(imu_sample(msg, self._now_s()))

    def _on_pressure(self, msg: FluidPressure) -> None:
        self.estimator.add_static_pressure(pressure_sample(msg, self._now_s()))

    def _on_temperature(self, msg: Temperature) -> None:
        self.estimator.add_temperature(temperature_sample(msg, self._now_s()))

    def save_learned(self) -> str:
        """
        Write the learned file to ``learning.output_file``; return what was done.

        :raises OutputError: when the file cannot be written.
        :raises ParameterError: when no ``learning.output_file`` is set.
        """
        state = self.estimator.learned_state()
        path = save_learned(self.estimator.config, state)
        if not path:
            raise ParameterError('learning.output_file is not set: nothing written')
        return f'wrote {path} ({state.samples} samples learned)'

    def _on_save_learned(self, request: Trigger.Request, response: Trigger.Response
                         ) -> Trigger.Response:
        try:
            response.message = self.save_learned()
            response.success = True
            self.get_logger().info(response.message)
        except (OutputError, ParameterError) as error:
            response.success, response.message = False, str(error)
            self.get_logger().error(response.message)
        return response

    def save_learned_at_shutdown(self) -> None:
        """Write the learned file at shutdown when ``learning.output_file`` is set."""
        if not self.is_up or not self.estimator.config.learning.output_file:
            return
        try:
            line = self.save_learned()
        except (OutputError, ParameterError) as error:
            line = f'error: {error}'
        # The logger may be gone with the context: say it on stderr too.
        print(f'{NODE_NAME}: {line}', file=sys.stderr)

    def _on_pose(self, msg: PoseStamped) -> None:
        self.estimator.add_pose(pose_sample(msg, self._now_s()))

    def _on_global(self, msg: NavSatFix) -> None:
        self.estimator.add_global(geo_sample(msg, self._now_s()))

    def _log_new_warnings(self) -> None:
        for warning in self.estimator.warnings[self._warned:]:
            self.get_logger().warning(warning)
        self._warned = len(self.estimator.warnings)

    def diagnostic_status(self) -> DiagnosticStatus:
        """Return the current diagnostics status message."""
        status = self.estimator.status(self._now_s())
        values = dict(status.values)
        values['internal_errors'] = str(self._internal_errors)
        values.update(self._missions.diagnostic_values())
        values['input_profile'] = 'px4' if self._px4 is not None else 'standard'
        level, message = status.level, status.message
        if self._px4 is not None:
            values['px4_topics'] = ', '.join(sorted(self._px4.subscribed))
            values['px4_msgs_release'] = self._px4.release
            values['px4_failing_messages'] = str(sum(self._px4.failing.values()))
            mismatch = self._px4.mismatch()
            values['px4_msgs_match'] = mismatch or 'ok'
            if mismatch:
                level, message = 'ERROR', mismatch
        if self._internal_errors and level in ('OK', 'WARN'):
            level, message = 'ERROR', f'{self._internal_errors} internal errors; {message}'
        elif self._missions.refused and level == 'OK':
            level, message = 'WARN', self._missions.refused
        return DiagnosticStatus(
            level=bytes([DIAGNOSTIC_LEVELS[level]]),
            name=f'{self.get_fully_qualified_name()}: power and endurance', message=message,
            hardware_id=self.get_fully_qualified_name(),
            values=[KeyValue(key=k, value=v) for k, v in values.items()])

    def destroy_node(self) -> None:
        """Stop the mission worker, then destroy the node as rclpy does."""
        if self.is_up:
            self._missions.shutdown()
        super().destroy_node()

    def _publish_diagnostics(self) -> None:
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        array.status = [self.diagnostic_status()]
        self._diagnostics_pub.publish(array)


#: How long the clean-up after spinning may take before the process exits anyway, s.
SHUTDOWN_WATCHDOG_S = 10.0


def main(args: Optional[List[str]] = None) -> int:
    """Run the node until Ctrl-C or shutdown; return the exit code."""
    # A crash in the middleware (once in the suite: SIGSEGV after a Ctrl-C, with nothing on
    # stderr) writes every thread's Python stack to stderr before the process dies of it.
    faulthandler.enable()
    try:
        return _run(list(sys.argv if args is None else args))
    except KeyboardInterrupt:
        # Ctrl-C before rclpy had installed its handler (or after it had gone): a clean stop.
        return 0
    except ParameterError as error:
        print(f'{NODE_NAME}: error: {error}', file=sys.stderr)
        return 2


def _run(args: List[str]) -> int:
    # The parameter files and -p values are read and checked as uav-power reads them,
    # before rcl parses them (a bad file would stop rclpy.init with a traceback).
    prepared = ros_args.prepare(args)
    try:
        rclpy.init(args=prepared.args)
    finally:
        prepared.cleanup()
    # Built before the node, so that a Ctrl-C once the node is up never lands inside the
    # executor's constructor (rclpy then prints an exception from Executor.__del__).
    executor = SingleThreadedExecutor()
    node: Optional[PowerEstimatorNode] = None
    try:
        if starts_managed(prepared.values):
            from .lifecycle_node import ManagedPowerEstimatorNode
            node = ManagedPowerEstimatorNode(parameter_files=prepared.parameter_files)
            node.get_logger().info('managed node: unconfigured until a lifecycle manager '
                                   'configures it')
        else:
            node = PowerEstimatorNode(parameter_files=prepared.parameter_files)
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _rclpy.RCLError:
        # Ctrl-C while the node was being built shuts the context down under it: its next
        # call to rcl fails. Anything else is a real error.
        if rclpy.ok():
            raise
    finally:
        # A clean-up that hangs (seen once in the suite after a Ctrl-C, somewhere in rclpy or
        # the middleware) must not keep the process: after SHUTDOWN_WATCHDOG_S, faulthandler
        # writes every thread's stack to stderr and exits with 1. It needs no GIL.
        faulthandler.dump_traceback_later(SHUTDOWN_WATCHDOG_S, exit=True)
        try:
            executor.shutdown()
            if node is not None:
                node.save_learned_at_shutdown()
                node.destroy_node()
            rclpy.try_shutdown()
        finally:
            faulthandler.cancel_dump_traceback_later()
    return 0


if __name__ == '__main__':
    sys.exit(main())
