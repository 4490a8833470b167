# DJI Matrice 100, fitted on the CMU data set (Rodrigues et al., Sci. Data 8, 155,
# 2021; doi:10.1184/R1/12683453, CC BY 4.0) by evaluation/cmu_m100.py:
# 146 flights, 123044 samples above 7 m; generic 3-D fit (B5) with the
# kinetic-energy term, the power lead, the thrust exponent and the learning's
# settings chosen on the fitting flights. The physical parameters and their
# sources come from config/dji_matrice100_base.yaml.
# battery.*: the pack's circuit, fitted on the fitting flights' voltage, current
# and the flight sheet's charges (evaluation/battery_days.py). mission.*: how it
# flies its missions and the plans' error model, fitted on the same flights by
# evaluation/mission_energy.py --write-config.
# Each key: meaning [unit] (default).
/**:
  ros__parameters:
    airframe:
      # number of rotors n; the paper covers even counts only (an odd count warns)
      # (required). M100: quadcopter.
      rotors: 4
      # take-off mass without payload; the weight is W = (mass + payload) g [kg] (required).
      # Source: take-off mass of the CMU vehicle with TB47D pack, as refitted by Choudhry et
      # al. (data set README); the DJI spec gives 2.355 kg for the bare M100 with TB47D.
      mass_kg: 3.71
      # payload carried on this flight, added to the mass in W [kg] (0.0).
      payload_kg: 0.0
      # gravitational acceleration g [m/s^2] (9.80665).
      gravity_mps2: 9.80665
      # air density rho [kg/m^3] (required). Estimated: Pittsburgh, about 300 m above sea
      # level, 10 to 25 C.
      air_density_kgpm3: 1.2
      # disc area A of one rotor [m^2] (required). Source: DJI 1345 propellers, 13 in
      # diameter: pi 0.1651^2.
      rotor_disc_area_m2: 0.0856
      # rotor radius R; cancels out of the multi-rotor models once Omega is expressed
      # through C_T (kept for reference, 0 = unknown) [m] (0.0). Source: DJI 1345 propellers
      # (13 in).
      rotor_radius_m: 0.1651
      # rotor solidity s, blade area over disc area (required). Estimated (two blades of
      # about 3 cm chord).
      rotor_solidity: 0.06
      # blade profile drag coefficient delta (required). Estimated (typical small-rotor
      # value).
      profile_drag_coefficient: 0.012
      # incremental correction factor k of the induced power (required). Estimated (typical
      # value).
      induced_power_correction: 0.1
      # rotor thrust coefficient C_T, T = C_T rho A Omega^2 R^2 (required). Estimated; only
      # a starting point for the fit.
      thrust_coefficient: 0.012
      # mean rotor induced velocity in hover v0; 0 derives the per-rotor value sqrt(W / (2 n
      # rho A)), an explicit value wins [m/s] (0.0).
      hover_induced_velocity_mps: 0.0
      # fuselage equivalent flat plate area in horizontal flight, per rotor as in (J) [m^2]
      # (required). Estimated; only a starting point for the fit.
      fuselage_flat_plate_area_horizontal_m2: 0.02
      # fuselage equivalent flat plate area in vertical flight, per rotor as in (L) [m^2]
      # (required). Estimated; only a starting point for the fit.
      fuselage_flat_plate_area_vertical_m2: 0.05
      # highest forward speed considered for optimal speeds [m/s] (15.0). Source: DJI spec,
      # 17 m/s in GPS mode.
      max_forward_speed_mps: 17.0
      # highest vertical ascent speed considered for optimal speeds [m/s] (6.0). Source: DJI
      # spec, 5 m/s.
      max_ascent_speed_mps: 5.0
      # highest vertical descent speed considered for optimal speeds [m/s] (3.0). Source:
      # DJI spec, 4 m/s.
      max_descent_speed_mps: 4.0
    model:
      # paper: equations (C), (N), (O), (A4) as printed, with a jump of W/2 sqrt(2W/(n rho
      # A)) as the vertical speed leaves 0; continuous: the same curves less that
      # double-counted induced power; momentum: continuous, with the descent's W |V| / 2 of
      # (O) signed as momentum theory has it (a slow descent then costs less than hover, not
      # more) ('continuous').
      vertical_variant: "continuous"
      # physical: C1..C9 from the airframe parameters (exact map); fitted: the
      # model.forward/ascent/descent coefficients below, scaled with the weight
      # ('physical').
      coefficients: "fitted"
      # weight W0 at which the fitted coefficients hold; they scale to W = (mass + payload)
      # g as the closed form says (0 = the airframe weight) [N] (0.0).
      reference_weight_n: 36.3826715
      # air density at which the fitted coefficients hold; they scale to the density flown
      # in (environment.density_source) as the closed form says (0 =
      # airframe.air_density_kgpm3) [kg/m^3] (0.0). The density of the fit
      # (airframe.air_density_kgpm3 of the base file).
      reference_density_kgpm3: 1.2
      # beyond the paper: add gain x m a.v, the rate of change of kinetic energy, to the
      # predicted power (a from velocity over model.acceleration_window_s; 0 = off, 1 = the
      # physical rate) (0.0). Physical: the rate itself, not fitted (what the fit of
      # config/dji_matrice100.yaml also uses).
      kinetic_energy_gain: 1.0
      # window of the backward difference that estimates the acceleration [s] (1.0).
      acceleration_window_s: 0.5
      # beyond the paper: advance the predicted power this far along its trend over
      # model.acceleration_window_s (electrical power leads the velocity estimate: thrust
      # changes first); 0 = off [s] (0.0).
      power_lead_s: 0.5
      # beyond the paper: power/adapted times (|f| / g) to this power, f the specific force
      # of the imu input (the thrust per unit mass the rotors carry: the induced power of
      # (A) with T for W); 0 = off (0.0).
      thrust_exponent: 1.0
      # time constant of the mean of the imu input's acceleration vector that
      # model.thrust_exponent reads (0 = the latest sample alone) [s] (0.05).
      specific_force_time_constant_s: 0.05
      forward:
        # fitted C1 of (Q): blade profile power [W] (0.0).
        c1: 9.685807854024724e-06
        # fitted C2 of (Q): profile V^2 term [W s^2/m^2] (0.0).
        c2: 1.4048302036116105
        # fitted C3 of (Q): induced power in hover [W] (0.0).
        c3: 469.6521896111494
        # fitted C4 of (Q): 2 v0^2 [m^2/s^2] (1.0).
        c4: 123.56123151762701
        # fitted C5 of (Q): parasite V^3 term [kg/m] (0.0).
        c5: 4.181428794600681e-23
      ascent:
        # fitted C6 of (R): hover power [W] (0.0).
        c6: 469.6521992969573
        # fitted C7 of (R): W / 2 [N] (0.0).
        c7: 4.547833937500001
        # fitted C8 of (R): n/4 S_FP_perp rho [kg/m] (0.0).
        c8: 0.6716206348164814
        # fitted C9 of (R): n rho A [kg/m] (1.0).
        c9: 0.762758714100165
      descent:
        # fitted C6 of (S): hover power [W] (0.0).
        c6: 469.6521992969573
        # fitted C7 of (S): W / 2 [N] (0.0).
        c7: 4.547833937500001
        # fitted C8 of (S): n/4 S_FP_perp rho [kg/m] (0.0).
        c8: 0.6716206348164814
        # fitted C9 of (S): n rho A [kg/m] (1.0).
        c9: 0.762758714100165
    liu2017:
      # Liu 2017 induced power factor k1 (default: the paper, 3DR Solo) (0.8554).
      k1: 0.9779478159878032
      # Liu 2017 induced velocity factor k2 [sqrt(kg/m)] (0.3051).
      k2: 5.076904368623952
      # Liu 2017 profile power factor c2 (T^1.5 term) [sqrt(m/kg)] (0.3177).
      c2: 1.9794864096135245
      # Liu 2017 profile power factor c3 ((V cos a)^2 T^0.5 term) [kg/m] (0.0).
      c3: 0.00023056658987933852
      # Liu 2017 drag factor c4 (parasite power c4 V^3, drag c4 V^2) [kg/m] (0.0296).
      c4: 0.06366738689392602
      # Liu 2017 body lift factor c5 (lift c5 (V cos a)^2) [kg/m] (0.0279).
      c5: 0.04840528315891446
    environment:
      # the air density of the models: auto (the static_pressure and temperature topics
      # while both are fresh, else airframe.air_density_kgpm3), environment (from
      # environment.temperature_c with environment.pressure_pa or environment.elevation_m)
      # or airframe (airframe.air_density_kgpm3) ('auto').
      density_source: "auto"
      # outside air temperature (environment.density_source environment) [degC] (15.0).
      temperature_c: 15.0
      # static air pressure (0 = the standard atmosphere at environment.elevation_m) [Pa]
      # (0.0).
      pressure_pa: 0.0
      # elevation above mean sea level of the flight, for the standard pressure [m] (0.0).
      elevation_m: 0.0
    learning:
      # learn the airframe in flight (hover scale, forward term, climb and descent scales);
      # the endurance and mission estimates then use the learned model, not the ratio
      # (True).
      enabled: true
      # node: start from the learned state of this parameter file (one the node wrote);
      # empty = the values below; read at start-up ('').
      initial_file: ""
      # node: where the learned file is written at shutdown and on ~/save_learned (empty =
      # not written); refused when it names an input (a flight, a parameter file, the plan)
      # or another output, or cannot be written ('').
      output_file: ""
      # learned scale of the rotor power (C1, C2, C3 of (Q), C6 of (R), (S)): the model's
      # hover power times this is the hover power (1.0).
      hover_power_scale: 1.0
      # its standard deviation: the prior of the learning (a base file) or what is left of
      # the uncertainty (a learned file) (0.3). The spread of the fitting flights about the
      # fitted model (uav-power fit's rule, fit_job.learning_prior; evaluation/cmu_m100.py
      # --write-config writes it).
      hover_power_scale_sd: 0.0332
      # learned extra power of level flight at 10 m/s as a fraction of the hover power,
      # growing with the square of the speed (added to C2 of (Q)) (0.0).
      forward_power_offset: 0.0
      # its standard deviation (0.3). The spread of the fitting flights about the fitted
      # model (uav-power fit's rule, fit_job.learning_prior; evaluation/cmu_m100.py
      # --write-config writes it).
      forward_power_offset_sd: 0.0381
      # learned scale of the power of climbs beyond hover (C7, C8, C9 of (R)) (1.0).
      climb_power_scale: 1.0
      # its standard deviation (0.3). The spread of the fitting flights about the fitted
      # model (uav-power fit's rule, fit_job.learning_prior; evaluation/cmu_m100.py
      # --write-config writes it).
      climb_power_scale_sd: 0.283
      # learned scale of the power of descents beyond hover (C7, C8, C9 of (S)), taught by
      # vertical descents alone (near 0: a descent costs what hover costs) (1.0).
      descent_power_scale: 1.0
      # its standard deviation (wider than the others': momentum theory serves a rotor in
      # its own wake least) (1.0). The spread of the fitting flights about the fitted model
      # (uav-power fit's rule, fit_job.learning_prior; evaluation/cmu_m100.py --write-config
      # writes it).
      descent_power_scale_sd: 2.31
      # standard deviation of one second's mean measured power about the learned model, as a
      # fraction of the hover power (how much one second teaches) (0.15). Chosen by replay
      # on every second fitting flight, as uav-power fit --choose's learning stage
      # (evaluation/cmu_m100.py).
      power_noise_fraction: 0.15
      # the learner learns while the dynamic terms (kinetic energy, power lead), which it
      # takes off the measured power, stay within this fraction of the steady power (the
      # ratio keeps estimator.ratio_max_dynamic_fraction) (0.3).
      max_dynamic_fraction: 0.3
      # share of the prior variance that is the spread from one flight to the next, not
      # uncertainty about the airframe: a flight started from a learned file keeps only what
      # it says of the airframe (0 = where the last flight ended; 1 = afresh; a fit writes 1
      # - 1 / its flights) (0.0). 1 - 1/69: the fewest fitting flights a value's spread was
      # told from (uav-power fit's rule, fit_job.learning_prior).
      flight_to_flight_fraction: 0.9855
      # how far the airframe may drift in an hour of flight (battery, air, wear): the
      # standard deviation each learned value gains per square-root hour, at most its prior
      # (0.05).
      drift_per_hour: 0.05
      # learn the horizontal wind in flight from how the power changes with the heading and
      # the speed (wind/estimated, replay wind_east_mps and wind_north_mps): the prior
      # standard deviation of each component about calm; 0 = not learned [m/s] (0.0).
      wind_sd_mps: 0.0
      # how far the learned wind may change in a minute: the standard deviation each
      # component gains per square-root minute, at most its prior [m/s] (0.5).
      wind_drift_mps_per_min: 0.5
      # the learned wind is published (else NaN) once the standard deviation of each
      # component is below this [m/s] (1.5).
      wind_publish_sd_mps: 1.5
      # battery samples the learned state was learned from (a learned file) (0).
      samples: 0
      # UTC date and time the learned state was written (a learned file) ('').
      learned_on: ""
    mission:
      # horizontal speed of the legs of a plan that sets none (QGroundControl hoverSpeed and
      # change-speed items override it) [m/s] (5.0).
      default_speed_mps: 5.0
      # the cruise speed flown over the one commanded (a wind-free, long leg) (1.0).
      speed_fraction: 1.0137529361897295
      # the fastest horizontal speed the airframe holds along a leg through the wind of its
      # days: a leg (or return) commanded faster flies at this (0 = no limit) [m/s] (0.0).
      cruise_speed_limit_mps: 12.043384881933987
      # the fastest the airframe flies through the air (its tilt's limit): in a plan's
      # steady wind (plan --wind) a leg flies over the ground no faster than keeps it within
      # this through the air, slower against the wind and across it (0 = none; not fitted)
      # [m/s] (0.0).
      air_speed_limit_mps: 0.0
      # climb speed of take-offs and climbing legs (PX4 MPC_Z_V_AUTO_UP) [m/s] (3.0).
      climb_speed_mps: 3.002546540128833
      # descent speed of landings (above mission.land_slow_height_m) and descending legs
      # (PX4 MPC_Z_V_AUTO_DN) [m/s] (1.5).
      descent_speed_mps: 2.7997623239226925
      # descent speed of a landing below mission.land_slow_height_m (PX4 MPC_LAND_SPEED)
      # [m/s] (0.7).
      land_speed_mps: 1.085005377368364
      # height above home where a landing slows to mission.land_speed_mps (PX4
      # MPC_LAND_ALT2) [m] (5.0).
      land_slow_height_m: 25.1365298944216
      # in flight, how long the final landing lasts from the moment its descent slows below
      # halfway between mission.descent_speed_mps and mission.land_speed_mps to touchdown:
      # from then on the landing is timed by this clock, blended with the height by
      # mission.land_clock_weight (the pose's height drifts by metres while the vehicle
      # slows at a height of its own estimate; 0 = off: the height alone) [s] (0.0).
      land_slow_time_s: 23.300000190734863
      # the landing clock's share of the landing's time left once it runs
      # (mission.land_slow_time_s); the rest is the height's, over mission.land_speed_mps (1
      # = the clock alone) (1.0).
      land_clock_weight: 0.6348790939579636
      # in flight with a mission, read the pose's height in the plan's frame: less its mean
      # offset from the level legs' heights, flown level (the vehicle flies and lands by its
      # own altitude; the pose's drifts by metres); uav-power fit times the final descents
      # from their heights in that frame too (True).
      plan_frame_height: true
      # horizontal acceleration and deceleration of mission legs (PX4 MPC_ACC_HOR) [m/s^2]
      # (3.0).
      horizontal_acceleration_mps2: 2.208672043913539
      # vertical acceleration and deceleration of take-offs, landings and legs [m/s^2]
      # (3.0).
      vertical_acceleration_mps2: 2.186223976294696
      # how much longer each horizontal leg takes, rest to rest, than its trapezoid at
      # mission.horizontal_acceleration_mps2 (the autopilot turns towards the leg, eases
      # into and out of its ramps, PX4 MPC_JERK_AUTO, and settles): flown at rest where the
      # leg starts [s] (0.0).
      stop_time_s: 1.02670417955032
      # horizontal speed of the return home (0 = the model's best-range speed) [m/s] (0.0).
      return_speed_mps: 0.0
      # the return home climbs first to this height above home when lower (0 = it flies at
      # the height it has; PX4 RTL_RETURN_ALT) [m] (0.0).
      return_altitude_m: 0.0
      # mean of measured over planned energy, less 1, on the fitting flights: the plan's
      # expected energy is the simulated one times 1 + this (0.0).
      energy_error_mean: 0.010704549357891993
      # 95th percentile of measured over planned energy, less 1, on the fitting flights: the
      # bound is the simulated energy times 1 + this (unfitted: a generous guess) (0.15).
      energy_error_p95: 0.05710946586226271
      # the same mean for the plans with a leg commanded faster than
      # mission.cruise_speed_limit_mps (the fitting flights that flew at the limit, when
      # there are enough of them): their expected energy is the simulated one times 1 + this
      # (0.0).
      limited_error_mean: 0.03505823905590445
      # their 95th percentile: their bound is the simulated energy times 1 + this (0.15).
      limited_error_p95: 0.1343283077286157
      # mean of measured over simulated energy, less 1, of the final descents of the fitting
      # flights: the return energy is the simulated one times 1 + this (0.0).
      return_error_mean: -0.012121976301859643
      # its 95th percentile: the return energy's bound, which the return margin uses (0.15).
      return_error_p95: 0.07877695516383085
      # in flight, the energy the mission has used so far against the plan weighs as much as
      # the error model once the plan has used this fraction of its energy (0 = off: the
      # error model alone) (0.0).
      evidence_fraction: 0.0
      # node: the mission plan (QGroundControl .plan, or a waypoint CSV or YAML) it follows,
      # reloaded when the parameter changes; empty = none (or the topic mission/path) ('').
      plan_file: ""
    # world frame of the velocity input: enu (mavros velocity_local, ArduPilot) or ned
    # ('enu').
    velocity_frame: "enu"
    # battery current convention: auto (discharge is the magnitude, warns once if the sign
    # contradicts ROS), ros (negative while discharging) or positive_discharge ('auto').
    current_sign: "auto"
    # subtract the wind estimate (the air mass velocity, world frame: topic wind, mavros's
    # wind_estimation as wind_twist, PX4's fmu/out/wind, a log's wind) so that the model
    # sees air-relative velocity (False).
    use_wind: false
    # QoS reliability of the velocity, battery and wind subscriptions (depth 5,
    # qos_profile_sensor_data otherwise); node only, read at start-up ('best_effort').
    sensor_qos_reliability: "best_effort"
    # what the node listens to: standard (velocity, battery, pose as TwistStamped,
    # BatteryState, PoseStamped: mavros, ArduPilot DDS) or px4 (px4_msgs over uXRCE-DDS:
    # fmu/out/vehicle_local_position, fmu/out/battery_status, NED, microsecond stamps); node
    # only, read at start-up ('standard').
    input_profile: "standard"
    # run as a managed (lifecycle) node: it starts unconfigured and reads its parameters at
    # configure, connects its topics there, and publishes only while active (a lifecycle
    # manager, Nav2-style, drives it); node only, read at start-up (False).
    lifecycle: false
    px4:
      # px4 profile: the velocity input, fmu/out/vehicle_local_position (local_position) or
      # fmu/out/vehicle_odometry (odometry); read at start-up ('local_position').
      velocity_source: "local_position"
      # px4 profile: also subscribe to the versioned names of the inputs that appear in the
      # graph (fmu/out/battery_status_v1 and so on, PX4 v1.17 on); false listens to the
      # names as given (remap them); read at start-up (True).
      topic_discovery: true
      # px4 profile: the battery is stale after this long silent, in place of
      # estimator.stale_timeout_s (PX4 publishes fmu/out/battery_status at 1 Hz, the
      # rate_limit of its dds_topics.yaml: two lost messages are not a stale battery) [s]
      # (3.5).
      battery_stale_timeout_s: 3.5
    estimator:
      # time constant of the smoothed measured/predicted power ratio, over the time it
      # learns (until one has passed, the plain mean of its samples) [s] (30.0).
      ratio_time_constant_s: 30.0
      # the power the time remaining divides by: the level power averaged over the
      # horizontal speeds of about this long, each weighed by exp(-age / this); 0 = at the
      # latest speed only [s] (30.0).
      endurance_speed_time_constant_s: 30.0
      # the ratio learns in level flight only: at vertical speeds up to this [m/s] (0.5).
      ratio_max_vertical_speed_mps: 0.5
      # the ratio learns in steady flight only: while the dynamic terms (kinetic energy,
      # power lead) stay within this fraction of the steady power (0.03).
      ratio_max_dynamic_fraction: 0.03
      # lowest admitted measured/predicted ratio (the correction is clamped) (0.5). Pinned
      # at 1 with the other bound: on the fitting flights the fitted model alone predicts
      # the consumption better than with the ratio (evaluation/px4_comparison.py).
      ratio_min: 1.0
      # highest admitted measured/predicted ratio (the correction is clamped) (2.0). Pinned
      # at 1 with the other bound: on the fitting flights the fitted model alone predicts
      # the consumption better than with the ratio (evaluation/px4_comparison.py).
      ratio_max: 1.0
      # velocity messages faster than this are rejected as absurd [m/s] (60.0).
      max_speed_mps: 60.0
      # battery messages above this voltage are rejected [V] (200.0).
      max_voltage_v: 200.0
      # battery messages with a larger current magnitude are rejected [A] (1000.0).
      max_current_a: 1000.0
      # an input with no message for this long is stale: diagnostics STALE, endurance not
      # updated [s] (2.0).
      stale_timeout_s: 2.0
    diagnostics:
      # rate of the /diagnostics status [Hz] (1.0).
      rate_hz: 1.0
      # WARN when |measured - predicted| exceeds this fraction of predicted power (0.3).
      residual_warn_fraction: 0.3
      # WARN when the remaining flight time falls below this [s] (180.0).
      time_remaining_warn_s: 180.0
      # WARN when the usable energy less the return energy's bound falls below this (ERROR
      # below 0: return now) [Wh] (5.0).
      return_margin_warn_wh: 5.0
    battery:
      # energy of the full battery; used with percentage when the message has no capacity,
      # and for counting when it has neither charge nor percentage (0 = unknown) [Wh] (0.0).
      # Source: DJI TB47D, 4500 mAh, 99.9 Wh.
      energy_wh: 99.9
      # nominal pack voltage, to turn capacity (Ah) into energy (0 = the measured voltage)
      # [V] (0.0). Source: DJI TB47D, 22.2 V (6S).
      nominal_voltage_v: 22.2
      # the reserve rule (battery.cells 0, or no voltage): fraction of the full battery
      # energy kept in reserve, not counted as usable (0.2).
      reserve_fraction: 0.2
      # state of charge at start when energy is counted by integrating measured power (1.0).
      initial_state_of_charge: 1.0
      # cells in series; above 0 (with a capacity) the usable energy follows the cutoff
      # rule: what can be drawn at the predicted power before the loaded voltage reaches the
      # cutoff (0 = the reserve rule) (0).
      cells: 6
      # charge of the full pack (0 = battery.energy_wh / battery.nominal_voltage_v when both
      # are given) [Ah] (0.0).
      capacity_ah: 4.5297
      # the pack's internal (ohmic) resistance R0: the loaded voltage sags by R0 x the
      # current; the node replaces it by its estimate in flight once that is known [ohm]
      # (0.0).
      internal_resistance_ohm: 0.07121
      # resistance R1 of the RC branch of the slow sag (0 = no branch) [ohm] (0.0).
      branch_resistance_ohm: 0.01081
      # time constant R1 C1 of the RC branch of the slow sag [s] (60.0).
      branch_time_constant_s: 30.0
      # the loaded cell voltage at which the flight must end: the cutoff rule draws energy
      # down to battery.cells x this [V] (3.3).
      cutoff_cell_voltage_v: 3.3
      # the cutoff rule: the reserve, this long at the predicted power above the cutoff (a
      # plan lands with at least this long of hover left) [s] (120.0).
      reserve_time_s: 120.0
      # how much of the pad voltage's departure from the cell curve at the given start
      # charge the pack keeps through the flight, when a plan is given both (an unrelaxed or
      # warm pack); 0: the voltage wins and sets the start charge. A fit writes it from its
      # flights (0.0).
      rest_voltage_weight: 0.125
      # the pack temperature at which R0 and R1 hold (that of the flights they were fitted
      # on); plan --temperature scales them from it [C] (25.0).
      reference_temperature_c: 25.0
      # activation energy of the resistances' Arrhenius rule: R0 and R1 grow by exp(Ea /
      # R_gas (1/T - 1/T_ref)) in a colder pack (19: double from 25 to 0 C, a generic
      # lithium-ion figure, not fitted; 0 = no change with temperature) [kJ/mol] (19.0).
      resistance_activation_energy_kj_per_mol: 19.0
      cell_curve_v:
        # open-circuit cell voltage at state of charge 0.0 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (3.27). Extrapolated: the fitting flights
        # hardly reach this state of charge, so it leans on the generic curve.
        soc_000: 3.27
        # open-circuit cell voltage at state of charge 0.1 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (3.69). Extrapolated: the fitting flights
        # hardly reach this state of charge, so it leans on the generic curve.
        soc_010: 3.7145
        # open-circuit cell voltage at state of charge 0.2 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (3.73).
        soc_020: 3.8006
        # open-circuit cell voltage at state of charge 0.3 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (3.77).
        soc_030: 3.8149
        # open-circuit cell voltage at state of charge 0.4 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (3.8).
        soc_040: 3.8465
        # open-circuit cell voltage at state of charge 0.5 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (3.84).
        soc_050: 3.8981
        # open-circuit cell voltage at state of charge 0.6 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (3.87).
        soc_060: 3.9604
        # open-circuit cell voltage at state of charge 0.7 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (3.95).
        soc_070: 4.0272
        # open-circuit cell voltage at state of charge 0.8 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (4.02).
        soc_080: 4.0791
        # open-circuit cell voltage at state of charge 0.9 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (4.11).
        soc_090: 4.0976
        # open-circuit cell voltage at state of charge 1.0 (a knot of the cell curve, which
        # must rise with the state of charge) [V] (4.2).
        soc_100: 4.2511
