"""
The wind of a converted CMU flight, from its anemometer's magnitude (core.airspeed_wind).

The anemometer's direction agrees with the flight under no convention
(docs/evaluation.md); its magnitude, on ``/cmu/airspeed``, gives the flight's steady wind
over its level flight's headings. This is the reference that evaluation/wind_check.py
scores the wind learned in flight against.
"""

import math
from pathlib import Path
from typing import Any, Dict, List, Union

import numpy as np
from numpy.typing import NDArray

from .cmu_m100 import AIRSPEED_TOPIC
from ..core.airspeed_wind import airspeed_wind, AirspeedWind
from ..core.samples import PoseSample, VelocitySample
from ..sources.bags.reader import find_topics, iter_samples, open_bag

#: Level flight: above this height (m), below this vertical speed and above this
#: horizontal speed (m/s).
LEVEL = (10.0, 0.5, 2.0)

Series = Dict[str, NDArray[np.float64]]


def flight_series(bag: Union[str, Path]) -> Series:
    """
    Return a converted bag's velocity (ENU), height and anemometer magnitude.

    :returns: ``stamp_s``, ``x``, ``y``, ``z`` (the velocity), ``height_m`` (above the
        first pose) and ``airspeed_mps`` (the anemometer's magnitude, NaN outside its
        messages), all at the velocity's stamps.
    """
    t: List[float] = []
    x: List[float] = []
    y: List[float] = []
    z: List[float] = []
    pose_t: List[float] = []
    up: List[float] = []
    air_t: List[float] = []
    air: List[float] = []
    with open_bag(bag) as reader:
        for _kind, sample in iter_samples(reader, find_topics(reader, bag), bag):
            if isinstance(sample, VelocitySample):
                t.append(sample.stamp_s)
                x.append(sample.x)
                y.append(sample.y)
                z.append(sample.z)
            elif isinstance(sample, PoseSample):
                pose_t.append(sample.stamp_s)
                up.append(sample.z)
        wanted = [c for c in reader.connections if c.topic == AIRSPEED_TOPIC]
        for connection, _log_ns, raw in reader.messages(connections=wanted):
            message: Any = reader.deserialize(raw, connection.msgtype)
            air_t.append(message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec)
            vector = message.vector
            air.append(math.sqrt(vector.x ** 2 + vector.y ** 2 + vector.z ** 2))
    stamp = np.asarray(t, dtype=np.float64)
    height = (np.interp(stamp, pose_t, up) - up[0] if pose_t
              else np.full(stamp.size, math.nan))
    airspeed = (np.interp(stamp, air_t, air, left=math.nan, right=math.nan) if air_t
                else np.full(stamp.size, math.nan))
    return {'stamp_s': stamp, 'x': np.asarray(x, dtype=np.float64),
            'y': np.asarray(y, dtype=np.float64), 'z': np.asarray(z, dtype=np.float64),
            'height_m': height, 'airspeed_mps': airspeed}


def level_rows(series: Series) -> NDArray[np.bool_]:
    """Return which samples of :func:`flight_series` are in level flight (:data:`LEVEL`)."""
    low, vertical, horizontal = LEVEL
    with np.errstate(invalid='ignore'):
        return ((series['height_m'] > low) & (np.abs(series['z']) < vertical)
                & (np.hypot(series['x'], series['y']) > horizontal))


def anemometer_wind(series: Series) -> AirspeedWind:
    """Return the steady wind of a flight's level flight, from its anemometer's magnitude."""
    level = level_rows(series)
    return airspeed_wind(series['x'][level], series['y'][level],
                         series['airspeed_mps'][level])


__all__ = ['anemometer_wind', 'flight_series', 'LEVEL', 'level_rows', 'Series']
