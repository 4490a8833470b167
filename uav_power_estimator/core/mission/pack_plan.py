"""
The pack along a plan: its loaded voltage, where it is lowest, and the cutoff.

With a circuit (``battery.cells`` above 0, :mod:`..battery_circuit`) ``uav-power plan``
simulates the pack along each flight of the mission, take-off to touchdown:

- the expected run draws the simulated power x (1 + ``mission.energy_error_mean``): it
  gives the loaded voltage at touchdown (the mean over the flight's last
  :data:`LANDING_WINDOW_S`), the lowest voltage and where it occurs, and the state of
  charge at touchdown;
- the bound's run draws the power x (1 + ``mission.energy_error_p95``): the flight fits
  when the loaded voltage stays above the cutoff and the pack can still hover for
  ``battery.reserve_time_s`` after touchdown. Its margin is the energy it can still give
  at hover down to the cutoff, less that reserve.

The first flight starts from the pack at take-off, each later one from a full pack (a
swap at the landing before it), as :mod:`.packs` counts them.

The start is a state of charge, or a resting voltage at the pad read through the cell
curve; given both, the voltage wins (:func:`start_state_of_charge` says so).
"""

import dataclasses
from dataclasses import dataclass, field
import math
from typing import List, Optional, Tuple

import numpy as np

from .energy import MissionEnergy
from .packs import TOUCHDOWNS
from ..battery_circuit import Circuit, energy_to_cutoff, simulate_pack

#: The loaded voltage at touchdown is the mean over this long before it, s.
LANDING_WINDOW_S = 3.0
#: The pack is simulated on steps of at least this, s.
MIN_STEP_S = 1.0
#: And on at most this many steps per flight.
MAX_STEPS = 20000


def start_state_of_charge(circuit: Circuit, *, state_of_charge: Optional[float],
                          start_voltage_v: Optional[float], rest_voltage_weight: float = 0.0
                          ) -> Tuple[float, str, Circuit]:
    """
    Return the state of charge at take-off, a note on where it came from, and the circuit.

    :param state_of_charge: given, 0 to 1, or None.
    :param start_voltage_v: the resting voltage at the pad, or None; alone, or with a
        ``rest_voltage_weight`` of 0, it wins and sets the state of charge.
    :param rest_voltage_weight: with both given, the charge is the given one, and the pack
        reads this share of the voltage's departure from the curve there above its curve
        all flight (the circuit returned has its curve moved so).
    """
    if start_voltage_v is None:
        soc = 1.0 if state_of_charge is None else state_of_charge
        return soc, '', circuit
    if state_of_charge is not None and rest_voltage_weight > 0.0:
        offset = rest_voltage_weight * (start_voltage_v - circuit.open_circuit_v(state_of_charge))
        moved = dataclasses.replace(circuit, cell_curve_v=tuple(
            v + offset / circuit.cells for v in circuit.cell_curve_v))
        return state_of_charge, (
            f'the start voltage {start_voltage_v:.2f} V is {offset / rest_voltage_weight:+.2f} V '
            f'from the curve at the state of charge given ({state_of_charge:g}); the pack is '
            f'flown {offset:+.2f} V from its curve (battery.rest_voltage_weight '
            f'{rest_voltage_weight:g})'), moved
    soc = circuit.soc_at_rest(start_voltage_v)
    note = (f'the start voltage {start_voltage_v:.2f} V reads as a state of charge of '
            f'{soc:.3f} through the cell curve')
    if state_of_charge is not None:
        note += f'; it wins over the --state-of-charge given ({state_of_charge:g})'
    return soc, note, circuit


@dataclass(frozen=True)
class FlightPack:
    """
    The pack along one flight of a mission.

    :ivar first_leg: the flight's first leg.
    :ivar last_leg: its last leg (a touchdown).
    :ivar soc_start: the state of charge at take-off.
    :ivar landing_voltage_v: the expected loaded voltage at touchdown.
    :ivar min_voltage_v: the expected run's lowest loaded voltage.
    :ivar min_voltage_time_s: when it occurs, from the flight's take-off.
    :ivar min_voltage_leg: the leg it occurs on.
    :ivar landing_state_of_charge: the expected state of charge at touchdown.
    :ivar fits: the bound's run stays above the cutoff and keeps the reserve.
    :ivar cutoff_leg: the leg where the bound's run reaches the cutoff, or -1.
    :ivar margin_j: the bound's energy to the cutoff at hover after touchdown, less the
        reserve (negative when it does not fit: then, when it cuts off in the air, the
        energy it still needed).
    :ivar time_s: the expected run's times, from the flight's take-off (for plots).
    :ivar voltage_v: its loaded voltage at those times.
    """

    first_leg: int
    last_leg: int
    soc_start: float
    landing_voltage_v: float
    min_voltage_v: float
    min_voltage_time_s: float
    min_voltage_leg: int
    landing_state_of_charge: float
    fits: bool
    cutoff_leg: int
    margin_j: float
    time_s: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    voltage_v: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)


