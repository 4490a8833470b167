"""
The samples the estimator takes and the updates it gives, free of any message type.

The adapters (the node, the bag reader) turn messages into these; the estimator, the
energy chain and the diagnostics read them.
"""

import math
from typing import NamedTuple

NAN = math.nan


class VelocitySample(NamedTuple):
    """
    A velocity measurement in the world frame of ``velocity_frame`` (ENU or NED).

    :ivar stamp_s: header stamp, in seconds.
    :ivar x: first world axis component, m/s (east in ENU, north in NED).
    :ivar y: second world axis component, m/s.
    :ivar z: third component, m/s (up in ENU, down in NED).
    :ivar received_s: arrival time on the consumer's clock; NaN means the stamp.
    """

    stamp_s: float
    x: float
    y: float
    z: float
    received_s: float = NAN


class WindSample(NamedTuple):
    """A wind (air mass velocity) estimate in the same world frame, m/s."""

    stamp_s: float
    x: float
    y: float
    z: float
    received_s: float = NAN


class ImuSample(NamedTuple):
    """
    The specific force an accelerometer measures, gravity included, m/s^2 (sensor_msgs/Imu).

    Any body frame (FLU as REP 145, PX4's FRD): only its magnitude is used
    (:mod:`.thrust`), so neither the axes nor their signs matter.
    """

    stamp_s: float
    x: float
    y: float
    z: float
    received_s: float = NAN


class PoseSample(NamedTuple):
    """
    The position of the vehicle in the velocity's world frame, origin at home.

    :ivar stamp_s: header stamp, in seconds.
    :ivar x: first world axis, m (east in ENU).
    :ivar y: second world axis, m (north in ENU).
    :ivar z: third world axis, m (the height in ENU).
    :ivar received_s: arrival time on the consumer's clock; NaN means the stamp.
    """

    stamp_s: float
    x: float
    y: float
    z: float
    received_s: float = NAN


class GeoSample(NamedTuple):
    """
    A geodetic fix (sensor_msgs/NavSatFix).

    :ivar stamp_s: header stamp, in seconds.
    :ivar latitude_deg: WGS 84 latitude.
    :ivar longitude_deg: WGS 84 longitude.
    :ivar altitude_m: altitude, m.
    :ivar fixed: whether the receiver has a fix (status >= 0).
    :ivar received_s: arrival time on the consumer's clock; NaN means the stamp.
    """

    stamp_s: float
    latitude_deg: float
    longitude_deg: float
    altitude_m: float
    fixed: bool = True
    received_s: float = NAN


class PressureSample(NamedTuple):
    """The static air pressure (sensor_msgs/FluidPressure, mavros ``imu/static_pressure``)."""

    stamp_s: float
    pressure_pa: float
    received_s: float = NAN


class TemperatureSample(NamedTuple):
    """The air temperature (sensor_msgs/Temperature, mavros ``imu/temperature_baro``)."""

    stamp_s: float
    temperature_c: float
    received_s: float = NAN


class BatterySample(NamedTuple):
    """
    A battery measurement; NaN fields are unmeasured (sensor_msgs/BatteryState).

    :ivar stamp_s: header stamp, in seconds.
    :ivar voltage_v: pack voltage, required.
    :ivar current_a: current, sign as ``current_sign`` says.
    :ivar charge_ah: remaining charge; 0 counts only when a capacity is given too (many
        drivers leave the message's default 0 for unmeasured).
    :ivar capacity_ah: capacity of the full pack now.
    :ivar design_capacity_ah: design capacity of the pack.
    :ivar percentage: state of charge, 0 to 1.
    :ivar received_s: arrival time on the consumer's clock; NaN means the stamp.
    :ivar reported_time_remaining_s: the flight controller's own estimate of the time
        left (PX4's BatteryStatus.time_remaining_s), NaN when it gives none.
    """

    stamp_s: float
    voltage_v: float
    current_a: float = NAN
    charge_ah: float = NAN
    capacity_ah: float = NAN
    design_capacity_ah: float = NAN
    percentage: float = NAN
    received_s: float = NAN
    reported_time_remaining_s: float = NAN


class VelocityUpdate(NamedTuple):
    """
    The result of an accepted velocity sample.

    :ivar predicted_power_w: the model's power at this velocity.
    :ivar horizontal_speed_mps: ground speed, horizontal.
    :ivar vertical_speed_mps: vertical speed, up positive.
    :ivar inside_model_domain: false for a descent beyond the model's validity (the
        power is then that at the fastest valid descent).
    :ivar air_horizontal_speed_mps: horizontal speed the model saw (air-relative with
        ``use_wind``, else the ground speed).
    :ivar air_vertical_speed_mps: vertical speed the model saw.
    :ivar steady_power_w: the model's power at this velocity without the dynamic terms
        (kinetic energy, power lead): what holding this velocity costs, which the
        endurance uses.
    :ivar ground_x_mps: the ground velocity's x, in the velocity's world frame.
    :ivar ground_y_mps: its y.
    """

    predicted_power_w: float
    horizontal_speed_mps: float
    vertical_speed_mps: float
    inside_model_domain: bool
    air_horizontal_speed_mps: float = math.nan
    air_vertical_speed_mps: float = math.nan
    steady_power_w: float = math.nan
    ground_x_mps: float = math.nan
    ground_y_mps: float = math.nan


class BatteryUpdate(NamedTuple):
    """
    The result of an accepted battery sample.

    :ivar measured_power_w: voltage x discharge current; NaN if the current is unknown.
    :ivar time_remaining_s: usable energy over the power estimate; NaN when undefined.
    :ivar range_remaining_m: time remaining x ground speed; NaN when undefined.
    :ivar reason: why the endurance is NaN, or ``''``.
    :ivar mission_energy_remaining_j: energy to finish the mission and land (NaN without a
        mission or a position).
    :ivar return_energy_j: energy to fly straight home and land (NaN without a position).
    :ivar return_margin_j: the usable energy less the return energy's bound.
    :ivar adapted_power_w: the learned model's power at the latest velocity (NaN without
        one), dynamic terms included.
    :ivar power_estimate_w: the power the time remaining divides the usable energy by
        (:meth:`.estimator.Estimator.power_estimate_w` at this sample).
    :ivar usable_energy_j: the usable energy the time remaining divides (NaN when unknown).
    :ivar state_of_charge: the tracked state of charge (the cutoff rule; NaN otherwise).
    :ivar internal_resistance_ohm: the pack's R0 in force (the cutoff rule; NaN otherwise).
    :ivar internal_resistance_measured_ohm: R0 as the flight's current steps measure it
        (the cutoff rule; NaN until measured).
    :ivar voltage_at_landing_v: the loaded voltage at touchdown after the rest of the
        mission, or after a return home now without one (NaN when unknown).
    :ivar mission_leg: the leg of the plan's per-leg table being flown, from 0 (-1 without
        a mission or a position).
    """

    measured_power_w: float
    time_remaining_s: float
    range_remaining_m: float
    reason: str = ''
    mission_energy_remaining_j: float = NAN
    return_energy_j: float = NAN
    return_margin_j: float = NAN
    adapted_power_w: float = NAN
    power_estimate_w: float = NAN
    usable_energy_j: float = NAN
    state_of_charge: float = NAN
    internal_resistance_ohm: float = NAN
    voltage_at_landing_v: float = NAN
    internal_resistance_measured_ohm: float = NAN
    mission_leg: int = -1
