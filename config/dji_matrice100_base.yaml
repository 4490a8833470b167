# DJI Matrice 100: physical parameters only (model.coefficients physical), with their
# sources or marked estimated. The starting point of evaluation/cmu_m100.py, which fits
# config/dji_matrice100.yaml on the CMU flights. Each key: meaning [unit] (default).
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
      vertical_variant: "momentum"
      # physical: C1..C9 from the airframe parameters (exact map); fitted: the
      # model.forward/ascent/descent coefficients below, scaled with the weight
      # ('physical').
      coefficients: "physical"
      # weight W0 at which the fitted coefficients hold; they scale to W = (mass + payload)
      # g as the closed form says (0 = the airframe weight) [N] (0.0).
      reference_weight_n: 0.0
      # beyond the paper: add gain x m a.v, the rate of change of kinetic energy, to the
      # predicted power (a from velocity over model.acceleration_window_s; 0 = off, 1 = the
      # physical rate) (0.0). Physical: the rate itself, not fitted (what the fit of
      # config/dji_matrice100.yaml also uses).
      kinetic_energy_gain: 1.0
      # window of the backward difference that estimates the acceleration [s] (1.0).
      acceleration_window_s: 1.0
      # beyond the paper: advance the predicted power this far along its trend over
      # model.acceleration_window_s (electrical power leads the velocity estimate: thrust
      # changes first); 0 = off [s] (0.0).
      power_lead_s: 0.0
      forward:
        # fitted C1 of (Q): blade profile power [W] (0.0).
        c1: 0.0
        # fitted C2 of (Q): profile V^2 term [W s^2/m^2] (0.0).
        c2: 0.0
        # fitted C3 of (Q): induced power in hover [W] (0.0).
        c3: 0.0
        # fitted C4 of (Q): 2 v0^2 [m^2/s^2] (1.0).
        c4: 1.0
        # fitted C5 of (Q): parasite V^3 term [kg/m] (0.0).
        c5: 0.0
      ascent:
        # fitted C6 of (R): hover power [W] (0.0).
        c6: 0.0
        # fitted C7 of (R): W / 2 [N] (0.0).
        c7: 0.0
        # fitted C8 of (R): n/4 S_FP_perp rho [kg/m] (0.0).
        c8: 0.0
        # fitted C9 of (R): n rho A [kg/m] (1.0).
        c9: 1.0
      descent:
        # fitted C6 of (S): hover power [W] (0.0).
        c6: 0.0
        # fitted C7 of (S): W / 2 [N] (0.0).
        c7: 0.0
        # fitted C8 of (S): n/4 S_FP_perp rho [kg/m] (0.0).
        c8: 0.0
        # fitted C9 of (S): n rho A [kg/m] (1.0).
        c9: 1.0
    liu2017:
      # Liu 2017 induced power factor k1 (default: the paper, 3DR Solo) (0.8554).
      k1: 0.8554
      # Liu 2017 induced velocity factor k2 [sqrt(kg/m)] (0.3051).
      k2: 0.3051
      # Liu 2017 profile power factor c2 (T^1.5 term) [sqrt(m/kg)] (0.3177).
      c2: 0.3177
      # Liu 2017 profile power factor c3 ((V cos a)^2 T^0.5 term) [kg/m] (0.0).
      c3: 0.0
      # Liu 2017 drag factor c4 (parasite power c4 V^3, drag c4 V^2) [kg/m] (0.0296).
      c4: 0.0296
      # Liu 2017 body lift factor c5 (lift c5 (V cos a)^2) [kg/m] (0.0279).
      c5: 0.0279
    mission:
      # horizontal speed of the legs of a plan that sets none (QGroundControl hoverSpeed and
      # change-speed items override it) [m/s] (5.0).
      default_speed_mps: 5.0
      # the cruise speed flown over the one commanded (a wind-free, long leg) (1.0).
      speed_fraction: 1.0
      # the fastest horizontal speed the airframe holds along a leg through the wind of its
      # days: a leg (or return) commanded faster flies at this (0 = no limit) [m/s] (0.0).
      cruise_speed_limit_mps: 0.0
      # climb speed of take-offs and climbing legs (PX4 MPC_Z_V_AUTO_UP) [m/s] (3.0).
      climb_speed_mps: 3.0
      # descent speed of landings (above mission.land_slow_height_m) and descending legs
      # (PX4 MPC_Z_V_AUTO_DN) [m/s] (1.5).
      descent_speed_mps: 1.5
      # descent speed of a landing below mission.land_slow_height_m (PX4 MPC_LAND_SPEED)
      # [m/s] (0.7).
      land_speed_mps: 0.7
      # height above home where a landing slows to mission.land_speed_mps (PX4
      # MPC_LAND_ALT2) [m] (5.0).
      land_slow_height_m: 5.0
      # horizontal acceleration and deceleration of mission legs (PX4 MPC_ACC_HOR) [m/s^2]
      # (3.0).
      horizontal_acceleration_mps2: 3.0
      # vertical acceleration and deceleration of take-offs, landings and legs [m/s^2]
      # (3.0).
      vertical_acceleration_mps2: 3.0
      # horizontal speed of the return home (0 = the model's best-range speed) [m/s] (0.0).
      return_speed_mps: 0.0
      # the return home climbs first to this height above home when lower (0 = it flies at
      # the height it has; PX4 RTL_RETURN_ALT) [m] (0.0).
      return_altitude_m: 0.0
      # mean of measured over planned energy, less 1, on the fitting flights: the plan's
      # expected energy is the simulated one times 1 + this (0.0).
      energy_error_mean: 0.0
      # 95th percentile of measured over planned energy, less 1, on the fitting flights: the
      # bound is the simulated energy times 1 + this (unfitted: a generous guess) (0.15).
      energy_error_p95: 0.15
      # the same mean for the plans with a leg commanded faster than
      # mission.cruise_speed_limit_mps (the fitting flights that flew at the limit, when there
      # are enough of them): their expected energy is the simulated one times 1 + this (0.0).
      limited_error_mean: 0.0
      # their 95th percentile: their bound is the simulated energy times 1 + this (0.15).
      limited_error_p95: 0.15
      # mean of measured over simulated energy, less 1, of the final descents of the fitting
      # flights: the return energy is the simulated one times 1 + this (0.0).
      return_error_mean: 0.0
      # its 95th percentile: the return energy's bound, which the return margin uses (0.15).
      return_error_p95: 0.15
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
    estimator:
      # time constant of the smoothed measured/predicted power ratio, over the time it
      # learns (until one has passed, the plain mean of its samples) [s] (30.0).
      ratio_time_constant_s: 30.0
      # the ratio learns in level flight only: at vertical speeds up to this [m/s] (0.5).
      ratio_max_vertical_speed_mps: 0.5
      # the ratio learns in steady flight only: while the dynamic terms (kinetic energy,
      # power lead) stay within this fraction of the steady power (0.03).
      ratio_max_dynamic_fraction: 0.03
      # lowest admitted measured/predicted ratio (the correction is clamped) (0.5).
      ratio_min: 0.5
      # highest admitted measured/predicted ratio (the correction is clamped) (2.0).
      ratio_max: 2.0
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