def _steps(time_s: np.ndarray, energy_j: np.ndarray, legs: np.ndarray
           ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return a uniform grid of the profile: times, mean powers (energy kept), legs."""
    duration = float(time_s[-1] - time_s[0])
    n = max(1, min(MAX_STEPS, int(math.ceil(duration / MIN_STEP_S))))
    grid = np.linspace(float(time_s[0]), float(time_s[-1]), n + 1)
    cumulative = np.interp(grid, time_s, energy_j)
    dt = np.diff(grid)
    power = np.diff(cumulative) / np.where(dt > 0.0, dt, 1.0)
    index = np.clip(np.searchsorted(time_s, grid[:-1], side='right') - 1, 0, legs.size - 1)
    # The grid's last point holds the last step's power, so the trace ends at touchdown.
    return grid, np.append(power, power[-1]), np.append(legs[index], legs[index[-1]])


def _run(grid: np.ndarray, power: np.ndarray, legs: np.ndarray, circuit: Circuit, *,
         soc0: float, expected: float, upper: float, reserve_s: float,
         hover_power_w: float) -> FlightPack:
    """Return the pack along one stretch of the mission (its grid, powers and legs)."""
    run = simulate_pack(circuit, soc0, grid, power * expected)
    bound = simulate_pack(circuit, soc0, grid, power * upper)
    landing = grid >= grid[-1] - LANDING_WINDOW_S
    voltage = run.voltage_v
    finite = np.isfinite(voltage)
    lowest = int(np.argmin(np.where(finite, voltage, np.inf))) if finite.any() else 0
    dt = np.diff(grid)
    bound_j = float(np.sum(power[:-1] * dt)) * upper
    if bound.cutoff_index >= 0:
        drawn = float(np.sum(power[:bound.cutoff_index] * dt[:bound.cutoff_index])) * upper
        fits, cutoff_leg = False, int(legs[bound.cutoff_index])
        margin = drawn - bound_j - hover_power_w * reserve_s
    else:
        left = energy_to_cutoff(circuit, float(bound.soc[-1]), hover_power_w)
        margin = left - hover_power_w * reserve_s
        fits, cutoff_leg = margin >= 0.0, -1
    return FlightPack(
        first_leg=int(legs[0]), last_leg=int(legs[-1]), soc_start=soc0,
        landing_voltage_v=(float(np.mean(voltage[landing])) if finite[landing].all()
                           else math.nan),
        min_voltage_v=float(voltage[lowest]) if finite.any() else math.nan,
        min_voltage_time_s=float(grid[lowest]), min_voltage_leg=int(legs[lowest]),
        landing_state_of_charge=float(run.soc[-1]), fits=fits, cutoff_leg=cutoff_leg,
        margin_j=margin, time_s=grid, voltage_v=voltage)


@dataclass(frozen=True)
class MissionPack:
    """
    The pack along a mission.

    :ivar whole: the pack at take-off flying the whole mission (no swap).
    :ivar flights: each flight, take-off to touchdown, the first from the pack at take-off
        and each later one from a full pack.
    """

    whole: FlightPack
    flights: Tuple[FlightPack, ...]


def segment_timeline(energy: MissionEnergy) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the mission's cumulative energy at each segment's end: times, joules, legs.

    Each segment draws its simulated energy evenly over its duration: the energy is
    exact, and the power within a segment (an acceleration of a few seconds, a cruise at
    one speed) is its mean, which a pack of a minute's branch does not tell apart.
    """
    segments = energy.flight.segments
    durations = np.array([s.duration_s for s in segments], dtype=np.float64)
    time_s = np.concatenate(([0.0], np.cumsum(durations)))
    joules = np.concatenate(([0.0], np.cumsum(energy.segment_energy_j)))
    legs = np.array([s.leg for s in segments] + [segments[-1].leg if segments else 0])
    return time_s, joules, legs


def pack_along(energy: MissionEnergy, circuit: Circuit, *, soc_start: float,
               reserve_s: float, hover_power_w: float) -> Optional[MissionPack]:
    """Return the pack along a simulated mission, None when it has no duration."""
    profile = segment_timeline(energy)
    if profile[0].size < 2 or not profile[0][-1] > 0.0:
        return None
    simulated = energy.simulated_j
    expected = energy.expected_j / simulated if simulated > 0.0 else 1.0
    upper = energy.upper_j / simulated if simulated > 0.0 else 1.0

    def run(grid: np.ndarray, power: np.ndarray, legs: np.ndarray, soc0: float) -> FlightPack:
        return _run(grid, power, legs, circuit, soc0=soc0, expected=expected, upper=upper,
                    reserve_s=reserve_s, hover_power_w=hover_power_w)

    time_s, joules, leg_of = profile
    whole = run(*_steps(time_s, joules, leg_of), soc_start)
    legs = energy.flight.legs
    ends = [k for k, leg in enumerate(legs) if leg.kind in TOUCHDOWNS]
    if not ends or ends[-1] != len(legs) - 1:
        ends.append(len(legs) - 1)
    if len(ends) == 1:
        return MissionPack(whole, (whole,))  # one flight: the whole mission
    flights: List[FlightPack] = []
    first = 0
    for end in ends:
        # The segment ends within the flight's legs, and the boundary before them.
        inside = np.nonzero((leg_of[:-1] >= first) & (leg_of[:-1] <= end))[0]
        if inside.size:
            keep = np.arange(inside[0], inside[-1] + 2)
            t, e = time_s[keep], joules[keep]
            if t[-1] > t[0]:
                flights.append(run(*_steps(t - t[0], e - e[0], leg_of[keep]),
                                   soc_start if not flights else 1.0))
        first = end + 1
    return MissionPack(whole, tuple(flights))


__all__ = ['FlightPack', 'LANDING_WINDOW_S', 'MissionPack', 'pack_along',
           'start_state_of_charge']
