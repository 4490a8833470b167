"""
Typed settings of the parameter namespaces, one class per namespace, built once.

:func:`.config.config_from_mapping` builds each from the validated values with
:func:`settings_of`: a field is its key minus the namespace's prefix, with dots as
underscores (``model.forward.c1`` is :attr:`ModelSettings.forward_c1`). The defaults come
from the parameter table, and ``test/core/test_namespaces.py`` holds each class's fields
to the table's keys, so code reads a parameter one way: as a typed field.
"""

from dataclasses import dataclass
from typing import Any, Mapping, Optional, Tuple, Type, TypeVar

from .battery_circuit import Circuit
from .parameters import default_of

T = TypeVar('T')


def settings_of(cls: Type[T], prefix: str, values: Mapping[str, Any]) -> T:
    """
    Build the settings class ``cls`` of the namespace ``prefix`` from validated values.

    :param cls: a dataclass whose fields are the namespace's keys minus ``prefix.``.
    :param prefix: the namespace (``battery``).
    :param values: validated values by full name; keys of other namespaces are passed over.
    """
    start = prefix + '.'
    return cls(**{name[len(start):].replace('.', '_'): value
                  for name, value in values.items() if name.startswith(start)})


@dataclass(frozen=True)
class BatterySettings:
    """
    The pack (``battery.*``).

    Each field is a key of the parameter table, which describes it.
    """

    energy_wh: float = default_of('battery.energy_wh')
    nominal_voltage_v: float = default_of('battery.nominal_voltage_v')
    reserve_fraction: float = default_of('battery.reserve_fraction')
    initial_state_of_charge: float = default_of('battery.initial_state_of_charge')
    cells: int = default_of('battery.cells')
    capacity_ah: float = default_of('battery.capacity_ah')
    internal_resistance_ohm: float = default_of('battery.internal_resistance_ohm')
    branch_resistance_ohm: float = default_of('battery.branch_resistance_ohm')
    branch_time_constant_s: float = default_of('battery.branch_time_constant_s')
    cutoff_cell_voltage_v: float = default_of('battery.cutoff_cell_voltage_v')
    reserve_time_s: float = default_of('battery.reserve_time_s')
    rest_voltage_weight: float = default_of('battery.rest_voltage_weight')
    reference_temperature_c: float = default_of('battery.reference_temperature_c')
    resistance_activation_energy_kj_per_mol: float = default_of(
        'battery.resistance_activation_energy_kj_per_mol')
    cell_curve_v_soc_000: float = default_of('battery.cell_curve_v.soc_000')
    cell_curve_v_soc_010: float = default_of('battery.cell_curve_v.soc_010')
    cell_curve_v_soc_020: float = default_of('battery.cell_curve_v.soc_020')
    cell_curve_v_soc_030: float = default_of('battery.cell_curve_v.soc_030')
    cell_curve_v_soc_040: float = default_of('battery.cell_curve_v.soc_040')
    cell_curve_v_soc_050: float = default_of('battery.cell_curve_v.soc_050')
    cell_curve_v_soc_060: float = default_of('battery.cell_curve_v.soc_060')
    cell_curve_v_soc_070: float = default_of('battery.cell_curve_v.soc_070')
    cell_curve_v_soc_080: float = default_of('battery.cell_curve_v.soc_080')
    cell_curve_v_soc_090: float = default_of('battery.cell_curve_v.soc_090')
    cell_curve_v_soc_100: float = default_of('battery.cell_curve_v.soc_100')

    @property
    def cell_curve_v(self) -> Tuple[float, ...]:
        """Return the cell curve's knots, state of charge 0 to 1."""
        return tuple(getattr(self, f'cell_curve_v_soc_{k:03d}') for k in range(0, 101, 10))

    @property
    def pack_capacity_ah(self) -> float:
        """Return the capacity: ``capacity_ah``, else energy over nominal voltage, else 0."""
        if self.capacity_ah > 0.0:
            return self.capacity_ah
        if self.energy_wh > 0.0 and self.nominal_voltage_v > 0.0:
            return self.energy_wh / self.nominal_voltage_v
        return 0.0

    def circuit(self) -> Optional[Circuit]:
        """Return the pack's circuit, or None when the reserve rule applies."""
        capacity = self.pack_capacity_ah
        if self.cells <= 0 or not capacity > 0.0:
            return None
        return Circuit(cells=self.cells, capacity_ah=capacity,
                       cell_curve_v=self.cell_curve_v,
                       resistance_ohm=self.internal_resistance_ohm,
                       branch_resistance_ohm=self.branch_resistance_ohm,
                       branch_time_constant_s=self.branch_time_constant_s,
                       cutoff_cell_v=self.cutoff_cell_voltage_v)


