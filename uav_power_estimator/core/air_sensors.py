"""
The air the models fly in, from the static pressure and temperature topics.

With ``environment.density_source`` auto, the density is that of dry air from the latest
static pressure and temperature while both are fresh (within
``estimator.stale_timeout_s`` of each other, and of the battery samples); when they fall
silent the density goes back to the file's (:func:`.config.configured_density`). The
estimator rebuilds its models when the density moves by more than
:data:`DENSITY_TOLERANCE`.
"""

import math
from typing import Optional, Union

from .atmosphere import air_density_kgpm3, plausible_pressure, plausible_temperature
from .namespaces import EnvironmentSettings
from .sample_checks import sample_problem
from .samples import PressureSample, TemperatureSample

#: The models are rebuilt for a sensed air density that differs by more than this share
#: from the one they hold (0.2 %: about 0.6 K, or 17 m of height).
DENSITY_TOLERANCE = 0.002


def _problem(sample: Union[PressureSample, TemperatureSample],
             last: Optional[Union[PressureSample, TemperatureSample]], plausible: bool) -> str:
    """Return why an air sample is rejected, or ''."""
    # A non-finite value is implausible: out of range, as is one beyond the ranges.
    return sample_problem(sample.stamp_s, (), '' if plausible else 'out_of_range',
                          last is not None and sample.stamp_s < last.stamp_s)


class AirSensors:
    """
    The latest static pressure and temperature, and whether their density is in use.

    :ivar pressure: the latest accepted static pressure, or None.
    :ivar temperature: the latest accepted temperature, or None.
    :ivar sensed: whether the models fly in the sensed density now.
    """

    def __init__(self) -> None:
        """Start with nothing sensed."""
        self.pressure: Optional[PressureSample] = None
        self.temperature: Optional[TemperatureSample] = None
        self.sensed = False

    def take_pressure(self, sample: PressureSample) -> str:
        """Keep a static pressure (Pa); return why it is rejected, or ''."""
        reason = _problem(sample, self.pressure, plausible_pressure(sample.pressure_pa))
        if not reason:
            self.pressure = sample
        return reason

    def take_temperature(self, sample: TemperatureSample) -> str:
        """Keep an air temperature (degC); return why it is rejected, or ''."""
        reason = _problem(sample, self.temperature,
                          plausible_temperature(sample.temperature_c))
        if not reason:
            self.temperature = sample
        return reason

    def density(self, environment: EnvironmentSettings, stale_timeout_s: float
                ) -> Optional[float]:
        """Return the sensed density when it applies (auto, both fresh), else None."""
        pressure, temperature = self.pressure, self.temperature
        if environment.density_source != 'auto' or pressure is None \
                or temperature is None or \
                abs(pressure.stamp_s - temperature.stamp_s) > stale_timeout_s:
            return None
        self.sensed = True
        return air_density_kgpm3(pressure_pa=pressure.pressure_pa,
                                 temperature_c=temperature.temperature_c)

    def fell_silent(self, stamp_s: float, stale_timeout_s: float) -> bool:
        """Return whether the sensors, in use until now, are silent at ``stamp_s``."""
        latest = max(self.pressure.stamp_s if self.pressure else -math.inf,
                     self.temperature.stamp_s if self.temperature else -math.inf)
        if self.sensed and stamp_s - latest > stale_timeout_s:
            self.sensed = False
            return True
        return False

    def source(self, environment: EnvironmentSettings) -> str:
        """Return where the models' air density comes from now."""
        if self.sensed:
            return 'sensors'
        if environment.density_source == 'environment':
            return 'environment'
        return 'airframe'
