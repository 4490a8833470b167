"""The loader: parameter files, overrides and validation with one-line errors."""

from pathlib import Path

import pytest

from uav_power_estimator.core.config import (
    config_from_mapping, load_config, parse_override, read_parameter_file)
from uav_power_estimator.core.errors import ParameterError
from uav_power_estimator.core.parameters import PARAMETERS


def _write(tmp_path: Path, body: str, name: str = 'airframe.yaml') -> Path:
    path = tmp_path / name
    path.write_text(body, encoding='utf-8')
    return path


def _table1_values(repo_root):
    return read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')


def test_table1_file(table1):
    af = table1.airframe
    assert (af.rotors, af.rotor_disc_area_m2, af.thrust_coefficient) == (4, 0.214, 0.001195)
    assert af.fuselage_flat_plate_area_vertical_m2 == 0.377
    assert table1.vertical_variant == 'paper'
    assert table1.warnings == ()
    assert table1.liu2017.k1 == 0.8554


def test_nested_and_dotted_keys_are_the_same(tmp_path, repo_root):
    values = _table1_values(repo_root)
    lines = ['/**:', '  ros__parameters:']
    lines += [f'    {name}: {value!r}' if not isinstance(value, str)
              else f'    {name}: {value}' for name, value in values.items()]
    config = load_config(_write(tmp_path, '\n'.join(lines) + '\n'))
    assert config.values == load_config(repo_root / 'config' / 'paper_table1.yaml').values


def test_overrides_win(repo_root):
    config = load_config(repo_root / 'config' / 'paper_table1.yaml',
                         ['airframe.payload_kg=0.5', 'model.vertical_variant=continuous',
                          'airframe.rotors=6'])
    assert config.airframe.payload_kg == 0.5
    assert config.vertical_variant == 'continuous'
    assert config.airframe.rotors == 6
    assert config.airframe.weight_n == pytest.approx((2.03943243 + 0.5) * 9.80665)


def test_v0_is_derived_when_not_given(repo_root):
    values = _table1_values(repo_root)
    values['airframe.hover_induced_velocity_mps'] = 0.0
    af = config_from_mapping(values).airframe
    assert af.v0_mps == pytest.approx(af.per_rotor_hover_induced_velocity_mps)
    assert af.v0_mps == pytest.approx(3.1623, abs=1e-3)
    del values['airframe.hover_induced_velocity_mps']
    assert config_from_mapping(values).airframe.v0_mps == pytest.approx(af.v0_mps)


@pytest.mark.parametrize('name', [spec.name for spec in PARAMETERS if spec.required])
def test_missing_required_key_is_named(repo_root, name):
    values = _table1_values(repo_root)
    del values[name]
    with pytest.raises(ParameterError, match=f'missing required parameter {name}$'):
        config_from_mapping(values, source='x.yaml')


@pytest.mark.parametrize('name, value, message', [
    ('airframe.rotor_disc_area_m2', -0.2, 'must be > 0'),
    ('airframe.rotors', 0, 'must be >= 1'),
    ('airframe.rotors', 4.5, 'must be of type int'),
    ('airframe.mass_kg', 'heavy', 'must be of type float'),
    ('airframe.air_density_kgpm3', float('nan'), 'must be finite'),
    ('model.vertical_variant', 'exact', 'must be one of paper, continuous'),
    ('airframe.payload_kg', -1.0, 'must be >= 0'),
])
def test_invalid_values_are_named(repo_root, name, value, message):
    values = _table1_values(repo_root)
    values[name] = value
    with pytest.raises(ParameterError) as caught:
        config_from_mapping(values, source='x.yaml')
    text = str(caught.value)
    assert text.startswith(f'x.yaml: {name} ') and message in text and '\n' not in text


def test_odd_rotor_count_warns(repo_root):
    values = _table1_values(repo_root)
    values['airframe.rotors'] = 3
    config = config_from_mapping(values)
    assert config.airframe.rotors == 3
    assert len(config.warnings) == 1 and 'even' in config.warnings[0]


