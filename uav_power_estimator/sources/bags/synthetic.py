"""
Synthetic flights with known power, written as real rosbag2 bags (tests, benchmarks).

A flight is a sequence of segments (on the ground, hover, level flight, climbs and
descents at constant speed); power follows a given :class:`.core.power_model.PowerModel`
plus Gaussian noise, and the battery reports it in the ROS convention.
"""

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .writer import battery_state, open_bag_writer, pose_stamped, twist_stamped
from ..topics import MAVROS_BATTERY, MAVROS_POSE, MAVROS_VELOCITY
from ...core.power_model import PowerModel

VELOCITY_TOPIC = MAVROS_VELOCITY
BATTERY_TOPIC = MAVROS_BATTERY
POSE_TOPIC = MAVROS_POSE


@dataclass(frozen=True)
class Segment:
    """Constant velocity for a duration; ``ground`` means motors idle on the ground."""

    duration_s: float
    horizontal_mps: float = 0.0
    vertical_mps: float = 0.0
    ground: bool = False


def standard_segments(*, forward: Sequence[float] = (2, 4, 6, 8, 10, 12, 14),
                      ascent: Sequence[float] = (0.5, 1, 1.5, 2, 2.5, 3, 4),
                      descent: Sequence[float] = (0.5, 1, 1.5, 2, 2.5),
                      seconds: float = 30.0) -> List[Segment]:
    """
    Build a flight: take-off to 20 m, hover, level flight, climb and descent pairs, landing.

    Each climb is followed by a descent back to 20 m, so every segment flies above the
    take-off point.
    """
    segments = [Segment(5.0, ground=True), Segment(20.0, vertical_mps=1.0), Segment(seconds)]
    segments += [Segment(seconds, horizontal_mps=v) for v in forward]
    downs = list(descent) + [descent[-1]] * max(0, len(ascent) - len(descent))
    for up, down in zip(ascent, downs):
        segments.append(Segment(seconds, vertical_mps=up))
        segments.append(Segment(seconds * up / down, vertical_mps=-down))
    segments += [Segment(seconds), Segment(20.0, vertical_mps=-1.0), Segment(5.0, ground=True)]
    return segments


def synthetic_messages(model: PowerModel, segments: Sequence[Segment], *,
                       start_s: float = 1_700_000_000.0, velocity_hz: float = 50.0,
                       battery_hz: float = 10.0, noise_w: float = 3.0,
                       voltage_v: float = 22.2, ground_power_w: float = 20.0, seed: int = 0,
                       pose: bool = True, internal_resistance_ohm: float = 0.0,
                       voltage_fall_v_per_s: float = 0.0
                       ) -> Iterator[Tuple[str, str, int, object]]:
    """
    Yield ``(topic, msgtype, log time ns, message)`` of a flight, in log order.

    ``pose`` adds a PoseStamped height at the velocity rate. The pack's open-circuit
    voltage starts at ``voltage_v`` and falls by ``voltage_fall_v_per_s``; its terminal
    voltage is that less ``internal_resistance_ohm`` times the current that delivers the
    power.
    """
    rng = np.random.default_rng(seed)
    t, height, heading = start_s, 0.0, 0.3
    vel_dt, bat_dt = 1.0 / velocity_hz, 1.0 / battery_hz
    next_battery, start = t, t
    for segment in segments:
        end = t + segment.duration_s
        h = 0.0 if segment.ground else segment.horizontal_mps
        v = 0.0 if segment.ground else segment.vertical_mps
        while t < end - 1e-9:
            log_ns = int(round(t * 1e9))
            yield (VELOCITY_TOPIC, 'geometry_msgs/msg/TwistStamped', log_ns,
                   twist_stamped(t, h * math.cos(heading), h * math.sin(heading), v))
            if pose:
                yield (POSE_TOPIC, 'geometry_msgs/msg/PoseStamped', log_ns + 1000,
                       pose_stamped(t, 0.0, 0.0, height))
            if t >= next_battery - 1e-9:
                power = (ground_power_w if segment.ground
                         else model.power(h, v)[0]) + rng.normal(0.0, noise_w)
                terminal, current = _terminal(voltage_v - voltage_fall_v_per_s * (t - start),
                                              internal_resistance_ohm, power)
                yield (BATTERY_TOPIC, 'sensor_msgs/msg/BatteryState', log_ns + 2000,
                       battery_state(t + 1e-6, terminal, -current,
                                     percentage=0.9, design_capacity=4.5))
                next_battery += bat_dt
            height += v * vel_dt
            t += vel_dt


def _terminal(open_circuit_v: float, resistance_ohm: float, power_w: float
              ) -> Tuple[float, float]:
    """Return the terminal voltage and the current that deliver ``power_w`` (V = E - R I)."""
    if resistance_ohm <= 0.0:
        return open_circuit_v, power_w / open_circuit_v
    current = (open_circuit_v - math.sqrt(max(open_circuit_v ** 2
                                              - 4.0 * resistance_ohm * power_w, 0.0))) / (
        2.0 * resistance_ohm)
    return open_circuit_v - resistance_ohm * current, current


def write_flight(path: Union[str, Path], model: PowerModel, segments: Sequence[Segment], *,
                 storage: str = 'sqlite3', custom_data: Optional[Mapping[str, str]] = None,
                 **options: Any) -> None:
    """Write a synthetic flight bag (streaming: memory stays flat for long flights)."""
    with open_bag_writer(path, storage=storage, custom_data=custom_data) as bag:
        for topic, msgtype, log_ns, message in synthetic_messages(model, segments, **options):
            bag.write(topic, msgtype, log_ns, message)
