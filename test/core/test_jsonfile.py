"""JSON outputs: indented, null for what JSON cannot hold, a list's items a line each."""

import json
import math

import numpy as np
import pytest

from uav_power_estimator.core.jsonfile import encode_safe, iter_json, json_safe, write_json


def test_a_document_is_written_as_json_with_null_for_nan_and_infinities(tmp_path):
    document = {'a': 1.0, 'nan': math.nan, 'numpy': np.float64(2.5), 'count': np.int64(3),
                'list': [1, -math.inf, {'x': math.nan}], 'nested': {'empty': [], 'm': {}},
                'legs': [{'kind': 'fly', 'energy_wh': 1.25}] * 3, 'text': 'é "quoted"'}
    path = tmp_path / 'out.json'
    write_json(path, document)
    text = path.read_text(encoding='utf-8')
    assert json.loads(text) == json_safe(document) == {
        'a': 1.0, 'nan': None, 'numpy': 2.5, 'count': 3, 'list': [1, None, {'x': None}],
        'nested': {'empty': [], 'm': {}}, 'legs': [{'kind': 'fly', 'energy_wh': 1.25}] * 3,
        'text': 'é "quoted"'}
    # Each leg on a line of its own, indented under its key.
    assert '\n    {"kind": "fly", "energy_wh": 1.25},\n' in text
    assert text.endswith('}\n') and ''.join(iter_json(document)) + '\n' == text


@pytest.mark.parametrize('value', [
    {'a': 1.5, 'b': [1, 2, None], 'c': 'x', 'd': True},
    {'nan': float('nan'), 'inf': [float('inf'), -float('inf')]},
    {'numpy': [np.float64(0.1), np.int64(3), np.float32(2.5)], 'nan': np.float64('nan')},
    [np.float64(1e-300), 0.1 + 0.2],
    'é "quoted" \u2603', None, 3, {1: 'int key', 'deep': [[[{}]], []]}, (1, 2.0),
])
def test_the_fast_encoding_is_the_safe_one(value):
    # encode_safe skips json_safe's copy when the encoder takes the value as it is.
    assert encode_safe(value) == json.dumps(json_safe(value), allow_nan=False)


def test_the_encoder_made_once_says_what_json_dumps_says_and_keeps_no_state():
    from uav_power_estimator.core.jsonfile import _encode
    for value in ({'a': [1.5, None]}, 'x', [], {'b': {'c': 0.30000000000000004}}):
        assert _encode(value) == json.dumps(value, allow_nan=False)
    for bad in (float('nan'), {'a': [float('inf')]}, {'o': object()}):
        with pytest.raises((ValueError, TypeError)):
            _encode(bad)
        assert _encode({'after': 1}) == '{"after": 1}'  # a refusal leaves nothing behind
