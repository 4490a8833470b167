"""
A battery pack as an equivalent circuit, down to its cutoff voltage.

The pack is ``cells`` cells in series. Its open-circuit voltage is ``cells`` x the cell
curve of the state of charge ``s`` (piecewise linear between the 11 knots ``s`` = 0, 0.1
.. 1). Under a discharge current ``I`` its terminal voltage sags by the internal resistance
and by one RC branch for the slow sag:

    V = cells * ocv(s) - R0 * I - v1,        dv1/dt = (R1 * I - v1) / tau,
    ds/dt = -I / (3600 * Q),

with ``Q`` the capacity in Ah. A load asks for a power ``P = V * I``, so the current is the
smaller root of ``R0 I^2 - (E - v1) I + P = 0`` with ``E = cells * ocv(s)``. A load the pack
cannot give (a negative discriminant) is past its cutoff.

The flight ends when the loaded voltage reaches ``cells`` x the cutoff cell voltage. The
energy that can still be drawn at a steady power ``P`` (:func:`energy_to_cutoff`) is

    E_draw = 3600 * Q * integral from s_cut to s of V(s') ds',

with the branch settled (``v1 = R1 I``): the current over the rest of a discharge is
steady, and a 1-minute branch has settled long before the cutoff. A heavy load reaches
the cutoff with charge left; a light one goes further. PX4's ``src/lib/battery`` uses the
same circuit without the branch (``BAT_R_INTERNAL``).
"""

from dataclasses import dataclass
import math
from typing import Tuple

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: The states of charge of the curve's knots.
SOC_KNOTS: Tuple[float, ...] = tuple(k / 10.0 for k in range(11))
_KNOTS = np.asarray(SOC_KNOTS)
_sqrt, _log = math.sqrt, math.log


@dataclass(frozen=True)
class Circuit:
    """
    The equivalent circuit of one pack.

    :ivar cells: cells in series.
    :ivar capacity_ah: the charge of the full pack, Ah.
    :ivar cell_curve_v: the open-circuit cell voltage at :data:`SOC_KNOTS`, increasing.
    :ivar resistance_ohm: the pack's internal (ohmic) resistance R0.
    :ivar branch_resistance_ohm: the RC branch's resistance R1 (0: no branch).
    :ivar branch_time_constant_s: the RC branch's time constant tau.
    :ivar cutoff_cell_v: the loaded cell voltage at which the flight must end.
    """

    cells: int
    capacity_ah: float
    cell_curve_v: Tuple[float, ...]
    resistance_ohm: float
    branch_resistance_ohm: float = 0.0
    branch_time_constant_s: float = 60.0
    cutoff_cell_v: float = 3.3

    @property
    def cutoff_v(self) -> float:
        """Return the pack's cutoff voltage."""
        return self.cells * self.cutoff_cell_v

    @property
    def steady_resistance_ohm(self) -> float:
        """Return R0 + R1: the resistance a steady current sees once the branch settles."""
        return self.resistance_ohm + self.branch_resistance_ohm

    def open_circuit_v(self, soc: float) -> float:
        """Return the pack's open-circuit voltage at a state of charge (clipped to 0..1)."""
        s = min(max(soc, 0.0), 1.0)
        k = min(int(s * 10.0), 9)
        curve = self.cell_curve_v
        return self.cells * (curve[k] + (curve[k + 1] - curve[k]) * (s - SOC_KNOTS[k]) * 10.0)

    def open_circuit_array(self, soc: FloatArray) -> FloatArray:
        """Return :meth:`open_circuit_v` of each state of charge."""
        s = np.clip(soc, 0.0, 1.0)
        return np.asarray(self.cells * np.interp(s, _KNOTS, self.cell_curve_v),
                          dtype=np.float64)

    def soc_at_rest(self, voltage_v: float) -> float:
        """Return the state of charge whose open-circuit voltage is ``voltage_v`` (0..1)."""
        cell = voltage_v / self.cells
        return float(np.interp(cell, self.cell_curve_v, _KNOTS))

    def slope_v(self, soc: float) -> float:
        """Return d(open-circuit voltage)/d(state of charge) of the pack, V."""
        s = min(max(soc, 0.0), 1.0)
        k = min(int(s * 10.0), 9)
        return self.cells * (self.cell_curve_v[k + 1] - self.cell_curve_v[k]) * 10.0


