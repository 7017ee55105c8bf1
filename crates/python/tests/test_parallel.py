"""The fleet as a PettingZoo ParallelEnv: PettingZoo's own API test, the
masking convention, the separation kept, the global state, rendering and
bad arguments."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import ris_uav

SMALL_FLEET = {"devices": {"count": 20}, "time": {"horizon_slots": 30}}


def test_pettingzoos_parallel_api_test_passes():
    env = ris_uav.parallel_env(config=SMALL_FLEET)
    parallel_api_test(env, num_cycles=200)


def test_agents_observe_with_masks_and_keep_apart():
    env = ris_uav.parallel_env(uavs=4, min_separation=25.0, config=SMALL_FLEET)
    assert env.possible_agents == ["uav_0", "uav_1", "uav_2", "uav_3"]
    obs, infos = env.reset(seed=3)
    assert set(obs) == set(infos) == set(env.agents)
    space = env.observation_space("uav_0")
    for agent, o in obs.items():
        assert space.contains(o), agent
        assert o["action_mask"].dtype == np.int8 and o["action_mask"][4] == 1
    # The 3 nearest other UAVs close each observation, nearest first.
    # Then, for each of the 12 observed devices, how many moves nearer it is
    # to this UAV than to any other.
    o = obs["uav_2"]["observation"][:-12]
    assert o[-9::3].tolist() == [1.0, 1.0, 1.0]
    p = env.positions()
    gaps = sorted(np.hypot(*(p[u] - p[2])) for u in (0, 1, 3))
    # The paper's area is 300 m by 300 m.
    seen = [np.hypot(o[-8 + 3 * k] * 300.0, o[-7 + 3 * k] * 300.0) for k in range(3)]
    assert np.allclose(seen, gaps, atol=1e-3)
    assert env.state().shape == env.state_space.shape
    rng = np.random.default_rng(0)
    steps = 0
    while env.agents:
        actions = {}
        for agent in env.agents:
            allowed = np.flatnonzero(obs[agent]["action_mask"])
            actions[agent] = int(rng.choice(allowed))
        obs, rewards, terminations, truncations, infos = env.step(actions)
        steps += 1
        assert len(set(rewards.values())) == 1, "the reward is shared"
        p = env.positions()
        d = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
        assert d[~np.eye(4, dtype=bool)].min() >= 25.0
    assert steps == 30 and all(terminations.values())
    m = env.metrics()
    assert m["min_separation_m"] >= 25.0 and len(m["uav_energy_j"]) == 4
    assert m["contested_channels"] == 0
    assert np.isclose(sum(m["uav_energy_j"]), m["energy_j"])


def test_the_same_seed_plays_the_same_episode():
    def play(seed):
        env = ris_uav.parallel_env(config=SMALL_FLEET)
        obs, _ = env.reset(seed=seed)
        total = 0.0
        while env.agents:
            actions = {a: (k + len(a)) % 5 for k, a in enumerate(env.agents)}
            obs, rewards, *_ = env.step(actions)
            total += rewards["uav_0"]
        return total, env.metrics()

    assert play(11) == play(11)


def test_render_draws_every_uav():
    env = ris_uav.parallel_env(config=SMALL_FLEET, render_mode="rgb_array", render_size=(200, 160))
    env.reset(seed=1)
    image = env.render()
    assert image.shape == (160, 200, 3) and image.dtype == np.uint8
    assert ris_uav.parallel_env(config=SMALL_FLEET).render() is None


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"uavs": 0}, "fleet.uavs"),
        ({"uavs": 17}, "fleet.uavs"),
        ({"uavs": -1}, "uavs"),
        ({"min_separation": -1.0}, "fleet.min_separation_m"),
        ({"min_separation": "far"}, "min_separation"),
        ({"separation": "fence"}, "separation"),
        ({"separation_penalty": -1.0}, "separation_penalty"),
        ({"render_mode": "human"}, "render_mode"),
        ({"agent_reward": "selfish"}, "agent_reward"),
        ({"agent_reward": "own", "objective": "energy-efficiency"}, "reward"),
    ],
)
def test_bad_arguments_are_value_errors_naming_them(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        ris_uav.parallel_env(config=SMALL_FLEET, **kwargs)


def test_agent_rewards_credit_each_uavs_completions():
    # The same world and moves under the three agent rewards: each UAV's own
    # completions add up to the team's reward (the devices served), and with
    # the fleet's completions every agent gets the team's.
    envs = {
        r: ris_uav.parallel_env(config=SMALL_FLEET, agent_reward=r)
        for r in ("team", "own", "completions")
    }
    obs = {r: e.reset(seed=4)[0] for r, e in envs.items()}
    rng = np.random.default_rng(1)
    served, split = 0.0, False
    while envs["team"].agents:
        team = obs["team"]
        actions = {a: int(rng.choice(np.flatnonzero(team[a]["action_mask"]))) for a in team}
        steps = {r: e.step(actions) for r, e in envs.items()}
        obs = {r: step[0] for r, step in steps.items()}
        shared = steps["team"][1]
        reward = shared["uav_0"]
        own = steps["own"][1]
        assert sum(own.values()) == reward
        assert all(r == reward for r in steps["completions"][1].values())
        served += reward
        split |= len(set(own.values())) > 1
    assert served == envs["team"].metrics()["served"] > 0
    assert split, "no slot credited the UAVs differently"


def test_bad_actions_are_value_errors():
    env = ris_uav.parallel_env(config=SMALL_FLEET)
    with pytest.raises(ValueError, match="call reset"):
        env.step({a: 0 for a in env.possible_agents})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="missing"):
        env.step({"uav_0": 0})
    with pytest.raises(ValueError, match="expected a move"):
        env.step({a: 7 for a in env.agents})


def test_the_single_env_refuses_a_fleet():
    with pytest.raises(ValueError, match="parallel_env"):
        ris_uav.RisUavEnv("multi-uav")


def test_a_pickled_env_is_a_fresh_one_with_the_same_settings():
    import pickle

    env = ris_uav.parallel_env(uavs=2, min_separation=30.0, config=SMALL_FLEET)
    obs, _ = env.reset(seed=4)
    env.step({agent: 4 for agent in env.agents})
    copy = pickle.loads(pickle.dumps(env))
    assert copy.possible_agents == env.possible_agents and copy.agents == []
    again, _ = copy.reset(seed=4)
    for agent in env.possible_agents:
        assert np.array_equal(again[agent]["observation"], obs[agent]["observation"])
