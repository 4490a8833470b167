"""
The parameter table: every key an airframe file may hold, with unit, range and default.

This table is the single source of truth for the loader (:mod:`.config`), for the
documentation of the YAML files and for the ParameterDescriptors of the ROS 2 node.
"""

from typing import Any, Mapping, Sequence

from .battery_parameters import BATTERY_PARAMETERS
from .parameter_spec import ParameterSpec, REQUIRED, Scalar, spec as _spec

__all__ = ['ALL_PARAMETERS', 'BATTERY_PARAMETERS', 'default_of', 'ENVIRONMENT_PARAMETERS',
           'ESTIMATOR_PARAMETERS', 'LEARNING_PARAMETERS', 'MISSION_PARAMETERS', 'PARAMETERS',
           'PARAMETERS_BY_NAME', 'ParameterSpec', 'REQUIRED', 'Scalar']


#: Every parameter of the power models, in the order of the documentation.
PARAMETERS: Sequence[ParameterSpec] = (
    _spec('airframe.rotors', int, REQUIRED, '',
          'number of rotors n; the paper covers even counts only (an odd count warns)',
          minimum=1, maximum=64, paper_symbol='n'),
    _spec('airframe.mass_kg', float, REQUIRED, 'kg',
          'take-off mass without payload; the weight is W = (mass + payload) g',
          minimum=0.0, maximum=1000.0, exclusive_minimum=True),
    _spec('airframe.payload_kg', float, 0.0, 'kg',
          'payload carried on this flight, added to the mass in W',
          minimum=0.0, maximum=1000.0),
    _spec('airframe.gravity_mps2', float, 9.80665, 'm/s^2',
          'gravitational acceleration g', minimum=9.7, maximum=9.9),
    _spec('airframe.air_density_kgpm3', float, REQUIRED, 'kg/m^3',
          'air density rho', minimum=0.0, maximum=2.0, exclusive_minimum=True,
          paper_symbol='rho'),
    _spec('airframe.rotor_disc_area_m2', float, REQUIRED, 'm^2',
          'disc area A of one rotor', minimum=0.0, maximum=100.0, exclusive_minimum=True,
          paper_symbol='A'),
    _spec('airframe.rotor_radius_m', float, 0.0, 'm',
          'rotor radius R; cancels out of the multi-rotor models once Omega is expressed '
          'through C_T (kept for reference, 0 = unknown)', minimum=0.0, maximum=10.0,
          paper_symbol='R'),
    _spec('airframe.rotor_solidity', float, REQUIRED, '',
          'rotor solidity s, blade area over disc area', minimum=0.0, maximum=1.0,
          exclusive_minimum=True, paper_symbol='s'),
    _spec('airframe.profile_drag_coefficient', float, REQUIRED, '',
          'blade profile drag coefficient delta', minimum=0.0, maximum=1.0,
          exclusive_minimum=True, paper_symbol='delta'),
    _spec('airframe.induced_power_correction', float, REQUIRED, '',
          'incremental correction factor k of the induced power', minimum=0.0, maximum=2.0,
          paper_symbol='k'),
    _spec('airframe.thrust_coefficient', float, REQUIRED, '',
          'rotor thrust coefficient C_T, T = C_T rho A Omega^2 R^2', minimum=0.0,
          maximum=1.0, exclusive_minimum=True, paper_symbol='C_T'),
    _spec('airframe.hover_induced_velocity_mps', float, 0.0, 'm/s',
          'mean rotor induced velocity in hover v0; 0 derives the per-rotor value '
          'sqrt(W / (2 n rho A)), an explicit value wins', minimum=0.0, maximum=100.0,
          paper_symbol='v0'),
    _spec('airframe.fuselage_flat_plate_area_horizontal_m2', float, REQUIRED, 'm^2',
          'fuselage equivalent flat plate area in horizontal flight, per rotor as in (J)',
          minimum=0.0, maximum=100.0, paper_symbol='S_FP_par'),
    _spec('airframe.fuselage_flat_plate_area_vertical_m2', float, REQUIRED, 'm^2',
          'fuselage equivalent flat plate area in vertical flight, per rotor as in (L)',
          minimum=0.0, maximum=100.0, paper_symbol='S_FP_perp'),
    _spec('airframe.max_forward_speed_mps', float, 15.0, 'm/s',
          'highest forward speed considered for optimal speeds', minimum=0.0,
          maximum=100.0, exclusive_minimum=True),
    _spec('airframe.max_ascent_speed_mps', float, 6.0, 'm/s',
          'highest vertical ascent speed considered for optimal speeds', minimum=0.0,
          maximum=50.0, exclusive_minimum=True),
    _spec('airframe.max_descent_speed_mps', float, 3.0, 'm/s',
          'highest vertical descent speed considered for optimal speeds', minimum=0.0,
          maximum=50.0, exclusive_minimum=True),
    _spec('model.vertical_variant', str, 'continuous', '',
          'paper: equations (C), (N), (O), (A4) as printed, with a jump of '
          'W/2 sqrt(2W/(n rho A)) as the vertical speed leaves 0; continuous: the same '
          'curves less that double-counted induced power; momentum: continuous, with the '
          "descent's W |V| / 2 of (O) signed as momentum theory has it (a slow descent "
          'then costs less than hover, not more)',
          choices=('paper', 'continuous', 'momentum')),
    _spec('model.coefficients', str, 'physical', '',
          'physical: C1..C9 from the airframe parameters (exact map); fitted: the '
          'model.forward/ascent/descent coefficients below, scaled with the weight',
          choices=('physical', 'fitted')),
    _spec('model.reference_weight_n', float, 0.0, 'N',
          'weight W0 at which the fitted coefficients hold; they scale to W = (mass + '
          'payload) g as the closed form says (0 = the airframe weight)', minimum=0.0,
          maximum=1.0e5),
    _spec('model.reference_density_kgpm3', float, 0.0, 'kg/m^3',
          'air density at which the fitted coefficients hold; they scale to the density '
          'flown in (environment.density_source) as the closed form says (0 = '
          'airframe.air_density_kgpm3)', minimum=0.0, maximum=2.0),
    _spec('model.forward.c1', float, 0.0, 'W', 'fitted C1 of (Q): blade profile power',
          minimum=0.0, maximum=1.0e5),
    _spec('model.forward.c2', float, 0.0, 'W s^2/m^2', 'fitted C2 of (Q): profile V^2 term',
          minimum=0.0, maximum=1.0e5),
    _spec('model.forward.c3', float, 0.0, 'W', 'fitted C3 of (Q): induced power in hover',
          minimum=0.0, maximum=1.0e5),
    _spec('model.forward.c4', float, 1.0, 'm^2/s^2', 'fitted C4 of (Q): 2 v0^2',
          minimum=0.0, maximum=1.0e5, exclusive_minimum=True),
    _spec('model.forward.c5', float, 0.0, 'kg/m', 'fitted C5 of (Q): parasite V^3 term',
          minimum=0.0, maximum=1.0e3),
    _spec('model.ascent.c6', float, 0.0, 'W', 'fitted C6 of (R): hover power',
          minimum=0.0, maximum=1.0e5),
    _spec('model.ascent.c7', float, 0.0, 'N', 'fitted C7 of (R): W / 2',
          minimum=0.0, maximum=1.0e5),
    _spec('model.ascent.c8', float, 0.0, 'kg/m', 'fitted C8 of (R): n/4 S_FP_perp rho',
          minimum=0.0, maximum=1.0e3),
    _spec('model.ascent.c9', float, 1.0, 'kg/m', 'fitted C9 of (R): n rho A',
          minimum=0.0, maximum=1.0e3, exclusive_minimum=True),
    _spec('model.descent.c6', float, 0.0, 'W', 'fitted C6 of (S): hover power',
          minimum=0.0, maximum=1.0e5),
    _spec('model.descent.c7', float, 0.0, 'N', 'fitted C7 of (S): W / 2',
          minimum=0.0, maximum=1.0e5),
    _spec('model.descent.c8', float, 0.0, 'kg/m', 'fitted C8 of (S): n/4 S_FP_perp rho',
          minimum=0.0, maximum=1.0e3),
    _spec('model.descent.c9', float, 1.0, 'kg/m', 'fitted C9 of (S): n rho A',
          minimum=0.0, maximum=1.0e3, exclusive_minimum=True),
    _spec('model.kinetic_energy_gain', float, 0.0, '',
          'beyond the paper: add gain x m a.v, the rate of change of kinetic energy, to the '
          'predicted power (a from velocity over model.acceleration_window_s; 0 = off, '
          '1 = the physical rate)', minimum=0.0, maximum=5.0),
    _spec('model.acceleration_window_s', float, 1.0, 's',
          'window of the backward difference that estimates the acceleration',
          minimum=0.05, maximum=10.0),
    _spec('model.power_lead_s', float, 0.0, 's',
          'beyond the paper: advance the predicted power this far along its trend over '
          'model.acceleration_window_s (electrical power leads the velocity estimate: '
          'thrust changes first); 0 = off', minimum=0.0, maximum=5.0),
    _spec('model.thrust_exponent', float, 0.0, '',
          'beyond the paper: power/adapted times (|f| / g) to this power, f the specific '
          'force of the imu input (the thrust per unit mass the rotors carry: the induced '
          'power of (A) with T for W); 0 = off', minimum=0.0, maximum=3.0),
    _spec('model.specific_force_time_constant_s', float, 0.05, 's',
          "time constant of the mean of the imu input's acceleration vector that "
          'model.thrust_exponent reads (0 = the latest sample alone)', minimum=0.0,
          maximum=5.0),
    _spec('liu2017.k1', float, 0.8554, '',
          'Liu 2017 induced power factor k1 (default: the paper, 3DR Solo)', minimum=0.0,
          maximum=100.0),
    _spec('liu2017.k2', float, 0.3051, 'sqrt(kg/m)',
          'Liu 2017 induced velocity factor k2', minimum=0.0, maximum=100.0,
          exclusive_minimum=True),
    _spec('liu2017.c2', float, 0.3177, 'sqrt(m/kg)',
          'Liu 2017 profile power factor c2 (T^1.5 term)', minimum=0.0, maximum=100.0),
    _spec('liu2017.c3', float, 0.0, 'kg/m',
          'Liu 2017 profile power factor c3 ((V cos a)^2 T^0.5 term)', minimum=0.0,
          maximum=100.0),
    _spec('liu2017.c4', float, 0.0296, 'kg/m',
          'Liu 2017 drag factor c4 (parasite power c4 V^3, drag c4 V^2)', minimum=0.0,
          maximum=100.0),
    _spec('liu2017.c5', float, 0.0279, 'kg/m',
          'Liu 2017 body lift factor c5 (lift c5 (V cos a)^2)', minimum=0.0, maximum=100.0),
)

