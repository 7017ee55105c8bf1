"""The baselines and the planner from Python equal the Rust run_episode."""

import numpy as np
import pytest

import ris_uav
from ris_uav import policies
from conftest import SMALL

POLICIES = {
    "greedy_deadline": policies.GreedyDeadline,
    "stationary": policies.Stationary,
    "random_walk": policies.RandomWalk,
    "planner": lambda: policies.Planner("fast"),
}


def test_episodes_equal_the_rust_run_episode(policy_episodes):
    rows = policy_episodes["episodes"]
    assert {r["policy"] for r in rows} == set(POLICIES)
    for row in rows:
        env = ris_uav.RisUavEnv(**row["kwargs"])
        metrics = POLICIES[row["policy"]]().run_episode(env, seed=row["seed"])
        assert metrics == row["metrics"], row
        if "bound" in row:
            bound = policies.upper_bound(env)
            assert bound == row["bound"], row
            assert bound["served"] >= metrics["served"]


def test_greedy_serves_devices_on_the_paper_preset(policy_episodes):
    paper = [r for r in policy_episodes["episodes"] if r["kwargs"] == {"preset": "paper"}]
    greedy = [r["metrics"]["served"] for r in paper if r["policy"] == "greedy_deadline"]
    walk = [r["metrics"]["served"] for r in paper if r["policy"] == "random_walk"]
    assert min(greedy) > 0 and sum(greedy) > sum(walk)


@pytest.mark.parametrize("action_space", ris_uav.ACTION_SPACES)
def test_acting_step_by_step_equals_run_episode(action_space):
    env = ris_uav.RisUavEnv(config=SMALL, action_space=action_space)
    greedy = policies.GreedyDeadline()
    whole = greedy.run_episode(env, seed=8)
    env.reset(seed=8)
    greedy.reset(8)
    terminated = False
    while not terminated:
        action = greedy.act(env)
        assert env.action_space.contains(action)
        *_, terminated, _, info = env.step(action)
    assert info["metrics"] == whole


def test_run_episode_leaves_the_path_for_rendering():
    env = ris_uav.RisUavEnv(config=SMALL, render_mode="rgb_array")
    policies.GreedyDeadline().run_episode(env, seed=1)
    assert env.path().shape == (21, 2)
    assert env.state()["slot"] == 20
    assert env.render().shape == (480, 480, 3)


def test_evaluate_and_summarise():
    rows = policies.evaluate(policies.Stationary(), range(3), config=SMALL)
    assert [r["seed"] for r in rows] == [0, 1, 2]
    s = policies.summarise(rows)
    assert s["slots"] == {"mean": 20.0, "sd": 0.0}


def test_bad_policy_arguments_raise_value_error():
    with pytest.raises(ValueError, match="budget"):
        policies.Planner("medium")
    with pytest.raises(ValueError, match="beam_width"):
        policies.Planner(beam_width=0)
    with pytest.raises(ValueError, match="RisUavEnv"):
        policies.GreedyDeadline().act(object())
    env = ris_uav.RisUavEnv(config=SMALL)
    with pytest.raises(ValueError, match="call reset"):
        policies.GreedyDeadline().act(env)