def test_unknown_core_key_suggests_the_right_one(repo_root):
    values = _table1_values(repo_root)
    values['airframe.rotor'] = 4
    with pytest.raises(ParameterError, match=r'did you mean airframe.rotors\?'):
        config_from_mapping(values)


def test_keys_outside_core_namespaces_are_kept(repo_root):
    values = _table1_values(repo_root)
    values['use_sim_time'] = True
    assert config_from_mapping(values).extra == {'use_sim_time': True}


@pytest.mark.parametrize('body, message', [
    ('a: [1, 2\n', 'not valid YAML at line'),
    ('- 1\n- 2\n', 'not a ROS 2 parameter file'),
    ('/**:\n  rotors: 4\n', 'has no ros__parameters'),
    ('/**:\n  ros__parameters: 4\n', 'is not a mapping'),
])
def test_malformed_files(tmp_path, body, message):
    path = _write(tmp_path, body)
    with pytest.raises(ParameterError, match=message) as caught:
        load_config(path)
    assert str(caught.value).startswith(str(path))


def test_unreadable_file(tmp_path):
    with pytest.raises(ParameterError, match='cannot read parameter file'):
        load_config(tmp_path / 'missing.yaml')


@pytest.mark.parametrize('text, expected', [
    ('airframe.rotors=6', ('airframe.rotors', 6)),
    ('airframe.payload_kg=0.25', ('airframe.payload_kg', 0.25)),
    ('model.vertical_variant = paper', ('model.vertical_variant', 'paper')),
])
def test_parse_override(text, expected):
    assert parse_override(text) == expected


@pytest.mark.parametrize('text', ['airframe.rotors', '=4', 'airframe.rotors=[4]',
                                  'airframe.rotors=', 'airframe.rotors={a: 1}'])
def test_bad_overrides(text):
    with pytest.raises(ParameterError):
        parse_override(text)


def test_override_of_unknown_name(repo_root):
    with pytest.raises(ParameterError, match='unknown parameter airframe.rotorz'):
        load_config(repo_root / 'config' / 'paper_table1.yaml', ['airframe.rotorz=4'])


def test_every_config_file_loads_and_documents_its_keys(repo_root):
    """Each key of each shipped file has a comment above it, with a default."""
    files = sorted((repo_root / 'config').glob('*.yaml'))
    assert files
    for path in files:
        load_config(path)
        lines = path.read_text(encoding='utf-8').splitlines()
        for i, line in enumerate(lines):
            stripped = line.strip()
            is_leaf = (stripped and not stripped.startswith('#') and ':' in stripped
                       and not stripped.endswith(':'))
            if is_leaf:
                above = [entry.strip() for entry in lines[max(0, i - 4):i]]
                comments = ' '.join(entry for entry in above if entry.startswith('#'))
                assert comments, f'{path.name}:{i + 1} {stripped} has no comment'
                assert '(' in comments, f'{path.name}:{i + 1} comment names no default'


def test_shipped_files_agree_with_the_parameter_table(repo_root):
    """
    Each key's comment states the table's unit and default: one home for both.

    The generated files (dji_matrice100*.yaml) start each comment with the table's own
    text; the hand-written paper_table1.yaml says ``[unit] (default)`` in its own words.
    """
    import re

    import yaml

    from uav_power_estimator.core.parameters import PARAMETERS_BY_NAME
    from uav_power_estimator.core.yamlfile import generated_comment, parameter_comments
    for path in sorted((repo_root / 'config').glob('*.yaml')):
        comments = parameter_comments(path)
        assert set(comments) == set(read_parameter_file(path)), path.name
        for name, text in comments.items():
            spec = PARAMETERS_BY_NAME[name]
            where = f'{path.name}: {name}'
            if path.name != 'paper_table1.yaml':
                assert text.startswith(generated_comment(spec)), where
                continue
            found = re.search(r'\[([^\]]*)\] \(([^)]*)\)', text)
            assert found, f'{where}: no [unit] (default) in {text!r}'
            unit, default = found.group(1), found.group(2).split(' = ')[0]
            expected_unit = (' | '.join(spec.choices) if spec.choices
                             else spec.unit or '-')
            assert unit == expected_unit, f'{where}: unit [{unit}], table {expected_unit}'
            if spec.required:
                assert default == 'required', where
            else:
                assert spec.validate(yaml.safe_load(default)) == spec.default, \
                    f'{where}: default ({default}), table {spec.default!r}'


