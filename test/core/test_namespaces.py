"""The settings classes of the namespaces: their fields are the table's keys, built once."""

from dataclasses import fields, MISSING

import pytest

from uav_power_estimator.core.airframe import Airframe
from uav_power_estimator.core.config import load_config
from uav_power_estimator.core.liu2017 import Liu2017Coefficients
from uav_power_estimator.core.mission.settings import MissionSettings
from uav_power_estimator.core.namespaces import (
    BatterySettings, EnvironmentSettings, LearningSettings, ModelSettings, settings_of)
from uav_power_estimator.core.parameters import ALL_PARAMETERS, default_of

CLASSES = {'airframe': Airframe, 'battery': BatterySettings, 'environment': EnvironmentSettings,
           'learning': LearningSettings, 'liu2017': Liu2017Coefficients,
           'mission': MissionSettings, 'model': ModelSettings}


@pytest.mark.parametrize('prefix', sorted(CLASSES))
def test_the_fields_are_the_keys_of_the_namespace_minus_its_prefix(prefix):
    keys = [spec.name for spec in ALL_PARAMETERS if spec.name.startswith(prefix + '.')]
    names = [f.name for f in fields(CLASSES[prefix])]
    assert sorted(names) == sorted(k[len(prefix) + 1:].replace('.', '_') for k in keys)
    for f in fields(CLASSES[prefix]):
        key = f'{prefix}.' + next(k[len(prefix) + 1:] for k in keys
                                  if k[len(prefix) + 1:].replace('.', '_') == f.name)
        if f.default is not MISSING:  # a field with a default has the table's
            assert f.default == default_of(key), key


def test_settings_of_reads_the_namespace_and_passes_over_the_others():
    built = settings_of(BatterySettings, 'battery', {'battery.energy_wh': 99.0,
                                                     'battery.reserve_fraction': 0.3,
                                                     'model.coefficients': 'fitted'})
    assert built == BatterySettings(energy_wh=99.0, reserve_fraction=0.3)


def test_the_loader_builds_each_namespace_from_the_file_and_the_overrides(repo_root):
    config = load_config(repo_root / 'config' / 'dji_matrice100.yaml',
                         ['battery.energy_wh=123.5', 'environment.temperature_c=-4',
                          'learning.enabled=false', 'model.power_lead_s=0.25'])
    assert config.battery.energy_wh == 123.5
    assert config.environment.temperature_c == -4.0
    assert config.learning.enabled is False
    assert config.model.power_lead_s == 0.25
    assert config.model.coefficients == 'fitted'
    assert config.model.forward_c1 == config.values['model.forward.c1']
