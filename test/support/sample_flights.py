"""The shipped sample flights (data/sample/) that several test modules read."""

from uav_power_estimator.core.config import config_from_mapping, read_parameter_file
from uav_power_estimator.sources.bags.metadata import bag_custom_data

#: The shipped sample: flight number -> (commanded speed m/s, payload kg).
SAMPLE = {20: (8.0, 0.25), 60: (12.0, 0.25), 100: (12.0, 0.5), 110: (4.0, 0.0),
          221: (0.0, 0.0)}


def sample_bags(repo_root):
    """Return the shipped sample's bag folders by flight number (all must be there)."""
    folder = repo_root / 'data' / 'sample'
    bags = {n: folder / f'flight_{n:03d}' for n in SAMPLE}
    missing = [str(p) for p in bags.values() if not (p / 'metadata.yaml').is_file()]
    assert not missing, f'sample bags missing: {missing}'
    return bags


def cruise_flights(repo_root):
    """Yield (number, bag, shipped config with its payload) of the sample's cruise flights."""
    values = read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml')
    for number, bag in sample_bags(repo_root).items():
        if SAMPLE[number][0] == 0.0:
            continue  # the hover test flies at 3 m: no sample above 7 m
        yield number, bag, config_from_mapping(dict(values, **{
            'airframe.payload_kg': float(bag_custom_data(bag)['payload_kg'])}))
