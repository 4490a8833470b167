"""
Property-based tests (hypothesis): every input ends in a result or in our one-line error.

- ROS 2 scalar typing against the C library's own strtol and strtod, which rcl uses;
- the parameter loader and the ``--param`` parser on generated text and YAML;
- the CDR field decoders on random and truncated bytes, against rosbags' deserialiser;
- replay on damaged bags: flipped bytes, truncation, shuffled stamps and time gaps.

Each run is bounded: hypothesis' deadline per example where the work is small, and a
whole-run timeout for the replay of damaged bags.
"""

import ctypes
import ctypes.util
import math
import random
import time

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from uav_power_estimator.core import rosyaml
from uav_power_estimator.core.config import (
    config_from_mapping, parse_override, read_parameter_file, read_parameter_sections)
from uav_power_estimator.core.errors import ParameterError, UavPowerError
from uav_power_estimator.jobs.replay import replay_bag
from uav_power_estimator.sources.bags.decode import (
    decode_battery, decode_imu, decode_velocity, decode_wind, OtherEncoding)
from uav_power_estimator.sources.bags.reader import DECODE_ERRORS, jazzy_typestore
from uav_power_estimator.sources.bags.writer import (
    battery_state, imu, twist_stamped, vector3_stamped, write_messages)
import yaml

_LIBC_NAME = ctypes.util.find_library('c')
_LIBC = ctypes.CDLL(_LIBC_NAME, use_errno=True) if _LIBC_NAME else None
NUMERIC = '0123456789xXabcdefABCDEFpPeE.+- infINFnaNy_:\t'


def _rcl_value(text: str):
    """Type ``text`` exactly as rcl_yaml_param_parser's get_value does, through libc."""
    if text in ('Y', 'y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON'):
        return True
    if text in ('N', 'n', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off', 'OFF'):
        return False
    data = text.encode()
    buffer = ctypes.create_string_buffer(data)
    end = ctypes.c_char_p()
    for function, kind in ((_LIBC.strtol, int), (_LIBC.strtod, float)):
        if kind is float and text in rosyaml._SPECIAL_FLOATS:
            return rosyaml._SPECIAL_FLOATS[text]
        ctypes.set_errno(0)
        value = (function(buffer, ctypes.byref(end), 0) if kind is int
                 else function(buffer, ctypes.byref(end)))
        consumed = ctypes.cast(end, ctypes.c_void_p).value - ctypes.addressof(buffer)
        if ctypes.get_errno() == 0 and data and consumed == len(data):
            return kind(value)
    return text


@pytest.mark.skipif(_LIBC is None, reason='no C library found to compare with')
@settings(max_examples=3000, deadline=None)
@given(st.text(alphabet=NUMERIC, max_size=12))
def test_scalars_are_typed_as_rcl_types_them(text):
    _LIBC.strtol.restype = ctypes.c_long
    _LIBC.strtol.argtypes = [ctypes.c_char_p, ctypes.POINTER(ctypes.c_char_p), ctypes.c_int]
    _LIBC.strtod.restype = ctypes.c_double
    _LIBC.strtod.argtypes = [ctypes.c_char_p, ctypes.POINTER(ctypes.c_char_p)]
    ours, theirs = rosyaml.ros_scalar(text), _rcl_value(text)
    assert type(ours) is type(theirs), (text, ours, theirs)
    assert ours == theirs or (isinstance(ours, float) and math.isnan(ours)
                              and math.isnan(theirs)), (text, ours, theirs)


@given(st.one_of(st.booleans(), st.integers(-2 ** 63, 2 ** 63 - 1),
                 st.floats(allow_nan=False), st.text(max_size=20)))
def test_a_literal_reads_back_as_the_same_typed_value(value):
    assert rosyaml.load(f'a: {rosyaml.literal(value)}\n', source='x') == {'a': value}


_SCALARS = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(),
                     st.text(max_size=8))
_TREES = st.recursive(_SCALARS, lambda children: st.one_of(
    st.lists(children, max_size=4),
    st.dictionaries(st.text(max_size=6), children, max_size=4)), max_leaves=20)