def curve_problem(curve: Tuple[float, ...]) -> str:
    """Return why a cell curve cannot be used (11 finite, increasing volts), or ''."""
    if len(curve) != len(SOC_KNOTS):
        return f'the cell curve needs {len(SOC_KNOTS)} knots, got {len(curve)}'
    if not all(math.isfinite(v) and v > 0.0 for v in curve):
        return 'the cell curve must be finite and positive'
    for k in range(len(curve) - 1):
        if not curve[k + 1] > curve[k]:
            return (f'the cell curve must rise with the state of charge: '
                    f'{curve[k + 1]:g} V at {SOC_KNOTS[k + 1]:g} is not above '
                    f'{curve[k]:g} V at {SOC_KNOTS[k]:g}')
    return ''


def load_current_a(open_v: float, resistance_ohm: float, power_w: float) -> float:
    """
    Return the current that draws ``power_w`` from ``open_v`` behind a resistance.

    NaN when the pack cannot give that power (it would need more than ``open_v^2 / 4R``).
    """
    if power_w <= 0.0 or resistance_ohm <= 0.0:
        return power_w / open_v if open_v > 0.0 else math.nan
    disc = open_v * open_v - 4.0 * resistance_ohm * power_w
    if disc < 0.0:
        return math.nan
    # The smaller root, written so that it does not cancel when R I << E.
    return 2.0 * power_w / (open_v + math.sqrt(disc))


def _loaded_integral(e: float, c: float) -> float:
    """
    Return G(E) = E^2/2 + (E sqrt(E^2 - c) - c ln(E + sqrt(E^2 - c))) / 2.

    dG/dE = E + sqrt(E^2 - c), twice the loaded voltage (E + sqrt(E^2 - 4 R P)) / 2 at
    the open-circuit voltage E, with c = 4 R P.
    """
    square = e * e - c
    root = _sqrt(square) if square > 0.0 else 0.0
    if c > 0.0:
        return 0.5 * (e * e + e * root - c * _log(e + root))
    return 0.5 * (e * e + e * root)


def energy_to_cutoff(circuit: Circuit, soc: float, power_w: float) -> float:
    """
    Return the energy that can be drawn at a steady ``power_w`` before the cutoff, J.

    The branch is taken as settled (R = R0 + R1). At a steady power the loaded voltage is
    ``(E + sqrt(E^2 - 4 R P)) / 2`` at the open-circuit voltage E, and E is linear in the
    state of charge between knots, so the integral of the module's docstring is in closed
    form knot by knot (:func:`_loaded_integral`). The flight ends where the loaded voltage
    is the cutoff, ``E = Vc + R P / Vc``, or where the pack collapses, ``E = 2 sqrt(R P)``,
    whichever comes first (the first when ``Vc^2 >= R P``). 0 when the pack is at or past
    its cutoff under that load; NaN when an input is not finite.
    """
    if not (math.isfinite(soc) and math.isfinite(power_w)):
        return math.nan
    s_now = min(max(soc, 0.0), 1.0)
    power = max(power_w, 0.0)
    resistance = circuit.steady_resistance_ohm
    c = 4.0 * resistance * power
    cutoff = circuit.cutoff_v
    if resistance > 0.0 and power > 0.0:
        load = resistance * power
        e_cut = cutoff + load / cutoff if cutoff * cutoff >= load else 2.0 * math.sqrt(load)
    else:
        e_cut = cutoff
    curve = circuit.cell_curve_v
    cells = circuit.cells
    k_now = min(int(s_now * 10.0), 9)
    e_now = circuit.open_circuit_v(s_now)
    if s_now <= 0.0 or e_now <= e_cut:
        return 0.0
    # The knot segment where the cutoff falls (the curve rises).
    k_cut = 0
    if e_cut > cells * curve[0]:
        while cells * curve[k_cut + 1] < e_cut:
            k_cut += 1
    e_start = max(e_cut, cells * curve[0])
    # Sum over segments k of (G(E_high) - G(E_low)) / (2 dE/ds): G once per point.
    total = 0.0
    g_low = _loaded_integral(e_start, c)
    for k in range(k_cut, k_now + 1):
        g_high = _loaded_integral(e_now if k == k_now else cells * curve[k + 1], c)
        total += (g_high - g_low) / (20.0 * cells * (curve[k + 1] - curve[k]))
        g_low = g_high
    return 3600.0 * circuit.capacity_ah * total


