"""
PX4's fields to samples: the one conversion of the live px4 profile and of the ULog reader.

PX4 (uORB, px4_msgs over uXRCE-DDS, ULog) states velocity and position in NED, time in
microseconds since boot, and the battery current positive while discharging, -1 when
unknown. The samples this module makes follow the conventions of the standard profile:
ENU (x east, y north, z up) and the ROS current sign (negative while discharging), so
that the estimator reads them with ``velocity_frame: enu`` and ``current_sign: ros``
(:data:`SAMPLE_CONVENTIONS`). The functions take plain numbers, so the node passes the
fields of a px4_msgs message and the ULog reader the columns of a logged row.

Field names and meanings: PX4-Autopilot ``msg/versioned/BatteryStatus.msg``,
``VehicleLocalPosition.msg`` and ``VehicleOdometry.msg`` (BSD-3-Clause).
"""

import math
from typing import Any, Dict, Optional, Sequence

import numpy as np

from ..core.geodesy import Geodetic, geodetic_from_enu
from ..core.samples import (
    BatterySample, GeoSample, ImuSample, PoseSample, VelocitySample, WindSample)

NAN = math.nan

#: The conventions of the samples made here (and by the DataFlash reader).
SAMPLE_CONVENTIONS: Dict[str, str] = {'velocity_frame': 'enu', 'current_sign': 'ros'}

#: BatteryStatus: ``current_a``, ``discharged_mah`` and ``remaining`` are -1 when unknown.
PX4_UNKNOWN = -1.0
#: VehicleOdometry.velocity_frame values.
VELOCITY_FRAME_UNKNOWN = 0
VELOCITY_FRAME_NED = 1
VELOCITY_FRAME_FRD = 2
VELOCITY_FRAME_BODY_FRD = 3

_TOLERANCE = 1e-6


def seconds(timestamp_us: float) -> float:
    """Return a PX4 timestamp (microseconds since boot) in seconds."""
    return float(timestamp_us) * 1e-6


def seconds_array(timestamps_us: Any) -> np.ndarray:
    """Return PX4 timestamps (microseconds since boot) in seconds, as an array."""
    return np.asarray(timestamps_us, dtype=np.float64) * 1e-6


def _known(value: float) -> float:
    """Return ``value``, or NaN for PX4's unknown (-1) and non-finite values."""
    value = float(value)
    if not math.isfinite(value) or abs(value - PX4_UNKNOWN) < _TOLERANCE:
        return NAN
    return value


def local_velocity_sample(timestamp_us: float, vx: float, vy: float, vz: float,
                          v_xy_valid: bool, v_z_valid: bool,
                          received_s: float = NAN) -> VelocitySample:
    """
    Convert VehicleLocalPosition's NED velocity to an ENU sample.

    An invalid component (``v_xy_valid`` or ``v_z_valid`` false) is NaN, which the
    estimator rejects (``non_finite``): a speed half known is not a speed.
    """
    east, north = (float(vy), float(vx)) if v_xy_valid else (NAN, NAN)
    up = -float(vz) if v_z_valid else NAN
    return VelocitySample(seconds(timestamp_us), east, north, up, received_s)


#: What a battery message of any pack can hold: volts, amps (PX4's sign, positive while
#: discharging; -1 unknown) and the remaining fraction (-1 unknown).
PLAUSIBLE_VOLTAGE_V = (0.0, 100.0)
PLAUSIBLE_CURRENT_A = (-100.0, 1000.0)


def message_problem(msg: Any, last_timestamp_us: Optional[int], *, battery: bool) -> str:
    """
    Return why a px4_msgs message cannot be what its type says, or '' when it can.

    Its ``timestamp`` must not go back; a BatteryStatus (``battery``) must hold a voltage
    in :data:`PLAUSIBLE_VOLTAGE_V` (0 is PX4's unknown), a current in
    :data:`PLAUSIBLE_CURRENT_A` and a ``remaining`` in [0, 1] or -1. A message decoded
    with another release's layout reads other fields there: the averaged current where
    ``remaining`` is, say.
    """
    stamp = msg.timestamp
    if last_timestamp_us is not None and stamp < last_timestamp_us:
        return f'timestamp {stamp} us goes back from {last_timestamp_us} us'
    if not battery:
        return ''
    voltage, current, remaining = (float(msg.voltage_v), float(msg.current_a),
                                   float(msg.remaining))
    low, high = PLAUSIBLE_VOLTAGE_V
    if not low <= voltage <= high:
        return f'voltage_v {voltage:g} V outside [{low:g}, {high:g}]'
    low, high = PLAUSIBLE_CURRENT_A
    if not low <= current <= high:
        return f'current_a {current:g} A outside [{low:g}, {high:g}]'
    if not (0.0 <= remaining <= 1.0 or remaining == -1.0):
        return f'remaining {remaining:g} outside [0, 1]'
    return ''


def imu_sample(timestamp_us: float, x: float, y: float, z: float,
               received_s: float = NAN) -> ImuSample:
    """
    Convert px4_msgs SensorCombined's ``accelerometer_m_s2`` (ULog ``sensor_combined``).

    FRD body frame, gravity included: -g on z at rest. Only its magnitude is used.
    """
    return ImuSample(seconds(timestamp_us), float(x), float(y), float(z), received_s)


