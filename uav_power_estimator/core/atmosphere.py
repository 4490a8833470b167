"""
The air the vehicle flies in: its density from temperature and pressure.

The models take the density rho explicitly (Table 1). It comes, by
``environment.density_source``, from the flight controller's static pressure and
temperature (the node's optional ``static_pressure`` and ``temperature`` topics, as mavros
publishes them under ``imu/``), from the environment parameters, or from
``airframe.air_density_kgpm3``. Dry air is assumed: humidity lowers the density by at
most about 1 % on a hot, humid day.
"""

import math

#: The specific gas constant of dry air, J/(kg K).
DRY_AIR_GAS_CONSTANT = 287.05
#: The standard atmosphere at mean sea level (ISO 2533): pressure, Pa.
SEA_LEVEL_PRESSURE_PA = 101325.0
#: Celsius to kelvin.
ZERO_CELSIUS_K = 273.15
#: Pressures outside this range (Pa) are not air a multirotor flies in: rejected.
PRESSURE_RANGE_PA = (1.0e4, 1.2e5)
#: Temperatures outside this range (degC) are rejected.
TEMPERATURE_RANGE_C = (-90.0, 70.0)


def standard_pressure_pa(elevation_m: float) -> float:
    """Return the pressure of the standard atmosphere (troposphere) at an elevation."""
    return float(SEA_LEVEL_PRESSURE_PA * (1.0 - 2.25577e-5 * elevation_m) ** 5.25588)


def air_density_kgpm3(*, pressure_pa: float, temperature_c: float) -> float:
    """Return the density of dry air, rho = p / (R T)."""
    return pressure_pa / (DRY_AIR_GAS_CONSTANT * (temperature_c + ZERO_CELSIUS_K))


def plausible_pressure(pressure_pa: float) -> bool:
    """Whether a static pressure is finite and within :data:`PRESSURE_RANGE_PA`."""
    return math.isfinite(pressure_pa) and \
        PRESSURE_RANGE_PA[0] <= pressure_pa <= PRESSURE_RANGE_PA[1]


def plausible_temperature(temperature_c: float) -> bool:
    """Whether an air temperature is finite and within :data:`TEMPERATURE_RANGE_C`."""
    return math.isfinite(temperature_c) and \
        TEMPERATURE_RANGE_C[0] <= temperature_c <= TEMPERATURE_RANGE_C[1]