@dataclass(frozen=True)
class ModelSettings:
    """
    Which model and which coefficients (``model.*``); see the parameter table.

    Each field is a key of the parameter table, which describes it.
    """

    vertical_variant: str = default_of('model.vertical_variant')
    coefficients: str = default_of('model.coefficients')
    reference_weight_n: float = default_of('model.reference_weight_n')
    reference_density_kgpm3: float = default_of('model.reference_density_kgpm3')
    forward_c1: float = default_of('model.forward.c1')
    forward_c2: float = default_of('model.forward.c2')
    forward_c3: float = default_of('model.forward.c3')
    forward_c4: float = default_of('model.forward.c4')
    forward_c5: float = default_of('model.forward.c5')
    ascent_c6: float = default_of('model.ascent.c6')
    ascent_c7: float = default_of('model.ascent.c7')
    ascent_c8: float = default_of('model.ascent.c8')
    ascent_c9: float = default_of('model.ascent.c9')
    descent_c6: float = default_of('model.descent.c6')
    descent_c7: float = default_of('model.descent.c7')
    descent_c8: float = default_of('model.descent.c8')
    descent_c9: float = default_of('model.descent.c9')
    kinetic_energy_gain: float = default_of('model.kinetic_energy_gain')
    acceleration_window_s: float = default_of('model.acceleration_window_s')
    power_lead_s: float = default_of('model.power_lead_s')
    thrust_exponent: float = default_of('model.thrust_exponent')
    specific_force_time_constant_s: float = default_of('model.specific_force_time_constant_s')

    def forward(self) -> Tuple[float, ...]:
        """Return fitted C1..C5 of level flight."""
        return (self.forward_c1, self.forward_c2, self.forward_c3, self.forward_c4,
                self.forward_c5)

    def vertical(self, regime: str) -> Tuple[float, ...]:
        """Return fitted C6..C9 of ``ascent`` or ``descent``."""
        return tuple(float(getattr(self, f'{regime}_c{i}')) for i in range(6, 10))


@dataclass(frozen=True)
class EnvironmentSettings:
    """
    The air flown in (``environment.*``).

    Each field is a key of the parameter table, which describes it.
    """

    density_source: str = default_of('environment.density_source')
    temperature_c: float = default_of('environment.temperature_c')
    pressure_pa: float = default_of('environment.pressure_pa')
    elevation_m: float = default_of('environment.elevation_m')


@dataclass(frozen=True)
class LearningSettings:
    """
    Learning in flight (``learning.*``); :class:`.learning.LearnedState` is its state.

    Each field is a key of the parameter table, which describes it.
    """

    enabled: bool = default_of('learning.enabled')
    initial_file: str = default_of('learning.initial_file')
    output_file: str = default_of('learning.output_file')
    hover_power_scale: float = default_of('learning.hover_power_scale')
    hover_power_scale_sd: float = default_of('learning.hover_power_scale_sd')
    forward_power_offset: float = default_of('learning.forward_power_offset')
    forward_power_offset_sd: float = default_of('learning.forward_power_offset_sd')
    climb_power_scale: float = default_of('learning.climb_power_scale')
    climb_power_scale_sd: float = default_of('learning.climb_power_scale_sd')
    descent_power_scale: float = default_of('learning.descent_power_scale')
    descent_power_scale_sd: float = default_of('learning.descent_power_scale_sd')
    power_noise_fraction: float = default_of('learning.power_noise_fraction')
    max_dynamic_fraction: float = default_of('learning.max_dynamic_fraction')
    flight_to_flight_fraction: float = default_of('learning.flight_to_flight_fraction')
    drift_per_hour: float = default_of('learning.drift_per_hour')
    wind_sd_mps: float = default_of('learning.wind_sd_mps')
    wind_drift_mps_per_min: float = default_of('learning.wind_drift_mps_per_min')
    wind_publish_sd_mps: float = default_of('learning.wind_publish_sd_mps')
    samples: int = default_of('learning.samples')
    learned_on: str = default_of('learning.learned_on')