def test_notes_survive_a_rewrite(tmp_path, repo_root):
    from uav_power_estimator.core.yamlfile import read_parameter_notes, write_parameter_file
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')
    notes = {'airframe.mass_kg': 'Source: the scales in the lab, weighed twice.',
             'battery.energy_wh': 'Estimated.'}
    first, second = tmp_path / 'a.yaml', tmp_path / 'b.yaml'
    write_parameter_file(first, values, notes=notes)
    assert read_parameter_notes(first) == notes
    write_parameter_file(second, values, notes=read_parameter_notes(first))
    assert second.read_text() == first.read_text()
    assert read_parameter_file(second) == read_parameter_file(first)


def test_a_rewrite_keeps_the_header_whole(tmp_path, repo_root):
    from uav_power_estimator.core.yamlfile import (
        read_parameter_header, read_parameter_notes, write_parameter_file)
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')
    header = ['A fitted file, line one;', '', '  indented: line three.', 'line four']
    first = tmp_path / 'a.yaml'
    write_parameter_file(first, values, header=header)
    assert read_parameter_header(first) == header
    assert read_parameter_header(repo_root / 'config' / 'dji_matrice100.yaml')[0].startswith(
        'DJI Matrice 100')
    assert read_parameter_notes(first) == {}


def test_the_shipped_airframe_file_is_what_the_writer_writes(repo_root):
    # Hand edits drift from the layout (order, wrapping) that a refit would write: the
    # fitted file is written by render_parameter_file from its own values, header and
    # notes, so that a refit's diff shows only what it changed. (The base file is written
    # by hand: its physical parameters and their sources.)
    from uav_power_estimator.core.yamlfile import (
        read_parameter_header, read_parameter_notes, render_parameter_file)
    path = repo_root / 'config' / 'dji_matrice100.yaml'
    rendered = render_parameter_file(read_parameter_file(path), notes=read_parameter_notes(path),
                                     header=read_parameter_header(path))
    assert rendered == path.read_text(encoding='utf-8')


def test_shipped_airframe_file_carries_its_sources(repo_root):
    from uav_power_estimator.core.yamlfile import read_parameter_notes
    base = read_parameter_notes(repo_root / 'config' / 'dji_matrice100_base.yaml')
    fitted = read_parameter_notes(repo_root / 'config' / 'dji_matrice100.yaml')
    assert base['airframe.mass_kg'].startswith('Source:')
    for name, note in base.items():
        assert fitted.get(name) == note, name


@pytest.mark.parametrize('regime', ['ascent', 'descent'])
def test_a_fitted_file_whose_vertical_constant_term_is_not_positive_is_refused(
        repo_root, regime):
    with pytest.raises(ParameterError, match=rf'model.{regime}.c6 .* is 0: a climb at zero'):
        load_config(repo_root / 'config' / 'dji_matrice100.yaml', [f'model.{regime}.c6=0'])


def test_a_curve_beyond_any_multirotors_speed_is_refused():
    from uav_power_estimator.core.study import parse_speed_range
    with pytest.raises(ParameterError, match=r'STOP beyond 1e\+06 m/s'):
        parse_speed_range('1e300:1e300:1')
    assert parse_speed_range('0:1e6:1e4')[-1] == 1.0e6


def test_a_reliable_reader_for_the_px4_profile_is_refused_with_the_reason(repo_root):
    with pytest.raises(ParameterError, match='writes best effort, which a reliable reader'):
        load_config(repo_root / 'config' / 'paper_table1.yaml',
                    ['input_profile=px4', 'sensor_qos_reliability=reliable'])
    assert load_config(repo_root / 'config' / 'paper_table1.yaml',
                       ['input_profile=px4']).estimator.input_profile == 'px4'
