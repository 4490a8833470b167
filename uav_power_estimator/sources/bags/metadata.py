"""
What a bag's metadata says of its flight: the custom data of rosbag2's metadata.yaml.

The converters and ``uav-power import`` write the flight's payload, battery and commanded
speed there (``custom_data``); fit, fleet and the demo read them back.
"""

import math
from pathlib import Path
from typing import Dict, Optional, Union

import yaml

from .reader import BagError
from ...core.rosyaml import safe_load_yaml


def bag_custom_data(path: Union[str, Path]) -> Dict[str, str]:
    """
    Return the custom_data of a rosbag2's metadata.yaml (``{}`` when there is none).

    :raises BagError: when metadata.yaml exists but is not UTF-8 YAML of the rosbag2 shape.
    """
    metadata = Path(path) / 'metadata.yaml'
    if not metadata.is_file():
        return {}
    try:
        info = safe_load_yaml(metadata.read_text(encoding='utf-8'))
    except OSError as error:
        raise BagError(f'{metadata}: cannot read: {error.strerror or error}') from None
    except UnicodeDecodeError as error:
        raise BagError(f'{metadata}: not UTF-8 (byte {error.start})') from None
    except (yaml.YAMLError, RecursionError):
        raise BagError(f'{metadata}: not valid YAML') from None
    bagfile = info.get('rosbag2_bagfile_information') if isinstance(info, dict) else None
    if not isinstance(bagfile, dict):
        raise BagError(f'{metadata}: no rosbag2_bagfile_information mapping')
    custom = bagfile.get('custom_data') or {}
    return {str(k): str(v) for k, v in custom.items()} if isinstance(custom, dict) else {}


#: Bag metadata key holding the flight's payload in kg (see ``uav-power import-cmu``).
PAYLOAD_KEY = 'payload_kg'
#: Bag metadata keys of the flight's pack and its state of charge before and after the
#: flight, 0 to 1 (``import-cmu`` writes them from the flight sheet; the pack's fit reads
#: them).
BATTERY_ID_KEY = 'battery_id'
SOC_START_KEY = 'state_of_charge_start'
SOC_END_KEY = 'state_of_charge_end'


def bag_payload_kg(path: Union[str, Path]) -> Optional[float]:
    """
    Return the payload a bag's metadata records (custom_data ``payload_kg``), or None.

    :raises BagError: when the recorded payload is not a finite number.
    """
    text = bag_custom_data(path).get(PAYLOAD_KEY)
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise BagError(f'{path}: metadata {PAYLOAD_KEY} {text!r} is not a number')
    return value
