"""What ``uav-power fleet`` takes as flights and as a scheduler, before any flight is read."""

import shutil

import pytest

from uav_power_estimator.cli.common import UsageError
from uav_power_estimator.cli.fleet import check_scheduler, expand_flights


def test_a_folder_of_loose_bag_files_holds_flights_and_a_bag_folder_is_one(repo_root,
                                                                           tmp_path):
    sample = repo_root / 'data' / 'sample'
    loose = tmp_path / 'loose'
    loose.mkdir()
    for number in (20, 60):
        (mcap,) = (sample / f'flight_{number:03d}').glob('*.mcap')
        shutil.copy(mcap, loose / f'flight_{number:03d}.mcap')
    assert expand_flights([str(loose)]) == [str(loose / 'flight_020.mcap'),
                                            str(loose / 'flight_060.mcap')]
    bag = str(sample / 'flight_110')
    assert expand_flights([bag]) == [bag]
    assert expand_flights([str(loose / '*.mcap')]) == expand_flights([str(loose)])


@pytest.mark.parametrize('address', ['udp://127.0.0.1:8786', 'http://127.0.0.1:8786',
                                     'tls://127.0.0.1:8786', 'ucx://127.0.0.1:8786',
                                     'inproc://x', '', '::::', ':abc', 'tcp://host',
                                     'tcp://127.0.0.1:0', 'tcp://127.0.0.1:70000'])
def test_a_scheduler_address_dask_cannot_take_is_one_line(address):
    with pytest.raises(UsageError, match=r'^--scheduler .*(scheme|HOST:PORT)'):
        check_scheduler(address)


def test_a_good_scheduler_address_is_tcp():
    assert check_scheduler('127.0.0.1:8786') == 'tcp://127.0.0.1:8786'
    assert check_scheduler('tcp://[::1]:8786') == 'tcp://[::1]:8786'
