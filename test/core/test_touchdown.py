"""Where a flight's span ends: the ground is measured beside the touchdown."""

import numpy as np
import pytest

from uav_power_estimator.core.dataset import AlignedFlight
from uav_power_estimator.core.mission.touchdown import (
    measured_energy_j, touchdown_duration_s, touchdown_span)


def landing_flight(*, landing_drift_m: float, ground_s: float = 60.0) -> AlignedFlight:
    """
    Return a flight: 10 s on the ground, a climb to 30 m, a hover, a descent at 1 m/s.

    The pose drifts ``landing_drift_m`` over the descent (negative: it reads low), then
    climbs back to the truth on the ground over ``ground_s``, as flight 242's did.
    """
    dt = 0.1
    stamps, truth, vertical, drift = [], [], [], []
    height, offset = 0.0, 0.0

    def add(duration: float, up: float, drift_rate: float) -> None:
        nonlocal height, offset
        for _ in range(int(round(duration / dt))):
            stamps.append(len(stamps) * dt)
            truth.append(height)
            vertical.append(up + drift_rate)
            drift.append(offset)
            height = max(height + up * dt, 0.0)
            offset += drift_rate * dt
    add(10.0, 0.0, 0.0)
    add(15.0, 2.0, 0.0)
    add(30.0, 0.0, 0.0)
    add(30.0, -1.0, landing_drift_m / 30.0)
    add(ground_s, 0.0, -landing_drift_m / ground_s)
    t = np.asarray(stamps)
    true_height = np.asarray(truth)
    power = np.where(true_height > 0.0, 500.0, 5.0)
    # The vertical speed is the pose's (it drifts with it): a descent that reads fast.
    return AlignedFlight(t, np.zeros(t.size), np.asarray(vertical), power,
                         true_height + np.asarray(drift), np.full(t.size, 36.0))


def test_a_pose_that_drifts_down_in_the_landing_and_back_on_the_ground_ends_at_touchdown():
    flight = landing_flight(landing_drift_m=-9.0)
    # Touchdown at 85 s; the span ends where the vehicle is AIRBORNE_HEIGHT_M above the
    # ground at about 1.3 m/s (1 m/s and the drift's 0.3 m/s), half a second before it.
    assert flight.stamp_s[flight.height_m > -1.0][-1] > 100.0  # the drift climbs back
    span = flight.select(touchdown_span(flight))
    assert span.stamp_s[-1] == pytest.approx(85.0, abs=0.6)
    # From 0.25 s into the climb at 2 m/s to half a second before touchdown.
    assert touchdown_duration_s(flight) == pytest.approx(74.25, abs=0.5)
    assert measured_energy_j(flight) == pytest.approx(500.0 * 74.25, rel=0.01)


@pytest.mark.parametrize('drift', [0.0, -3.0, 3.0])
def test_without_the_ground_drift_the_span_is_take_off_to_touchdown(drift):
    flight = landing_flight(landing_drift_m=drift, ground_s=20.0)
    span = flight.select(touchdown_span(flight))
    assert span.stamp_s[0] == pytest.approx(10.0, abs=0.5)
    assert span.stamp_s[-1] == pytest.approx(85.0, abs=0.6)
