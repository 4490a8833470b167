"""The equivalent circuit against cases worked out by hand."""

import math

import numpy as np
import pytest

from uav_power_estimator.core.battery_circuit import (
    advance, Circuit, curve_problem, energy_to_cutoff, load_current_a, simulate_pack,
    terminal_v)

#: A cell whose open-circuit voltage is 3 + s volts: every integral is done by hand.
LINEAR = tuple(3.0 + k / 10.0 for k in range(11))


def linear_pack(*, resistance: float = 0.0, branch: float = 0.0, tau: float = 100.0,
                capacity: float = 2.0, cells: int = 1) -> Circuit:
    return Circuit(cells=cells, capacity_ah=capacity, cell_curve_v=LINEAR,
                   resistance_ohm=resistance, branch_resistance_ohm=branch,
                   branch_time_constant_s=tau, cutoff_cell_v=3.3)


def test_constant_current_drains_the_charge_and_settles_the_branch():
    pack = linear_pack(resistance=0.05, branch=0.02, tau=100.0)
    soc, branch = 1.0, 0.0
    for _ in range(1800):  # 2 A for 1800 s is 1 Ah of 2
        soc, branch = advance(pack, soc, branch, 2.0, 1.0)
    assert soc == pytest.approx(0.5, abs=1e-12)
    # The branch has settled to R1 I = 0.04 V (e^-18 is nothing).
    assert branch == pytest.approx(0.04, rel=1e-6)
    # 3.5 V open circuit, less R0 I = 0.1 V, less the branch's 0.04 V.
    assert terminal_v(pack, soc, branch, 2.0) == pytest.approx(3.36, abs=1e-6)


def test_a_step_load_sags_at_once_by_r0_and_then_by_the_branch():
    pack = linear_pack(resistance=0.05, branch=0.03, tau=60.0, capacity=1e6)
    soc, branch = 0.5, 0.0
    at_once = terminal_v(pack, soc, branch, 10.0)
    assert at_once == pytest.approx(3.5 - 0.5, abs=1e-9)
    soc, branch = advance(pack, soc, branch, 10.0, 60.0)
    # One time constant: the branch holds (1 - 1/e) of R1 I = 0.3 V.
    assert branch == pytest.approx(0.3 * (1.0 - math.exp(-1.0)), rel=1e-9)
    soc, branch = advance(pack, soc, branch, 0.0, 60.0)
    # The load is gone: the branch relaxes by 1/e again.
    assert branch == pytest.approx(0.3 * (1.0 - math.exp(-1.0)) * math.exp(-1.0), rel=1e-9)


def test_energy_to_cutoff_without_resistance_is_the_integral_of_the_curve():
    pack = linear_pack()
    # The cutoff 3.3 V is reached at s = 0.3: 2 Ah x the integral of (3 + s) over 0.3..1,
    # 2.1 + 0.455 = 2.555 V, so 5.11 Wh.
    assert energy_to_cutoff(pack, 1.0, 5.0) == pytest.approx(5.11 * 3600.0, rel=1e-6)
    # The load does not matter without a resistance.
    assert energy_to_cutoff(pack, 1.0, 50.0) == pytest.approx(5.11 * 3600.0, rel=1e-6)


def test_the_cutoff_is_reached_under_load_but_not_at_rest():
    pack = linear_pack(resistance=0.05)
    # At 10 W the loaded voltage is 3.3 V when I = 10 / 3.3 and E = 3.3 + 0.05 I:
    # E = 3.45152, so s = 0.45152, where the pack at rest still shows 3.45 V.
    current = 10.0 / 3.3
    s_cut = 0.3 + 0.05 * current
    assert pack.open_circuit_v(s_cut) > pack.cutoff_v
    i = load_current_a(pack.open_circuit_v(s_cut), 0.05, 10.0)
    assert pack.open_circuit_v(s_cut) - 0.05 * i == pytest.approx(3.3, abs=1e-9)
    assert energy_to_cutoff(pack, s_cut - 0.01, 10.0) == 0.0
    assert energy_to_cutoff(pack, s_cut - 0.01, 0.0) > 0.0
    # The energy to the cutoff: 2 Ah x the integral of the loaded voltage P / I(s) from
    # s_cut to 1, by a fine quadrature of the closed-form current.
    s = np.linspace(s_cut, 1.0, 200001)
    e = 3.0 + s
    v = e - 0.05 * (e - np.sqrt(e * e - 4 * 0.05 * 10.0)) / (2 * 0.05)
    expected = 2.0 * 3600.0 * float(np.trapezoid(v, s))
    assert energy_to_cutoff(pack, 1.0, 10.0) == pytest.approx(expected, rel=1e-8)
    # Less than at rest: the sag costs both the voltage and the charge left behind.
    assert energy_to_cutoff(pack, 1.0, 10.0) < energy_to_cutoff(pack, 1.0, 0.0)


def test_a_load_the_pack_cannot_give_is_past_the_cutoff():
    pack = linear_pack(resistance=1.0)
    # E^2 / 4R at s = 1 is 4 W.
    assert math.isnan(load_current_a(4.0, 1.0, 4.5))
    assert energy_to_cutoff(pack, 1.0, 4.5) == 0.0


def test_simulating_a_steady_load_ends_where_energy_to_cutoff_says():
    pack = linear_pack(resistance=0.05)
    power = 10.0
    budget = energy_to_cutoff(pack, 1.0, power)
    t = np.arange(0.0, 3000.0, 0.5)
    trace = simulate_pack(pack, 1.0, t, np.full(t.size, power))
    assert trace.cutoff_index > 0
    assert power * t[trace.cutoff_index] == pytest.approx(budget, rel=2e-3)
    assert np.all(np.diff(trace.voltage_v[:trace.cutoff_index]) < 0.0)


def test_the_curve_must_rise():
    assert curve_problem(LINEAR) == ''
    assert 'rise' in curve_problem(LINEAR[:5] + (LINEAR[4],) + LINEAR[6:])
    assert '11 knots' in curve_problem(LINEAR[:3])
    pack = linear_pack(cells=6)
    assert pack.soc_at_rest(6 * 3.42) == pytest.approx(0.42)


@pytest.mark.parametrize('soc, power', [(1.0, 450.0), (0.63, 450.0), (0.37, 900.0),
                                        (0.12, 300.0), (0.95, 2500.0)])
def test_the_closed_form_equals_a_fine_quadrature_on_a_real_curve(soc, power):
    from uav_power_estimator.core.battery_parameters import GENERIC_LIPO_CELL_CURVE_V
    pack = Circuit(cells=6, capacity_ah=4.5, cell_curve_v=GENERIC_LIPO_CELL_CURVE_V,
                   resistance_ohm=0.07, branch_resistance_ohm=0.01)
    # The loaded voltage at the settled branch, on a grid of a million states of charge.
    s = np.linspace(0.0, soc, 1_000_001)
    e = pack.open_circuit_array(s)
    disc = e * e - 4 * 0.08 * power
    v = np.where(disc >= 0.0, 0.5 * (e + np.sqrt(np.maximum(disc, 0.0))), np.nan)
    above = np.isfinite(v) & (v > pack.cutoff_v)
    keep = above & (s >= s[np.argmax(above)])
    expected = 4.5 * 3600.0 * float(np.trapezoid(v[keep], s[keep])) if keep.any() else 0.0
    assert energy_to_cutoff(pack, soc, power) == pytest.approx(expected, rel=1e-4, abs=1.0)