#: Options of the estimator that the node and the replay share (see :mod:`.estimator`).
ESTIMATOR_PARAMETERS: Sequence[ParameterSpec] = (
    _spec('velocity_frame', str, 'enu', '',
          'world frame of the velocity input: enu (mavros velocity_local, ArduPilot) or ned',
          choices=('enu', 'ned'), setting='velocity_frame'),
    _spec('current_sign', str, 'auto', '',
          'battery current convention: auto (discharge is the magnitude, warns once if the '
          'sign contradicts ROS), ros (negative while discharging) or positive_discharge',
          choices=('auto', 'ros', 'positive_discharge'), setting='current_sign'),
    _spec('use_wind', bool, False, '',
          'subtract the wind estimate (the air mass velocity, world frame: topic wind, '
          "mavros's wind_estimation as wind_twist, PX4's fmu/out/wind, a log's wind) so "
          'that the model sees air-relative velocity', setting='use_wind'),
    _spec('sensor_qos_reliability', str, 'best_effort', '',
          'QoS reliability of the velocity, battery and wind subscriptions (depth 5, '
          'qos_profile_sensor_data otherwise); node only, read at start-up',
          choices=('best_effort', 'reliable'), read_only=True, setting='sensor_qos_reliability'),
    _spec('input_profile', str, 'standard', '',
          'what the node listens to: standard (velocity, battery, pose as TwistStamped, '
          'BatteryState, PoseStamped: mavros, ArduPilot DDS) or px4 (px4_msgs over '
          'uXRCE-DDS: fmu/out/vehicle_local_position, fmu/out/battery_status, NED, '
          'microsecond stamps); node only, read at start-up',
          choices=('standard', 'px4'), read_only=True, setting='input_profile'),
    _spec('lifecycle', bool, False, '',
          'run as a managed (lifecycle) node: it starts unconfigured and reads its '
          'parameters at configure, connects its topics there, and publishes only while '
          'active (a lifecycle manager, Nav2-style, drives it); node only, read at start-up',
          read_only=True),
    _spec('px4.velocity_source', str, 'local_position', '',
          'px4 profile: the velocity input, fmu/out/vehicle_local_position (local_position) '
          'or fmu/out/vehicle_odometry (odometry); read at start-up',
          choices=('local_position', 'odometry'), read_only=True,
          setting='px4_velocity_source'),
    _spec('px4.topic_discovery', bool, True, '',
          'px4 profile: also subscribe to the versioned names of the inputs that appear in '
          'the graph (fmu/out/battery_status_v1 and so on, PX4 v1.17 on); false listens to '
          'the names as given (remap them); read at start-up',
          read_only=True, setting='px4_topic_discovery'),
    _spec('px4.battery_stale_timeout_s', float, 3.5, 's',
          'px4 profile: the battery is stale after this long silent, in place of '
          'estimator.stale_timeout_s (PX4 publishes fmu/out/battery_status at 1 Hz, the '
          'rate_limit of its dds_topics.yaml: two lost messages are not a stale battery)',
          minimum=0.0, maximum=3600.0, exclusive_minimum=True,
          setting='px4_battery_stale_timeout_s'),
    _spec('estimator.ratio_time_constant_s', float, 30.0, 's',
          'time constant of the smoothed measured/predicted power ratio, over the time it '
          'learns (until one has passed, the plain mean of its samples)',
          minimum=0.0, maximum=3600.0, exclusive_minimum=True, setting='ratio_time_constant_s'),
    _spec('estimator.endurance_speed_time_constant_s', float, 30.0, 's',
          'the power the time remaining divides by: the level power averaged over the '
          'horizontal speeds of about this long, each weighed by exp(-age / this); 0 = at '
          'the latest speed only', minimum=0.0, maximum=3600.0,
          setting='endurance_speed_time_constant_s'),
    _spec('estimator.ratio_max_vertical_speed_mps', float, 0.5, 'm/s',
          'the ratio learns in level flight only: at vertical speeds up to this',
          minimum=0.0, maximum=100.0, setting='ratio_max_vertical_speed_mps'),
    _spec('estimator.ratio_max_dynamic_fraction', float, 0.03, '',
          'the ratio learns in steady flight only: while the dynamic terms (kinetic '
          'energy, power lead) stay within this fraction of the steady power',
          minimum=0.0, maximum=10.0, setting='ratio_max_dynamic_fraction'),
    _spec('estimator.ratio_min', float, 0.5, '',
          'lowest admitted measured/predicted ratio (the correction is clamped)',
          minimum=0.01, maximum=1.0, setting='ratio_min'),
    _spec('estimator.ratio_max', float, 2.0, '',
          'highest admitted measured/predicted ratio (the correction is clamped)',
          minimum=1.0, maximum=100.0, setting='ratio_max'),
    _spec('estimator.max_speed_mps', float, 60.0, 'm/s',
          'velocity messages faster than this are rejected as absurd',
          minimum=0.0, maximum=1000.0, exclusive_minimum=True, setting='max_speed_mps'),
    _spec('estimator.max_voltage_v', float, 200.0, 'V',
          'battery messages above this voltage are rejected', minimum=0.0, maximum=10000.0,
          exclusive_minimum=True, setting='max_voltage_v'),
    _spec('estimator.max_current_a', float, 1000.0, 'A',
          'battery messages with a larger current magnitude are rejected', minimum=0.0,
          maximum=100000.0, exclusive_minimum=True, setting='max_current_a'),
    _spec('estimator.stale_timeout_s', float, 2.0, 's',
          'an input with no message for this long is stale: diagnostics STALE, endurance '
          'not updated', minimum=0.0, maximum=3600.0, exclusive_minimum=True,
          setting='stale_timeout_s'),
    _spec('diagnostics.rate_hz', float, 1.0, 'Hz',
          'rate of the /diagnostics status', minimum=0.0, maximum=100.0,
          exclusive_minimum=True, setting='diagnostics_rate_hz'),
    _spec('diagnostics.residual_warn_fraction', float, 0.3, '',
          'WARN when |measured - predicted| exceeds this fraction of predicted power',
          minimum=0.0, maximum=100.0, exclusive_minimum=True, setting='residual_warn_fraction'),
    _spec('diagnostics.time_remaining_warn_s', float, 180.0, 's',
          'WARN when the remaining flight time falls below this', minimum=0.0,
          maximum=1.0e6, setting='time_remaining_warn_s'),
    _spec('diagnostics.return_margin_warn_wh', float, 5.0, 'Wh',
          "WARN when the usable energy less the return energy's bound falls below this "
          '(ERROR below 0: return now)', minimum=0.0, maximum=1.0e6,
          setting='return_margin_warn_wh'),
)

