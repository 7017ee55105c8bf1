"""The phase solvers, the channel and the propulsion model from Python."""

import numpy as np
import pytest

import ris_uav
from ris_uav import channel, energy, phase

SOLVERS = {
    "bcd": phase.bcd,
    "exhaustive": phase.exhaustive,
    "exact_single_user": phase.exact_single_user,
    "quantised_alignment": phase.quantised_alignment,
    "random": phase.random,
}


def _arrays(problem):
    direct = np.array([complex(*c) for c in problem["direct"]])
    cascaded = np.array([complex(*c) for c in problem["cascaded"]]).reshape(
        problem["devices"], problem["elements"]
    )
    return direct, cascaded, np.array(problem["snr_scale"])


def _kwargs(options):
    if options.get("init") == "zeros":
        return {"init": "zeros", "max_sweeps": options["max_sweeps"]}
    return dict(options)


def test_solvers_equal_the_rust_solvers_bit_for_bit(solvers):
    seen = set()
    for problem in solvers["problems"]:
        direct, cascaded, snr = _arrays(problem)
        for want in problem["solutions"]:
            got = SOLVERS[want["method"]](direct, cascaded, snr, problem["bits"], **_kwargs(want["options"]))
            where = (want["method"], want["options"], problem["devices"], problem["elements"])
            assert got.indices.tolist() == want["indices"], where
            assert got.rates.tolist() == want["rates"], where
            assert got.objective == want["objective"], where
            assert (got.sweeps, got.evaluations, got.converged) == (
                want["sweeps"], want["evaluations"], want["converged"]), where
            assert phase.objective(direct, cascaded, snr, problem["bits"], got.indices) == want["objective"]
            seen.add(want["method"])
    assert seen == set(SOLVERS)


def test_bcd_is_no_worse_than_its_start_and_exhaustive_is_best(solvers):
    for problem in solvers["problems"]:
        if problem["elements"] > 8:
            continue
        d, a, s = _arrays(problem)
        best = phase.exhaustive(d, a, s, problem["bits"]).objective
        assert phase.bcd(d, a, s, problem["bits"]).objective <= best
        assert phase.quantised_alignment(d, a, s, problem["bits"]).objective <= best


def test_a_scalar_snr_and_a_single_row_broadcast():
    d = np.array([1.0 + 0j])
    a = np.array([1j, -1.0, -1j])
    sol = phase.bcd(d, a, 1.0, 2)
    assert sol.indices.tolist() == [3, 2, 1]
    assert abs(sol.objective - np.log2(17.0)) < 1e-12  # |1 + 3|^2 = 16
    np.testing.assert_allclose(sol.phases(2), [1.5 * np.pi, np.pi, 0.5 * np.pi])
    assert phase.bcd(d, a, 1.0, 2, init="given", start=[3, 2, 1]).sweeps == 1


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: phase.bcd([np.nan], [[1.0]], 1.0, 2), "not finite"),
        (lambda: phase.bcd([1.0], [[1.0]], 1.0, 0), "codebook bits"),
        (lambda: phase.bcd([1.0], [[1.0]], -1.0, 2), r"snr_scale\[0\]"),
        (lambda: phase.bcd([1.0, 1.0], [[1.0]], 1.0, 2), "rows"),
        (lambda: phase.bcd([1.0], [[1.0]], [1.0, 2.0], 2), "snr_scale"),
        (lambda: phase.bcd([], np.zeros((0, 3)), [], 2), "at least one device"),
        (lambda: phase.bcd([1.0], [[1.0]], 1.0, 2, max_sweeps=0), "max_sweeps"),
        (lambda: phase.bcd([1.0], [[1.0, 1.0]], 1.0, 2, init="given", start=[0]), "start"),
        (lambda: phase.bcd([1.0], [[1.0]], 1.0, 2, init="given", start=[7]), r"indices\[0\] = 7"),
        (lambda: phase.exhaustive([1.0], np.ones((1, 30)), 1.0, 2), "max_configurations"),
        (lambda: phase.exact_single_user([1.0, 1.0], np.ones((2, 3)), 1.0, 2), "single-device"),
        (lambda: phase.quantised_alignment([1.0], [[1.0]], 1.0, 2, device=3), "device = 3"),
    ],
)
def test_solver_errors_raise_value_error_with_the_rust_message(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_channel_coefficients_feed_the_solvers():
    c = channel.coefficients("paper", (150.0, 20.0), [0, 3, 7])
    assert c["cascaded"].shape == (3, 100) and c["cascaded"].dtype == np.complex128
    assert c["direct_gain"].shape == (3,) and (c["direct_gain"] > 0).all()
    assert c["snr_scale"] == pytest.approx(1e13)  # 20 dBm over -110 dBm
    assert c["bits_scale"] == 1.0
    assert c["uav_m"] == (150.0, 20.0, 50.0)
    sol = phase.bcd(c["direct_gain"], c["cascaded"], c["snr_scale"], 2)
    zeros = phase.objective(c["direct_gain"], c["cascaded"], c["snr_scale"], 2, np.zeros(100, dtype=int))
    assert sol.objective >= zeros
    same = channel.coefficients(None, (150.0, 20.0), [0, 3, 7])
    np.testing.assert_array_equal(same["cascaded"], c["cascaded"])
    fewer = channel.coefficients("paper", (150.0, 20.0), [3], config={"ris": {"elements": 10}})
    assert fewer["cascaded"].shape == (1, 10)
    with pytest.raises(ValueError, match="out of range|does not exist|index"):
        channel.coefficients("paper", (0.0, 0.0), [50])
    with pytest.raises(ValueError, match="at least one device"):
        channel.coefficients("paper", (0.0, 0.0), [])
    with pytest.raises(ValueError, match="not finite"):
        channel.coefficients("paper", (np.inf, 0.0), [0])


def test_propulsion_power():
    assert energy.power(0.0) == pytest.approx(168.49, abs=0.01)  # Zeng et al., hover
    v = np.array([[0.0, 10.0], [20.0, 30.0]])
    p = energy.power(v)
    assert p.shape == (2, 2) and p[0, 0] == energy.hover_power()
    assert p[0, 1] < p[0, 0]  # slow flight costs less than hovering
    with pytest.raises(ValueError, match="speed"):
        energy.power(-1.0)


def test_module_helpers():
    assert {"paper", "fig4", "ris-regime"} <= set(ris_uav.presets())
    assert ris_uav.simd_kernel()
    assert ris_uav.episode_seed(1, 2, 3) == ris_uav.episode_seed(1, 2, 3)
    assert ris_uav.episode_seed(1, 2, 3) != ris_uav.episode_seed(1, 2, 4)