def wind_sample(timestamp_us: float, windspeed_north: float, windspeed_east: float,
                received_s: float = NAN) -> WindSample:
    """
    Convert px4_msgs Wind (ULog ``wind``, ``wind_estimate`` before v1.13) to an ENU sample.

    PX4's wind is the air mass's velocity, NED, horizontal only: the velocity through the
    air is the vehicle's less it, which ``use_wind`` computes.
    """
    return WindSample(seconds(timestamp_us), float(windspeed_east), float(windspeed_north),
                      0.0, received_s)


def local_pose_sample(timestamp_us: float, x: float, y: float, z: float, xy_valid: bool,
                      z_valid: bool, received_s: float = NAN) -> PoseSample:
    """Convert VehicleLocalPosition's NED position to an ENU pose (NaN where invalid)."""
    east, north = (float(y), float(x)) if xy_valid else (NAN, NAN)
    up = -float(z) if z_valid else NAN
    return PoseSample(seconds(timestamp_us), east, north, up, received_s)


def _rotate(q: Sequence[float], v: Sequence[float]) -> Sequence[float]:
    """Rotate ``v`` by the unit quaternion ``q`` (w, x, y, z): body to world."""
    w, x, y, z = (float(c) for c in q)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if not norm > 0.0:
        return (NAN, NAN, NAN)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    vx, vy, vz = (float(c) for c in v)
    # v' = q v q*, expanded.
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz,
            vz + w * tz + x * ty - y * tx)


def odometry_velocity_sample(timestamp_us: float, velocity_frame: int,
                             velocity: Sequence[float], q: Sequence[float], *,
                             received_s: float = NAN) -> VelocitySample:
    """
    Convert VehicleOdometry's velocity to an ENU sample.

    NED is taken as it is; FRD (a world frame with an arbitrary heading) too, which keeps
    every speed the model uses but not the direction a wind estimate needs; body FRD is
    rotated to the world by ``q``. An unknown frame gives NaN (rejected).
    """
    frame = int(velocity_frame)
    if frame in (VELOCITY_FRAME_NED, VELOCITY_FRAME_FRD):
        north, east, down = (float(c) for c in velocity)
    elif frame == VELOCITY_FRAME_BODY_FRD:
        north, east, down = _rotate(q, velocity)
    else:
        north = east = down = NAN
    return VelocitySample(seconds(timestamp_us), east, north, -down, received_s)


def battery_sample(timestamp_us: float, voltage_v: float, current_a: float,
                   remaining: float, discharged_mah: float, capacity_mah: float,
                   time_remaining_s: float = NAN, connected: bool = True,
                   received_s: float = NAN) -> BatterySample:
    """
    Convert BatteryStatus to a battery sample.

    The current keeps its magnitude and takes the ROS sign (negative while discharging);
    PX4's -1 (unknown) becomes NaN, never -1 A. The charge left is the capacity less
    the discharged amount, where both are known (a capacity of 0 is unknown);
    ``remaining`` is the state of charge; ``time_remaining_s`` is PX4's own estimate.
    A battery that is not ``connected`` has no voltage, and PX4 reports an unknown voltage
    as 0 V: both are NaN (rejected as unmeasured, never read as an empty pack).
    """
    current = _known(current_a)
    capacity = float(capacity_mah) if math.isfinite(float(capacity_mah)) else NAN
    capacity_ah = capacity / 1000.0 if capacity > 0.0 else NAN
    discharged = _known(discharged_mah)
    charge_ah = (capacity_ah - discharged / 1000.0
                 if math.isfinite(capacity_ah) and discharged >= 0.0 else NAN)
    if not charge_ah >= 0.0:
        charge_ah = NAN
    fraction = _known(remaining)
    percentage = fraction if 0.0 <= fraction <= 1.0 else NAN
    reported = float(time_remaining_s)
    return BatterySample(seconds(timestamp_us),
                         float(voltage_v) if connected and float(voltage_v) != 0.0 else NAN,
                         -current if math.isfinite(current) else NAN, charge_ah,
                         capacity_ah, NAN, percentage, received_s,
                         reported if math.isfinite(reported) and reported >= 0.0 else NAN)


def global_sample(timestamp_us: float, latitude_deg: float, longitude_deg: float,
                  altitude_m: float, *, received_s: float = NAN) -> GeoSample:
    """Convert a VehicleGlobalPosition (or a GPS fix) to a geodetic sample."""
    return GeoSample(seconds(timestamp_us), float(latitude_deg), float(longitude_deg),
                     float(altitude_m), True, received_s)


def local_global_sample(timestamp_us: float, x: float, y: float, z: float, xy_valid: bool,
                        z_valid: bool, xy_global: bool, z_global: bool, ref_lat: float,
                        ref_lon: float, ref_alt: float, *,
                        received_s: float = NAN) -> Optional[GeoSample]:
    """
    Return the vehicle's geodetic position from VehicleLocalPosition and its reference.

    PX4's local frame has a geodetic origin (``ref_lat``, ``ref_lon``, ``ref_alt``) once
    ``xy_global`` holds; the position then maps onto WGS 84 (None before, or while the
    position is invalid). A mission's home is placed with it.
    """
    if not (xy_global and xy_valid):
        return None
    up = -float(z) if z_valid else 0.0
    home = Geodetic(float(ref_lat), float(ref_lon), float(ref_alt) if z_global else 0.0)
    fix = geodetic_from_enu(float(y), float(x), up, home)
    return GeoSample(seconds(timestamp_us), fix.latitude_deg, fix.longitude_deg,
                     fix.altitude_m, True, received_s)
