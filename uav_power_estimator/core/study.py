"""
The paper's simulation study (Section IV-D, Fig. 8 and Fig. 9) as tables of numbers.

Every regime is evaluated with the generic model (A1)/(B5), which reduces to (J) for
level flight, to (N) and (O) for vertical flight and to hover (F) at rest, so that all
curves share one implementation and the vertical variant of the configuration.
"""

from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .config import ModelConfig
from .errors import ParameterError
from .gong import generic_validity, total_power
from .optimal_speeds import energy_per_metre
from .parameters import PARAMETERS_BY_NAME
from .regimes import UNIT_DIRECTION

FloatArray = NDArray[np.float64]

#: Regimes of ``uav-power curve``, each a direction of flight.
REGIMES = ('hover', 'forward', 'ascent', 'descent', 'forward-ascent', 'forward-descent')

#: The most rows a curve table may have (speeds times rotor counts).
MAX_CURVE_ROWS = 100_000
#: The fastest speed of a curve, m/s: far past any multirotor (a curve may show the
#: model's domain ending), and far below where the cubic terms leave float range.
MAX_CURVE_SPEED_MPS = 1.0e6

#: The paper's horizontal/vertical speed ratios of Fig. 8(d) and 8(e).
DEFAULT_RATIOS: Dict[str, float] = {'forward-ascent': 2.5, 'forward-descent': 5.0}


@dataclass(frozen=True)
class CurveTable:
    """
    Columns of one simulated curve family; one row per (rotor count, speed).

    :ivar rotors: rotor count of each row.
    :ivar speed_mps: total speed.
    :ivar horizontal_speed_mps: horizontal speed component.
    :ivar vertical_speed_mps: signed vertical component (up > 0).
    :ivar power_w: predicted power; NaN where ``valid`` is false.
    :ivar energy_per_metre_j: power over total speed; NaN at speed 0 or where invalid.
    :ivar valid: where the model holds (see :func:`.gong.generic_validity`).
    """

    rotors: NDArray[np.int64]
    speed_mps: FloatArray
    horizontal_speed_mps: FloatArray
    vertical_speed_mps: FloatArray
    power_w: FloatArray
    energy_per_metre_j: FloatArray
    valid: NDArray[np.bool_]

    @property
    def outside_domain(self) -> int:
        """Return how many rows lie outside the model's domain."""
        return int(np.count_nonzero(~self.valid))


def parse_speed_range(text: str) -> FloatArray:
    """
    Parse ``START:STOP:STEP`` into speeds from START to STOP inclusive, in m/s.

    :raises ParameterError: on malformed text, a negative START, START > STOP or STEP <= 0.
    """
    parts = text.split(':')
    if len(parts) != 3:
        raise ParameterError(f'--speeds {text!r}: expected START:STOP:STEP')
    try:
        start, stop, step = (float(part) for part in parts)
    except ValueError:
        raise ParameterError(f'--speeds {text!r}: START, STOP and STEP must be numbers'
                             ) from None
    if not all(np.isfinite([start, stop, step])):
        raise ParameterError(f'--speeds {text!r}: values must be finite')
    if start < 0.0:
        raise ParameterError(f'--speeds {text!r}: START must be >= 0 (speeds are magnitudes)')
    if start > stop:
        raise ParameterError(f'--speeds {text!r}: START must not exceed STOP')
    if step <= 0.0:
        raise ParameterError(f'--speeds {text!r}: STEP must be > 0')
    if stop > MAX_CURVE_SPEED_MPS:
        raise ParameterError(f'--speeds {text!r}: STOP beyond {MAX_CURVE_SPEED_MPS:g} m/s')
    count = int(np.floor((stop - start) / step + 1e-9)) + 1
    if count > MAX_CURVE_ROWS:
        raise ParameterError(f'--speeds {text!r}: {count} speeds, more than '
                             f'{MAX_CURVE_ROWS}')
    return start + step * np.arange(count, dtype=np.float64)


def direction(regime: str, ratio: Optional[float] = None) -> Tuple[float, float]:
    """
    Return the unit (horizontal, vertical) components of a regime's direction of flight.

    ``ratio`` is the horizontal/vertical speed ratio of the two mixed regimes (the paper
    uses 2.5 for forward ascent and 5 for forward descent).
    """
    if regime not in REGIMES:
        raise ParameterError(f'unknown regime {regime!r}; expected one of '
                             f'{", ".join(REGIMES)}')
    if regime == 'hover':
        return 0.0, 0.0
    if regime in UNIT_DIRECTION:
        return UNIT_DIRECTION[regime]
    r = DEFAULT_RATIOS[regime] if ratio is None else float(ratio)
    if not np.isfinite(r) or r <= 0.0:
        raise ParameterError(f'--ratio must be a positive number, got {ratio!r}')
    norm = float(np.hypot(r, 1.0))
    vertical = 1.0 / norm
    return r / norm, (vertical if regime == 'forward-ascent' else -vertical)


def regime_curve(config: ModelConfig, regime: str, speeds_mps: ArrayLike, *,
                 rotors: Optional[Sequence[int]] = None,
                 ratio: Optional[float] = None) -> CurveTable:
    """
    Evaluate the power of ``regime`` at each total speed, for each rotor count.

    ``hover`` ignores the speeds and yields one row per rotor count at speed 0. Rotor
    counts default to the airframe's own; every other parameter stays as configured.
    """
    horizontal_unit, vertical_unit = direction(regime, ratio)
    # Rotor counts obey the parameter table's limits, like airframe.rotors itself.
    rotor_spec = PARAMETERS_BY_NAME['airframe.rotors']
    counts = [config.airframe.rotors] if not rotors else [
        int(rotor_spec.validate(n, source='--rotors')) for n in rotors]
    speeds = (np.zeros(1) if regime == 'hover'
              else np.abs(np.asarray(speeds_mps, dtype=np.float64)))
    if speeds.size * len(counts) > MAX_CURVE_ROWS:
        raise ParameterError(f'{speeds.size} speeds for {len(counts)} rotor counts: more '
                             f'than {MAX_CURVE_ROWS} rows')
    rows = []
    for n in counts:
        airframe = config.airframe.with_rotors(n)
        horizontal = speeds * horizontal_unit
        vertical = speeds * vertical_unit + 0.0  # no -0.0 in the output
        with np.errstate(all='ignore'):
            power = total_power(airframe, horizontal, vertical,
                                variant=config.vertical_variant, invalid='nan')
            per_metre = energy_per_metre(power, speeds)
        # A power that overflows or is undefined is never valid, whatever the domain says.
        valid = generic_validity(airframe, vertical) & np.isfinite(power)
        power = np.where(valid, power, np.nan)
        rows.append((np.full(speeds.shape, n, dtype=np.int64), speeds, horizontal, vertical,
                     power, np.where(valid, per_metre, np.nan), valid))
    columns = [np.concatenate(parts) for parts in zip(*rows)]
    return CurveTable(*columns)