@settings(max_examples=300, deadline=2000, suppress_health_check=[HealthCheck.too_slow])
@given(_TREES, st.integers(0, 10_000), st.text(max_size=6))
def test_any_yaml_loads_or_is_one_line(tmp_path_factory, tree, cut, noise):
    text = yaml.safe_dump({'/**': {'ros__parameters': tree}} if random.random() < 0.5
                          else tree, allow_unicode=True)
    text = text[:cut] + noise + text[cut:]
    path = tmp_path_factory.mktemp('yaml') / 'p.yaml'
    path.write_text(text, encoding='utf-8')
    try:
        values = read_parameter_file(path)
        config_from_mapping(values, source=str(path))
    except ParameterError as error:
        assert '\n' not in str(error) and str(error).startswith(str(path))


@settings(max_examples=50, deadline=5000)
@given(st.integers(1, 12), st.integers(2, 12))
def test_alias_expansion_is_refused_in_bounded_time(levels, width):
    lines = ['a: &a ["lol"]']
    for level in range(levels):
        previous, name = f'l{level}' if level else 'a', f'l{level + 1}'
        lines.append(f'{name}: &{name} [' + ', '.join([f'*{previous}'] * width) + ']')
    started = time.perf_counter()
    with pytest.raises(ParameterError, match='alias'):
        rosyaml.load('\n'.join(lines) + '\n', source='bomb.yaml')
    assert time.perf_counter() - started < 1.0


@given(st.text(max_size=30))
def test_param_overrides_parse_or_are_one_line(text):
    try:
        name, value = parse_override(text)
    except ParameterError as error:
        assert '\n' not in str(error)
    else:
        assert name and not isinstance(value, (list, dict))


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=300))
def test_sections_of_random_bytes_load_or_are_one_line(tmp_path_factory, data):
    path = tmp_path_factory.mktemp('bytes') / 'p.yaml'
    path.write_bytes(data)
    try:
        read_parameter_sections(path)
    except ParameterError as error:
        assert '\n' not in str(error)


_FINITE = st.floats(-1e6, 1e6, allow_nan=False)
_DECODERS = {
    'geometry_msgs/msg/TwistStamped': (
        decode_velocity, lambda t, x, y, z: twist_stamped(t, x, y, z),
        lambda m: (m.twist.linear.x, m.twist.linear.y, m.twist.linear.z)),
    'geometry_msgs/msg/Vector3Stamped': (
        decode_wind, lambda t, x, y, z: vector3_stamped(t, x, y, z),
        lambda m: (m.vector.x, m.vector.y, m.vector.z)),
    'sensor_msgs/msg/BatteryState': (
        decode_battery, lambda t, x, y, z: battery_state(t, abs(x), y, charge=z),
        lambda m: (m.voltage, m.current, m.charge)),
    'sensor_msgs/msg/Imu': (
        decode_imu, lambda t, x, y, z: imu(t, (x, y, z), orientation=(x, z, y, 1.0),
                                           angular_velocity=(z, y, x)),
        lambda m: (m.linear_acceleration.x, m.linear_acceleration.y,
                   m.linear_acceleration.z)),
}


def _fields(sample, msgtype):
    if msgtype == 'sensor_msgs/msg/BatteryState':
        return (sample.voltage_v, sample.current_a, sample.charge_ah)
    return (sample.x, sample.y, sample.z)


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(sorted(_DECODERS)), st.floats(0, 2e9), _FINITE, _FINITE, _FINITE,
       st.text(max_size=12), st.integers(0, 400), st.binary(max_size=8))
