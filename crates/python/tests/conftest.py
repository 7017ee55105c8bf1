"""Shared fixtures of the ris_uav tests."""

import json
import pathlib

import pytest

FIXTURES = pathlib.Path(__file__).parent / "fixtures"

#: A small world on the paper preset where things happen within 20 slots (as
#: the Rust test tests/fixtures.rs builds it): 8 devices of 20 bits with 6-slot
#: windows in 120 m x 120 m, the UAV and the RIS in the middle.
SMALL = {
    "devices": {"count": 8, "window_slots": 6, "data_bits": {"fixed": 20.0}},
    "time": {"horizon_slots": 20},
    "area": {"size_x_m": 120.0, "size_y_m": 120.0},
    "uav": {"start_x_m": 60.0, "start_y_m": 60.0},
    "ris": {"x_m": 60.0},
}


def load(name: str) -> dict:
    """A fixture written by the Rust test tests/fixtures.rs."""
    return json.loads((FIXTURES / name).read_text())


@pytest.fixture(scope="session")
def trajectories() -> dict:
    return load("trajectories.json")


@pytest.fixture(scope="session")
def solvers() -> dict:
    return load("solvers.json")


@pytest.fixture(scope="session")
def policy_episodes() -> dict:
    return load("policies.json")