#: The airframe's mission flying (how its autopilot flies a plan) and the plan's energy
#: error model; ``uav-power fit`` estimates them from the flights (docs/missions.md).
MISSION_PARAMETERS: Sequence[ParameterSpec] = (
    _spec('mission.default_speed_mps', float, 5.0, 'm/s',
          'horizontal speed of the legs of a plan that sets none (QGroundControl hoverSpeed '
          'and change-speed items override it)', minimum=0.0, maximum=100.0,
          exclusive_minimum=True),
    _spec('mission.speed_fraction', float, 1.0, '',
          'the cruise speed flown over the one commanded (a wind-free, long leg)',
          minimum=0.1, maximum=2.0),
    _spec('mission.cruise_speed_limit_mps', float, 0.0, 'm/s',
          'the fastest horizontal speed the airframe holds along a leg through the wind of '
          'its days: a leg (or return) commanded faster flies at this (0 = no limit)',
          minimum=0.0, maximum=100.0),
    _spec('mission.air_speed_limit_mps', float, 0.0, 'm/s',
          "the fastest the airframe flies through the air (its tilt's limit): in a plan's "
          'steady wind (plan --wind) a leg flies over the ground no faster than keeps it '
          'within this through the air, slower against the wind and across it (0 = none; '
          'not fitted)', minimum=0.0, maximum=100.0),
    _spec('mission.climb_speed_mps', float, 3.0, 'm/s',
          'climb speed of take-offs and climbing legs (PX4 MPC_Z_V_AUTO_UP)', minimum=0.0,
          maximum=50.0, exclusive_minimum=True),
    _spec('mission.descent_speed_mps', float, 1.5, 'm/s',
          'descent speed of landings (above mission.land_slow_height_m) and descending '
          'legs (PX4 MPC_Z_V_AUTO_DN)', minimum=0.0, maximum=50.0, exclusive_minimum=True),
    _spec('mission.land_speed_mps', float, 0.7, 'm/s',
          'descent speed of a landing below mission.land_slow_height_m (PX4 MPC_LAND_SPEED)',
          minimum=0.0, maximum=50.0, exclusive_minimum=True),
    _spec('mission.land_slow_height_m', float, 5.0, 'm',
          'height above home where a landing slows to mission.land_speed_mps (PX4 '
          'MPC_LAND_ALT2)', minimum=0.0, maximum=1000.0),
    _spec('mission.land_slow_time_s', float, 0.0, 's',
          'in flight, how long the final landing lasts from the moment its descent slows '
          'below halfway between mission.descent_speed_mps and mission.land_speed_mps to '
          'touchdown: from then on the landing is timed by this clock, blended with the '
          "height by mission.land_clock_weight (the pose's height drifts by metres while "
          'the vehicle slows at a height of its own estimate; 0 = off: the height alone)',
          minimum=0.0, maximum=600.0),
    _spec('mission.land_clock_weight', float, 1.0, '',
          "the landing clock's share of the landing's time left once it runs "
          "(mission.land_slow_time_s); the rest is the height's, over "
          'mission.land_speed_mps (1 = the clock alone)', minimum=0.0, maximum=1.0),
    _spec('mission.plan_frame_height', bool, True, '',
          "in flight with a mission, read the pose's height in the plan's frame: less its "
          "mean offset from the level legs' heights, flown level (the vehicle flies and "
          "lands by its own altitude; the pose's drifts by metres); uav-power fit times "
          'the final descents from their heights in that frame too'),
    _spec('mission.horizontal_acceleration_mps2', float, 3.0, 'm/s^2',
          'horizontal acceleration and deceleration of mission legs (PX4 MPC_ACC_HOR)',
          minimum=0.0, maximum=100.0, exclusive_minimum=True),
    _spec('mission.vertical_acceleration_mps2', float, 3.0, 'm/s^2',
          'vertical acceleration and deceleration of take-offs, landings and legs',
          minimum=0.0, maximum=100.0, exclusive_minimum=True),
    _spec('mission.stop_time_s', float, 0.0, 's',
          'how much longer each horizontal leg takes, rest to rest, than its trapezoid at '
          'mission.horizontal_acceleration_mps2 (the autopilot turns towards the leg, eases '
          'into and out of its ramps, PX4 MPC_JERK_AUTO, and settles): flown at rest where '
          'the leg starts', minimum=0.0, maximum=600.0),
    _spec('mission.return_speed_mps', float, 0.0, 'm/s',
          "horizontal speed of the return home (0 = the model's best-range speed)",
          minimum=0.0, maximum=100.0),
    _spec('mission.return_altitude_m', float, 0.0, 'm',
          'the return home climbs first to this height above home when lower (0 = it flies '
          'at the height it has; PX4 RTL_RETURN_ALT)', minimum=0.0, maximum=10000.0),
    _spec('mission.energy_error_mean', float, 0.0, '',
          "mean of measured over planned energy, less 1, on the fitting flights: the plan's "
          'expected energy is the simulated one times 1 + this', minimum=-0.9, maximum=10.0),
    _spec('mission.energy_error_p95', float, 0.15, '',
          '95th percentile of measured over planned energy, less 1, on the fitting '
          'flights: the bound is the simulated energy times 1 + this (unfitted: a '
          'generous guess)', minimum=-0.9, maximum=10.0),
    _spec('mission.limited_error_mean', float, 0.0, '',
          'the same mean for the plans with a leg commanded faster than '
          'mission.cruise_speed_limit_mps (the fitting flights that flew at the limit, when '
          'there are enough of them): their expected energy is the simulated one times 1 + '
          'this', minimum=-0.9, maximum=10.0),
    _spec('mission.limited_error_p95', float, 0.15, '',
          'their 95th percentile: their bound is the simulated energy times 1 + this',
          minimum=-0.9, maximum=10.0),
    _spec('mission.return_error_mean', float, 0.0, '',
          'mean of measured over simulated energy, less 1, of the final descents of the '
          'fitting flights: the return energy is the simulated one times 1 + this',
          minimum=-0.9, maximum=10.0),
    _spec('mission.return_error_p95', float, 0.15, '',
          "its 95th percentile: the return energy's bound, which the return margin uses",
          minimum=-0.9, maximum=10.0),
    _spec('mission.evidence_fraction', float, 0.0, '',
          'in flight, the energy the mission has used so far against the plan weighs as '
          'much as the error model once the plan has used this fraction of its energy '
          '(0 = off: the error model alone)', minimum=0.0, maximum=100.0),
    _spec('mission.plan_file', str, '', '',
          'node: the mission plan (QGroundControl .plan, or a waypoint CSV or YAML) it '
          'follows, reloaded when the parameter changes; empty = none (or the topic '
          'mission/path)'),
)

