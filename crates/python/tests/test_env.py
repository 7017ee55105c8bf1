"""RisUavEnv: Gymnasium conformance, equality with the Rust environment,
errors."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ris_uav
from conftest import SMALL

SLOT_KEYS = ("slot", "served_now", "bits", "wasted_channels", "blocked_move", "phase_objective")


@pytest.mark.parametrize("action_space", ris_uav.ACTION_SPACES)
def test_check_env_passes(action_space):
    env = gym.make(
        "RisUav-v0", config=SMALL, action_space=action_space, render_mode="rgb_array"
    ).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=False)


@pytest.mark.parametrize("action_space", ris_uav.ACTION_SPACES)
def test_check_env_passes_on_the_paper_preset(action_space):
    env = gym.make("RisUav-v0", preset="paper", action_space=action_space)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_registered_as_risuav_v0():
    env = gym.make("RisUav-v0", preset="fig4")
    assert env.unwrapped.devices == 10
    obs, info = env.reset(seed=0)
    assert obs.shape == (6 * 10 + 3,) and obs.dtype == np.float32
    assert info["action_mask"].shape == (10,)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert info["slot"] == 1


def test_spaces_match_the_rust_observation_and_action():
    env = ris_uav.RisUavEnv("paper")
    assert env.observation_space.shape == (6 * 50 + 3,)
    assert env.observation_space.dtype == np.float32
    assert list(env.action_space.nvec) == [5, 51, 51, 51]
    d = ris_uav.RisUavEnv("paper", action_space="dict").action_space
    assert d["move"].n == 5 and list(d["schedule"].nvec) == [51, 51, 51]
    t = ris_uav.RisUavEnv("paper", action_space="trajectory")
    assert t.action_space.n == 5 and t.observation_space.shape == (3 + 12 * 12,)


def _replay(case, action_space=None):
    kwargs = dict(case["kwargs"])
    if action_space is not None:
        kwargs["action_space"] = action_space
    env = ris_uav.RisUavEnv(**kwargs)
    assert env.config == case["scenario_config"]
    kind = env.action_space_kind
    for episode in case["episodes"]:
        obs, info = env.reset(seed=episode["seed"])
        np.testing.assert_array_equal(obs, np.array(episode["reset_obs"], dtype=np.float32))
        np.testing.assert_array_equal(info["action_mask"], episode["reset_mask"])
        for k, step in enumerate(episode["steps"]):
            flat = step["action"]
            if kind == "trajectory":
                action = flat[0]
            elif kind == "dict":
                action = {"move": flat[0], "schedule": np.array(flat[1:])}
            else:
                action = np.array(flat)
            obs, reward, terminated, truncated, info = env.step(action)
            where = f"{case['name']}, seed {episode['seed']}, step {k}"
            np.testing.assert_array_equal(
                obs, np.array(step["obs"], dtype=np.float32), err_msg=where
            )
            assert reward == step["reward"], where
            assert (terminated, truncated) == (step["terminated"], step["truncated"]), where
            for key in SLOT_KEYS:
                assert info[key] == step["info"][key], (where, key)
            np.testing.assert_array_equal(info["action_mask"], step["mask"], err_msg=where)
            assert ("metrics" in info) == terminated
        if episode["steps"][-1]["terminated"]:
            assert env.metrics() == episode["metrics"]
            assert info["metrics"] == episode["metrics"]


def test_seeded_episodes_equal_the_rust_environment(trajectories):
    names = [c["name"] for c in trajectories["cases"]]
    assert names == ["paper-bcd", "ris-regime-sampled-random", "trajectory-exact"]
    for case in trajectories["cases"]:
        _replay(case)


def test_dict_actions_equal_multi_discrete_actions(trajectories):
    for case in trajectories["cases"][:2]:
        _replay(case, action_space="dict")


def test_the_fixture_episodes_are_not_trivial(trajectories):
    steps = [s for c in trajectories["cases"][:2] for e in c["episodes"] for s in e["steps"]]
    assert sum(s["info"]["bits"] > 0 for s in steps) > 5
    assert any(s["info"]["wasted_channels"] > 0 for s in steps)
    assert sum(s["reward"] for s in steps) >= 1


def test_seeding_follows_gymnasium():
    env = ris_uav.RisUavEnv(config=SMALL)
    a, _ = env.reset(seed=5)
    b, _ = env.reset(seed=5)
    np.testing.assert_array_equal(a, b)
    c, _ = env.reset(seed=6)
    assert not np.array_equal(a, c)
    # Unseeded resets continue np_random: the same sequence after the same seed.
    env.reset(seed=9)
    first = [env.reset()[0] for _ in range(3)]
    env.reset(seed=9)
    second = [env.reset()[0] for _ in range(3)]
    for x, y in zip(first, second):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(first[0], first[1])


def test_a_whole_episode_terminates_at_the_horizon():
    env = ris_uav.RisUavEnv(config=SMALL)
    env.reset(seed=1)
    hover = np.array([4, 8, 8, 8])
    for n in range(1, 21):
        obs, reward, terminated, truncated, info = env.step(hover)
        assert info["slot"] == n and not truncated
        assert terminated == (n == 20)
        assert reward == 0.0 and info["bits"] == 0.0
    assert info["metrics"]["slots"] == 20 and info["metrics"]["served"] == 0
    assert not info["action_mask"].any()
    with pytest.raises(ValueError, match="episode is over"):
        env.step(hover)


@pytest.mark.parametrize(
    "config, field",
    [
        ({"ris": {"bits": 0}}, "ris.bits"),
        ({"ris": {"bitz": 3}}, "bitz"),
        ({"devices": {"count": "many"}}, "devices.count"),
        ({"radio": {"channels": 0}}, "radio.channels"),
        ({"uav": {"start_x_m": 1e9}}, "uav.start_x_m"),
        ({"channel": {"beta_1": -1.0}}, "channel.beta_1"),
        ({"devices": {"data_bits": {"uniform": {"min": 5.0, "max": 1.0}}}}, "devices.data_bits.uniform.max"),
        ({"nonsense": 1}, "nonsense"),
    ],
)
def test_bad_configs_raise_value_error_naming_the_field(config, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        ris_uav.RisUavEnv(config=config)


def test_config_overlays_keep_the_preset():
    c = ris_uav.scenario_config("ris-regime", config={"devices": {"count": 7}})
    assert c["devices"]["count"] == 7
    assert c["channel"]["beta_1"] == 3.35
    assert c["devices"]["data_bits"] == {"fixed": 50.0}
    u = ris_uav.scenario_config(config={"devices": {"data_bits": {"uniform": {"min": 10.0, "max": 90.0}}}})
    assert u["devices"]["data_bits"] == {"uniform": {"min": 10.0, "max": 90.0}}


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"preset": "nope"}, "unknown preset `nope`"),
        ({"phase": "bcdx"}, "`phase`"),
        ({"env_config": {"shaping": {"progress_weight": -1.0}}}, "shaping.progress_weight"),
        ({"env_config": {"bcd": {"max_sweeps": 0}}}, "max_sweeps"),
        ({"env_config": {"record": True}}, "record"),
        ({"action_space": "box"}, "`action_space`"),
        ({"observed_devices": 0}, "observed_devices"),
        ({"toml_path": "/nonexistent/world.toml"}, "/nonexistent/world.toml"),
        ({"preset": "paper", "toml_path": "x.toml"}, "not both"),
        ({"render_mode": "human"}, "render_mode"),
        ({"channel": "rayleigh"}, "`channel`"),
        ({"objective": "fame"}, "`objective`"),
        ({"aoi_miss_penalty": 2.5}, "aoi_miss_penalty"),
        ({"rician_k_db": float("nan")}, "rician_k_db"),
    ],
)
def test_bad_arguments_raise_value_error(kwargs, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        ris_uav.RisUavEnv(**kwargs)


def test_a_toml_file_gives_the_world(tmp_path):
    path = tmp_path / "world.toml"
    path.write_text("[devices]\ncount = 5\n[time]\nhorizon_slots = 30\n")
    env = ris_uav.RisUavEnv(toml_path=path, config={"radio": {"channels": 2}})
    assert (env.devices, env.horizon, env.channels) == (5, 30, 2)


@pytest.mark.parametrize(
    "action, field",
    [
        ([7, 0, 0, 0], r"`action\[0\]` = 7"),
        ([-1, 0, 0, 0], r"`action\[0\]` = -1"),
        ([0, 9, 0, 0], r"`action\[1\]` = 9: expected a device in 0\.\.=8"),
        ([0, 0, 0, -2], r"`action\[3\]` = -2"),
        ([0, 0, 0], "has 3 entries, expected 4"),
        ([0.5, 0, 0, 0], "integers"),
        ([[0, 0, 0, 0]], "1-D"),
    ],
)
def test_bad_actions_raise_value_error_naming_the_entry(action, field):
    env = ris_uav.RisUavEnv(config=SMALL)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=field):
        env.step(np.array(action))
    # Nothing happened: the next valid step is slot 1.
    assert env.step(np.array([4, 8, 8, 8]))[4]["slot"] == 1


def test_bad_dict_and_move_actions_raise_value_error():
    env = ris_uav.RisUavEnv(config=SMALL, action_space="dict")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r'`action\["schedule"\]\[1\]` = 99'):
        env.step({"move": 0, "schedule": np.array([0, 99, 0])})
    with pytest.raises(ValueError, match=r'`action\["move"\]` = 5'):
        env.step({"move": 5, "schedule": np.array([0, 1, 2])})
    with pytest.raises(ValueError, match="keys"):
        env.step([0, 1, 2, 3])
    t = ris_uav.RisUavEnv(config=SMALL, action_space="trajectory")
    t.reset(seed=0)
    with pytest.raises(ValueError, match="`action` = 5"):
        t.step(5)
    with pytest.raises(ValueError, match="integer"):
        t.step(1.5)


def test_repeated_and_none_entries_leave_channels_unused():
    env = ris_uav.RisUavEnv(config=SMALL)
    obs, info = env.reset(seed=3)
    for _ in range(20):
        awake = np.flatnonzero(info["action_mask"])
        if len(awake):
            break
        obs, _, _, _, info = env.step(np.array([4, 8, 8, 8]))
    d = int(awake[0])
    twin = ris_uav.RisUavEnv(config=SMALL)
    twin.reset(seed=3)
    for _ in range(env.state()["slot"]):
        twin.step(np.array([4, 8, 8, 8]))
    a = env.step(np.array([4, d, d, 8]))
    b = twin.step(np.array([4, 8, d, 8]))
    np.testing.assert_array_equal(a[0], b[0])
    assert a[4]["bits"] == b[4]["bits"] > 0
    assert a[4]["wasted_channels"] == 0


def test_render_draws_the_world():
    env = ris_uav.RisUavEnv(config=SMALL, render_mode="rgb_array", render_size=(200, 160))
    env.reset(seed=2)
    first = env.render()
    assert first.shape == (160, 200, 3) and first.dtype == np.uint8
    assert (first < 250).any() and (first == 255).all(axis=2).mean() > 0.5
    for move in (0, 0, 2, 2, 2):
        env.step(np.array([move, 8, 8, 8]))
    later = env.render()
    assert not np.array_equal(first, later)
    assert env.path().shape == (6, 2)
    big = env.rgb_array(640, 640)
    assert big.shape == (640, 640, 3)
    with pytest.raises(ValueError, match="width"):
        env.rgb_array(10, 10)


def test_render_without_a_mode_warns_and_returns_none():
    env = ris_uav.RisUavEnv(config=SMALL)
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_state_scenario_and_metrics():
    env = ris_uav.RisUavEnv(config=SMALL)
    env.reset(seed=4)
    s = env.scenario()
    assert s["device_positions_m"].shape == (8, 3)
    assert (s["deadline"] - s["window_start"] == 6).all()
    assert s["seed"] == 4
    st = env.state()
    assert st["slot"] == 0 and (st["served_at"] == -1).all()
    assert env.metrics()["slots"] == 0
    assert env.env_config["phases"] == "bcd"


@pytest.mark.parametrize("channel", ["paper", "rician"])
def test_the_aoi_objective_sums_to_minus_the_mean_aoi(channel):
    env = gym.make(
        "RisUav-v0", config=SMALL, channel=channel, rician_k_db=3.0, objective="aoi"
    )
    env.action_space.seed(0)
    for seed in range(3):
        env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            _, reward, terminated, truncated, info = env.step(env.action_space.sample())
            assert reward <= 0.0 and info["energy_j"] > 0.0
            total += reward
            done = terminated or truncated
        metrics = info["metrics"]
        assert abs(total + metrics["mean_aoi_slots"]) < 1e-9
        assert metrics["peak_aoi_slots"] >= metrics["mean_aoi_slots"]
    assert env.unwrapped.env_config["objective"] == "aoi"
    assert env.unwrapped.env_config["channel"] == channel


def test_energy_efficiency_objective_and_fixed_miss_penalty():
    env = ris_uav.RisUavEnv(config=SMALL, objective="energy-efficiency", aoi_miss_penalty=4)
    env.action_space.seed(1)
    assert env.env_config["objective"] == "energy_efficiency"
    assert env.env_config["aoi_penalty"] == {"slots": 4}
    env.reset(seed=2)
    total, done = 0.0, False
    while not done:
        _, reward, terminated, _, info = env.step(env.action_space.sample())
        total += reward
        done = terminated
    want = info["metrics"]["energy_efficiency_bits_per_kj"]
    assert abs(total - want) <= 1e-9 * max(1.0, want)