@dataclass(frozen=True)
class PackTrace:
    """
    A pack simulated along a load.

    :ivar time_s: the times of the samples.
    :ivar voltage_v: the loaded terminal voltage (NaN once the pack cannot give the load).
    :ivar current_a: the discharge current.
    :ivar soc: the state of charge.
    :ivar cutoff_index: the first sample at or below the cutoff, or -1 when none is.
    """

    time_s: FloatArray
    voltage_v: FloatArray
    current_a: FloatArray
    soc: FloatArray
    cutoff_index: int


def advance(circuit: Circuit, soc: float, branch_v: float, current_a: float,
            dt_s: float) -> Tuple[float, float]:
    """
    Return the state of charge and branch voltage after ``current_a`` for ``dt_s``.

    Exact for a current constant over the step: the charge falls by ``I dt / 3600 Q`` and
    the branch relaxes to ``R1 I`` with its time constant.
    """
    r1_i = circuit.branch_resistance_ohm * current_a
    decay = math.exp(-dt_s / circuit.branch_time_constant_s)
    return (soc - current_a * dt_s / (3600.0 * circuit.capacity_ah),
            r1_i + (branch_v - r1_i) * decay)


def terminal_v(circuit: Circuit, soc: float, branch_v: float, current_a: float) -> float:
    """Return the loaded terminal voltage ``cells ocv(s) - v1 - R0 I``."""
    return circuit.open_circuit_v(soc) - branch_v - circuit.resistance_ohm * current_a


def simulate_pack(circuit: Circuit, soc0: float, time_s: FloatArray, power_w: FloatArray,
                  *, branch_v0: float = 0.0) -> PackTrace:
    """
    Simulate the pack drawing ``power_w[k]`` over each step from ``time_s[k]``.

    Each step draws its power at the current of the step's start (steps of a few seconds,
    against a branch of a minute), and :func:`advance` moves the state. Once the pack
    cannot give a load, the rest of the trace is NaN.

    :param soc0: the state of charge at ``time_s[0]``.
    :param branch_v0: the branch's voltage at the start (0 from rest).
    """
    t = np.asarray(time_s, dtype=np.float64)
    p = np.asarray(power_w, dtype=np.float64)
    n = t.size
    voltage = np.full(n, math.nan)
    current = np.full(n, math.nan)
    soc = np.full(n, math.nan)
    s, v1 = soc0, branch_v0
    cutoff = -1
    for k in range(n):
        open_v = circuit.open_circuit_v(s) - v1
        i = load_current_a(open_v, circuit.resistance_ohm, float(p[k]))
        soc[k] = s
        if not math.isfinite(i):
            cutoff = k if cutoff < 0 else cutoff
            break
        v = open_v - circuit.resistance_ohm * i
        voltage[k], current[k] = v, i
        if cutoff < 0 and v <= circuit.cutoff_v:
            cutoff = k
        if k + 1 < n:
            s, v1 = advance(circuit, s, v1, i, float(t[k + 1] - t[k]))
    return PackTrace(t, voltage, current, soc, cutoff)


__all__ = ['advance', 'Circuit', 'curve_problem', 'energy_to_cutoff',
           'load_current_a', 'PackTrace', 'simulate_pack', 'SOC_KNOTS', 'terminal_v']