#: The air the vehicle flies in: where the density of the models comes from.
ENVIRONMENT_PARAMETERS: Sequence[ParameterSpec] = (
    _spec('environment.density_source', str, 'auto', '',
          'the air density of the models: auto (the static_pressure and temperature topics '
          'while both are fresh, else airframe.air_density_kgpm3), environment (from '
          'environment.temperature_c with environment.pressure_pa or '
          'environment.elevation_m) or airframe (airframe.air_density_kgpm3)',
          choices=('auto', 'environment', 'airframe')),
    _spec('environment.temperature_c', float, 15.0, 'degC',
          'outside air temperature (environment.density_source environment)',
          minimum=-90.0, maximum=70.0),
    _spec('environment.pressure_pa', float, 0.0, 'Pa',
          'static air pressure (0 = the standard atmosphere at environment.elevation_m)',
          minimum=0.0, maximum=120000.0),
    _spec('environment.elevation_m', float, 0.0, 'm',
          'elevation above mean sea level of the flight, for the standard pressure',
          minimum=-500.0, maximum=11000.0),
)

#: In-flight learning of the airframe (:mod:`.learning`): the switch, the files, and the
#: learned state, which a base file holds as its prior and a learned file as its result.
LEARNING_PARAMETERS: Sequence[ParameterSpec] = (
    _spec('learning.enabled', bool, True, '',
          'learn the airframe in flight (hover scale, forward term, climb and descent '
          'scales); the endurance and mission estimates then use the learned model, not '
          'the ratio'),
    _spec('learning.initial_file', str, '', '',
          'node: start from the learned state of this parameter file (one the node wrote); '
          'empty = the values below; read at start-up', read_only=True),
    _spec('learning.output_file', str, '', '',
          'node: where the learned file is written at shutdown and on ~/save_learned '
          '(empty = not written); refused when it names an input (a flight, a parameter '
          'file, the plan) or another output, or cannot be written'),
    _spec('learning.hover_power_scale', float, 1.0, '',
          "learned scale of the rotor power (C1, C2, C3 of (Q), C6 of (R), (S)): the model's "
          'hover power times this is the hover power', minimum=0.1, maximum=10.0,
          exclusive_minimum=True, read_only=True),
    _spec('learning.hover_power_scale_sd', float, 0.3, '',
          'its standard deviation: the prior of the learning (a base file) or what is left '
          'of the uncertainty (a learned file)', minimum=0.0, maximum=10.0,
          exclusive_minimum=True, read_only=True),
    _spec('learning.forward_power_offset', float, 0.0, '',
          'learned extra power of level flight at 10 m/s as a fraction of the hover power, '
          'growing with the square of the speed (added to C2 of (Q))', minimum=-1.0,
          maximum=10.0, read_only=True),
    _spec('learning.forward_power_offset_sd', float, 0.3, '',
          'its standard deviation', minimum=0.0, maximum=10.0, exclusive_minimum=True,
          read_only=True),
    _spec('learning.climb_power_scale', float, 1.0, '',
          'learned scale of the power of climbs beyond hover (C7, C8, C9 of (R))',
          minimum=0.1, maximum=10.0, exclusive_minimum=True, read_only=True),
    _spec('learning.climb_power_scale_sd', float, 0.3, '',
          'its standard deviation', minimum=0.0, maximum=10.0, exclusive_minimum=True,
          read_only=True),
    _spec('learning.descent_power_scale', float, 1.0, '',
          'learned scale of the power of descents beyond hover (C7, C8, C9 of (S)), taught '
          'by vertical descents alone (near 0: a descent costs what hover costs)',
          minimum=0.0, maximum=10.0, exclusive_minimum=True, read_only=True),
    _spec('learning.descent_power_scale_sd', float, 1.0, '',
          "its standard deviation (wider than the others': momentum theory serves a rotor in "
          'its own wake least)', minimum=0.0, maximum=10.0, exclusive_minimum=True,
          read_only=True),
    _spec('learning.power_noise_fraction', float, 0.15, '',
          "standard deviation of one second's mean measured power about the learned model, "
          'as a fraction of the hover power (how much one second teaches)', minimum=0.0,
          maximum=10.0, exclusive_minimum=True),
    _spec('learning.max_dynamic_fraction', float, 0.3, '',
          'the learner learns while the dynamic terms (kinetic energy, power lead), which it '
          'takes off the measured power, stay within this fraction of the steady power '
          '(the ratio keeps estimator.ratio_max_dynamic_fraction)', minimum=0.0,
          maximum=10.0),
    _spec('learning.flight_to_flight_fraction', float, 0.0, '',
          'share of the prior variance that is the spread from one flight to the next, not '
          'uncertainty about the airframe: a flight started from a learned file keeps only '
          'what it says of the airframe (0 = where the last flight ended; 1 = afresh; a fit '
          'writes 1 - 1 / its flights)', minimum=0.0, maximum=1.0),
    _spec('learning.drift_per_hour', float, 0.05, '',
          'how far the airframe may drift in an hour of flight (battery, air, wear): the '
          'standard deviation each learned value gains per square-root hour, at most its '
          'prior', minimum=0.0, maximum=10.0),
    _spec('learning.wind_sd_mps', float, 0.0, 'm/s',
          'learn the horizontal wind in flight from how the power changes with the heading '
          'and the speed (wind/estimated, replay wind_east_mps and wind_north_mps): the '
          'prior standard deviation of each component about calm; 0 = not learned',
          minimum=0.0, maximum=30.0),
    _spec('learning.wind_drift_mps_per_min', float, 0.5, 'm/s',
          'how far the learned wind may change in a minute: the standard deviation each '
          'component gains per square-root minute, at most its prior', minimum=0.0,
          maximum=30.0),
    _spec('learning.wind_publish_sd_mps', float, 1.5, 'm/s',
          'the learned wind is published (else NaN) once the standard deviation of each '
          'component is below this', minimum=0.01, maximum=30.0),
    _spec('learning.samples', int, 0, '',
          'battery samples the learned state was learned from (a learned file)',
          minimum=0, maximum=2 ** 62, read_only=True),
    _spec('learning.learned_on', str, '', '',
          'UTC date and time the learned state was written (a learned file)',
          read_only=True),
)

#: Every parameter: the models', the missions' and the estimator's.
ALL_PARAMETERS: Sequence[ParameterSpec] = (tuple(PARAMETERS) + tuple(ENVIRONMENT_PARAMETERS)
                                           + tuple(LEARNING_PARAMETERS)
                                           + tuple(MISSION_PARAMETERS)
                                           + tuple(ESTIMATOR_PARAMETERS)
                                           + tuple(BATTERY_PARAMETERS))

#: The table keyed by name.
PARAMETERS_BY_NAME: Mapping[str, ParameterSpec] = {p.name: p for p in ALL_PARAMETERS}


def default_of(name: str) -> Any:
    """Return the table's default of a parameter (the one home of every default)."""
    return PARAMETERS_BY_NAME[name].default
