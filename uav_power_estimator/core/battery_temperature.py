"""
The pack's resistances at a temperature: the Arrhenius rule.

The resistances R0 and R1 of the circuit (:mod:`.battery_circuit`) hold at the reference
temperature ``T_ref`` (``battery.reference_temperature_c``, the temperature of the
flights they were fitted on). At a pack temperature ``T`` each is scaled by

    R(T) / R(T_ref) = exp(Ea / R_gas * (1 / T - 1 / T_ref)),      T in kelvin,

with ``Ea`` the activation energy (``battery.resistance_activation_energy_kj_per_mol``),
as PVsyst's lithium-ion internal-resistance model does. Its default (the parameter
table's) doubles the resistance from 25 to 0 C, a common figure for lithium-ion pouch
cells; it is not fitted, since no flight the project has records the pack's temperature.
A cold pack thus sags more and reaches its cutoff with more charge left. The cell curve
and the capacity are kept: their change with temperature is not modelled.
"""

import dataclasses
import math

from .battery_circuit import Circuit

#: The molar gas constant, J / (mol K).
GAS_CONSTANT_J_PER_MOL_K = 8.314462618
#: 0 C in kelvin.
ZERO_C_K = 273.15
#: The pack temperatures the rule is used over, C (a lithium pack's discharge range).
TEMPERATURE_RANGE_C = (-40.0, 80.0)


def resistance_factor(temperature_c: float, *, reference_c: float,
                      activation_kj_per_mol: float) -> float:
    """Return ``R(T) / R(T_ref)`` by the Arrhenius rule (the module's formula)."""
    slope_k = 1000.0 * activation_kj_per_mol / GAS_CONSTANT_J_PER_MOL_K
    return math.exp(slope_k * (1.0 / (temperature_c + ZERO_C_K)
                               - 1.0 / (reference_c + ZERO_C_K)))


def with_resistance_factor(circuit: Circuit, factor: float) -> Circuit:
    """Return the circuit with R0 and R1 times ``factor`` (:func:`resistance_factor`)."""
    return dataclasses.replace(circuit, resistance_ohm=circuit.resistance_ohm * factor,
                               branch_resistance_ohm=circuit.branch_resistance_ohm * factor)


__all__ = ['GAS_CONSTANT_J_PER_MOL_K', 'resistance_factor',
           'TEMPERATURE_RANGE_C', 'with_resistance_factor']
