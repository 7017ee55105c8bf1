"""VecRisUavEnv: equal to n single environments with Gymnasium's same-step
autoreset, and its errors."""

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, VectorEnv

import ris_uav
from conftest import SMALL


def _assert_infos_equal(got, want, where):
    assert set(got) == set(want), (where, sorted(got), sorted(want))
    for key, value in want.items():
        if isinstance(value, dict):
            _assert_infos_equal(got[key], value, f"{where}/{key}")
        elif key == "final_obs":
            for g, w in zip(got[key], value):
                if w is None:
                    assert g is None, where
                else:
                    np.testing.assert_array_equal(g, w, err_msg=where)
        else:
            g = np.asarray(got[key])
            w = np.asarray(value)
            assert g.dtype == w.dtype, (where, key, g.dtype, w.dtype)
            np.testing.assert_array_equal(g, w, err_msg=f"{where}/{key}")


class _Expected:
    """n single RisUavEnvs stepped as Gymnasium's SyncVectorEnv does with
    AutoresetMode.SAME_STEP, reset with the vector's episode seeds."""

    def __init__(self, n, seed, **kwargs):
        self.envs = [ris_uav.RisUavEnv(**kwargs) for _ in range(n)]
        self.seed = seed
        self.episode = [0] * n
        self.num_envs = n

    _add_info = VectorEnv._add_info

    def reset(self):
        infos, obs = {}, []
        for i, env in enumerate(self.envs):
            o, info = env.reset(seed=ris_uav.episode_seed(self.seed, i, 0))
            obs.append(o)
            infos = self._add_info(infos, info, i)
        return np.stack(obs), infos

    def step(self, actions):
        infos, obs, rewards, terms, truncs = {}, [], [], [], []
        for i, env in enumerate(self.envs):
            o, r, te, tr, info = env.step(actions[i])
            if te or tr:
                infos = self._add_info(infos, {"final_obs": o, "final_info": info}, i)
                self.episode[i] += 1
                o, info = env.reset(seed=ris_uav.episode_seed(self.seed, i, self.episode[i]))
            infos = self._add_info(infos, info, i)
            obs.append(o)
            rewards.append(r)
            terms.append(te)
            truncs.append(tr)
        return np.stack(obs), np.array(rewards), np.array(terms), np.array(truncs), infos


@pytest.mark.parametrize("action_space", ris_uav.ACTION_SPACES)
@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("played_before", [0, 27])
def test_the_vector_equals_n_single_environments(action_space, threads, played_before):
    n, seed = 3, 11
    kwargs = dict(config=SMALL, action_space=action_space)
    vec = ris_uav.VecRisUavEnv(n, threads=threads, **kwargs)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert vec.threads == threads
    if played_before:
        # Another seed's episodes, one ended and one halfway: the reset below
        # re-seeds the same Rust vector, which then plays as a new one.
        vec.reset(seed=99)
        vec.action_space.seed(1)
        for _ in range(played_before):
            vec.step(vec.action_space.sample())
    expected = _Expected(n, seed, **kwargs)
    obs, infos = vec.reset(seed=seed)
    want_obs, want_infos = expected.reset()
    np.testing.assert_array_equal(obs, want_obs)
    _assert_infos_equal(infos, want_infos, "reset")
    vec.action_space.seed(5)
    ended = 0
    for k in range(45):
        actions = vec.action_space.sample()
        if action_space == "dict":
            singles = [{"move": actions["move"][i], "schedule": actions["schedule"][i]} for i in range(n)]
        else:
            singles = list(actions)
        got = vec.step(actions)
        want = expected.step(singles)
        where = f"step {k}"
        np.testing.assert_array_equal(got[0], want[0], err_msg=where)
        assert got[0].dtype == np.float32 and got[0].shape == vec.observation_space.shape
        np.testing.assert_array_equal(got[1], want[1], err_msg=where)
        np.testing.assert_array_equal(got[2], want[2], err_msg=where)
        np.testing.assert_array_equal(got[3], want[3], err_msg=where)
        _assert_infos_equal(got[4], want[4], where)
        ended += int(got[2].sum())
    assert ended == 2 * n  # two episodes of 20 slots ended in every environment
    vec.close()


def test_episodes_follow_the_seed_streams():
    vec = ris_uav.VecRisUavEnv(2, config=SMALL, threads=2)
    a, _ = vec.reset(seed=4)
    b, _ = vec.reset(seed=4)
    np.testing.assert_array_equal(a, b)
    c, _ = vec.reset(seed=5)
    assert not np.array_equal(a, c)
    single = ris_uav.RisUavEnv(config=SMALL)
    np.testing.assert_array_equal(single.reset(seed=ris_uav.episode_seed(5, 1, 0))[0], c[1])
    vec.reset()  # drawn from np_random
    assert vec.action_masks().shape == (2, 8)
    assert vec.metrics(1)["slots"] == 0


def test_final_info_holds_the_episode_metrics():
    vec = ris_uav.VecRisUavEnv(2, config=SMALL, threads=1)
    vec.reset(seed=0)
    hover = np.tile([4, 8, 8, 8], (2, 1))
    for _ in range(19):
        *_, infos = vec.step(hover)
        assert "final_info" not in infos
    obs, rewards, terminated, truncated, infos = vec.step(hover)
    assert terminated.all() and not truncated.any()
    assert infos["_final_obs"].all()
    metrics = infos["final_info"]["metrics"]
    assert (metrics["slots"] == 20).all() and metrics["slots"].dtype == np.int64
    assert (metrics["served"] == 0).all()
    assert infos["final_info"]["slot"].tolist() == [20, 20]
    assert "slot" not in infos  # every environment ended: only the reset info is left
    assert vec.metrics(0)["slots"] == 0


@pytest.mark.parametrize(
    "actions, message",
    [
        (np.zeros((2, 3), dtype=np.int64), r"shape \(2, 4\)"),
        (np.zeros((2, 4)), "integers"),
        (np.array([[0, 0, 0, 0], [9, 0, 0, 0]]), r"env 1: `action\[0\]` = 9"),
        (np.array([[0, 0, 0, 0], [0, 0, 0, 9]]), r"env 1: `action\[3\]` = 9"),
    ],
)
def test_bad_actions_raise_value_error(actions, message):
    vec = ris_uav.VecRisUavEnv(2, config=SMALL)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        vec.step(actions)


def test_bad_arguments_raise_value_error():
    with pytest.raises(ValueError, match="num_envs"):
        ris_uav.VecRisUavEnv(0)
    with pytest.raises(ValueError, match="threads"):
        ris_uav.VecRisUavEnv(2, threads=0)
    with pytest.raises(ValueError, match=r"ris\.bits"):
        ris_uav.VecRisUavEnv(2, config={"ris": {"bits": 9}})
    vec = ris_uav.VecRisUavEnv(2)
    with pytest.raises(ValueError, match="reset"):
        vec.step(np.zeros((2, 4), dtype=np.int64))