def test_field_decoders_agree_with_rosbags_or_raise_our_error(msgtype, stamp, x, y, z, frame,
                                                              cut, tail):
    decode, make, expected_fields = _DECODERS[msgtype]
    store = jazzy_typestore()
    message = make(stamp, x, y, z)
    message.header.frame_id = frame
    raw = bytes(store.serialize_cdr(message, msgtype))
    # Whole: both read the same values (BatteryState holds float32).
    sample = decode(memoryview(raw), 0.0)
    truth = expected_fields(store.deserialize_cdr(raw, msgtype))
    assert _fields(sample, msgtype) == pytest.approx(truth, nan_ok=True)
    # Bytes after a whole message are ignored (rosbags refuses them, the fields are intact).
    assert _fields(decode(memoryview(raw + tail), 0.0), msgtype) == pytest.approx(
        truth, nan_ok=True)
    # Truncated, or truncated with bytes appended: where rosbags reads the damaged bytes,
    # ours reads the same values or raises one of the errors the reader counts as
    # undecodable; where rosbags refuses them, ours refuses them too.
    if cut >= len(raw):
        return
    damaged = raw[:cut] + tail
    try:
        theirs = expected_fields(store.deserialize_cdr(damaged, msgtype))
    except Exception:  # noqa: B902  (whatever rosbags raises)
        theirs = None
    try:
        ours = _fields(decode(memoryview(damaged), 0.0), msgtype)
    except (OtherEncoding, *DECODE_ERRORS):
        ours = None
    if theirs is None:
        # rosbags also refuses a whole message followed by bytes: only a buffer shorter
        # than the message is certainly damaged.
        assert ours is None or len(damaged) >= len(raw), (damaged, ours)
    elif ours is not None:
        assert ours == pytest.approx(theirs, nan_ok=True)


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(sorted(_DECODERS)), st.binary(max_size=120))
def test_field_decoders_on_random_bytes_return_or_raise_our_error(msgtype, data):
    decode = _DECODERS[msgtype][0]
    try:
        decode(memoryview(data), 0.0)
    except (OtherEncoding, *DECODE_ERRORS):
        pass


def _flight_messages(seed: int, *, shuffle: bool, gap_s: float):
    rng = np.random.default_rng(seed)
    stamps = 1_700_000_000.0 + np.arange(60) * 0.1
    if gap_s:
        stamps[30:] += gap_s
    messages = []
    for i, t in enumerate(stamps):
        messages.append(('/velocity', 'geometry_msgs/msg/TwistStamped', int(t * 1e9),
                         twist_stamped(t, 4.0, 0.0, 0.5)))
        messages.append(('/battery', 'sensor_msgs/msg/BatteryState', int(t * 1e9) + 1000,
                         battery_state(t, 22.0, -20.0 - rng.normal(), percentage=0.8)))
    if shuffle:
        stamps_only = [m[3].header.stamp.sec for m in messages]
        rng.shuffle(stamps_only)
        for message, sec in zip(messages, stamps_only):
            message[3].header.stamp.sec = int(sec)
    return messages


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10_000), st.sampled_from(['flip', 'truncate', 'none']),
       st.booleans(), st.sampled_from([0.0, 1e5]), st.sampled_from(['sqlite3', 'mcap']))
def test_replay_of_a_damaged_bag_ends_in_a_result_or_one_error(tmp_path_factory, repo_root,
                                                               seed, damage, shuffle, gap_s,
                                                               storage):
    folder = tmp_path_factory.mktemp('damaged')
    bag = folder / 'bag'
    write_messages(bag, _flight_messages(seed, shuffle=shuffle, gap_s=gap_s), storage=storage)
    data_file = next(p for p in bag.iterdir() if p.suffix in ('.mcap', '.db3'))
    data = bytearray(data_file.read_bytes())
    rng = random.Random(seed)
    if damage == 'flip':
        for _ in range(rng.randint(1, 30)):
            index = rng.randrange(len(data))
            data[index] ^= 1 << rng.randrange(8)
    elif damage == 'truncate':
        data = data[:rng.randrange(len(data))]
    data_file.write_bytes(bytes(data))
    config = config_from_mapping(read_parameter_file(repo_root / 'config'
                                                     / 'paper_table1.yaml'))
    started = time.perf_counter()
    try:
        summary = replay_bag(bag, config, folder / 'out.csv', bag_out=folder / 'out_bag')
    except UavPowerError as error:
        assert '\n' not in str(error)
        assert not (folder / 'out.csv').exists() and not (folder / 'out_bag').exists()
    else:
        assert summary.rows >= 0
        lines = (folder / 'out.csv').read_text().splitlines()
        assert len(lines) == summary.rows + 1
    assert time.perf_counter() - started < 30.0
    assert sorted(p.name for p in folder.iterdir() if p.name.startswith('.')) == []
