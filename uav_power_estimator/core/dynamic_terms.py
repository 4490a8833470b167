"""
The terms beyond the paper that need the past: kinetic energy and the power lead.

Both use a backward difference between the latest velocity sample and the oldest one
within ``model.acceleration_window_s`` (nothing for the first sample):

- the rate of change of kinetic energy, ``model.kinetic_energy_gain`` x m a.v;
- the power lead: the electrical power leads the velocity estimate (thrust and attitude
  change first, the velocity follows, and flight controllers filter their velocity), so
  the prediction is advanced by ``model.power_lead_s`` x dP/dt, the slope of the
  prediction over the same window.
"""

from collections import deque
from typing import Deque, Tuple

from .namespaces import ModelSettings


class DynamicTerms:
    """
    The history of the velocity and the power, and the terms it gives.

    :ivar active: whether either term is on (else the steady power is the prediction).
    """

    def __init__(self) -> None:
        """Start with no history and both terms off."""
        self._history: Deque[Tuple[float, float, float, float, float]] = deque()
        self._gain = self._window_s = self._lead_s = self._mass_kg = 0.0
        self.active = False

    def reconfigure(self, model: ModelSettings, mass_kg: float) -> None:
        """
        Take the gains of a new configuration; the history restarts.

        The powers in the history belong to the old model: a new one (another payload,
        say) would otherwise read as a jump in dP/dt for the power lead.

        :param mass_kg: the airframe's mass with its payload.
        """
        self._gain, self._window_s = model.kinetic_energy_gain, model.acceleration_window_s
        self._lead_s, self._mass_kg = model.power_lead_s, mass_kg
        self.active = self._gain > 0.0 or self._lead_s > 0.0
        self._history.clear()

    def power(self, stamp_s: float, x: float, y: float, up: float, steady_w: float) -> float:
        """Return the steady power plus both terms at a velocity sample, and remember it."""
        history = self._history
        window = self._window_s
        # Keep, as the first entry, the newest sample at least a window old.
        while len(history) > 1 and history[1][0] <= stamp_s - window:
            history.popleft()
        if history:
            t0, x0, y0, z0, p0 = history[0]
            dt = stamp_s - t0
        else:
            dt = 0.0
        if dt > 0.0:
            a_dot_v = ((x - x0) * x + (y - y0) * y + (up - z0) * up) / dt
            power = steady_w + self._gain * self._mass_kg * a_dot_v
            history.append((stamp_s, x, y, up, power))
            return power + self._lead_s * (power - p0) / dt
        history.append((stamp_s, x, y, up, steady_w))
        return steady_w
