"""``VecRisUavEnv``: many RIS-UAV environments stepped in one Rust call."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Tuple

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _config
from ._ris_uav import Env as _NativeEnv
from ._ris_uav import VecEnv as _NativeVecEnv
from .env import make_spaces

#: The per-slot info entries, with their dtypes as Gymnasium batches them.
SLOT_INFO = (
    ("slot", np.int64),
    ("served_now", np.int64),
    ("bits", np.float64),
    ("wasted_channels", np.int64),
    ("blocked_move", np.bool_),
    ("phase_objective", np.float64),
    ("energy_j", np.float64),
)


class VecRisUavEnv(VectorEnv):
    """``num_envs`` RIS-UAV environments in lockstep, as a Gymnasium
    ``VectorEnv`` with same-step autoreset (``metadata["autoreset_mode"]`` is
    ``AutoresetMode.SAME_STEP``).

    One ``step`` is one call into Rust: the actions go in as one integer
    array, the environments step on ``threads`` threads with the interpreter
    released, and observations, rewards, flags and infos come back as numpy
    arrays; there is no per-environment Python loop.

    When an environment's episode ends in a step, it is reset in the same
    step: the observation returned for it is the new episode's first, the
    ended episode's last observation is ``infos["final_obs"][i]`` and the
    step's info is in ``infos["final_info"]`` (with ``metrics``), exactly as
    Gymnasium's ``SyncVectorEnv(..., autoreset_mode=AutoresetMode.SAME_STEP)``
    arranges them.

    Seeds: ``reset(seed=s)`` makes environment ``i`` play the episodes of
    seeds ``ris_uav.episode_seed(s, i, 0)``, ``episode_seed(s, i, 1)``, ...,
    each the Rust environment's episode of that seed, so a single
    ``RisUavEnv`` reset with the same seeds plays the same episodes.

    Args: ``num_envs``, ``threads`` (default: one per core, at most one per
    environment), and the arguments of ``RisUavEnv`` (``preset``, ``config``,
    ``toml_path``, ``phase``, ``channel``, ``rician_k_db``, ``objective``,
    ``aoi_miss_penalty``, ``env_config``, ``action_space``,
    ``observed_devices``). Actions are batches of the single environment's
    action: ``(num_envs, 1 + C)`` integers for ``"multi_discrete"``, a dict of
    ``move`` ``(num_envs,)`` and ``schedule`` ``(num_envs, C)`` for
    ``"dict"``, ``(num_envs,)`` moves for ``"trajectory"``.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        preset: Optional[str] = None,
        *,
        config: Optional[Mapping[str, Any]] = None,
        toml_path: Optional[_config.PathLike] = None,
        phase: Optional[str] = None,
        channel: Optional[str] = None,
        rician_k_db: Optional[float] = None,
        objective: Optional[str] = None,
        aoi_miss_penalty: Optional[int] = None,
        env_config: Optional[Mapping[str, Any]] = None,
        action_space: str = "multi_discrete",
        observed_devices: int = 12,
        threads: Optional[int] = None,
    ) -> None:
        num_envs = _config.check_int(num_envs, "num_envs")
        if num_envs < 1:
            raise ValueError(f"`num_envs` = {num_envs}: expected at least 1")
        if threads is None:
            threads = max(1, min(num_envs, os.cpu_count() or 1))
        args = dict(
            **_config.world(preset, _config.with_rician_k(config, rician_k_db), toml_path),
            **_config.settings(env_config, phase, channel, objective, aoi_miss_penalty),
            action_space=action_space,
            observed_devices=_config.check_int(observed_devices, "observed_devices"),
        )
        single = _NativeEnv(**args)
        threads = _config.check_int(threads, "threads")
        if threads < 1:
            raise ValueError(f"`threads` = {threads}: expected at least 1")
        self._core = _NativeVecEnv(num_envs, **args, threads=threads)
        self._kind = single.action_space
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = make_spaces(single)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._alive = np.ones(num_envs, dtype=np.bool_)

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> Tuple[np.ndarray, dict]:
        """Starts every environment afresh (see the class docs for the
        seeds); ``seed=None`` draws a seed from ``np_random``. No ``options``
        are defined."""
        if options:
            raise ValueError(f"`options`: VecRisUavEnv takes none, got {options!r}")
        if seed is not None:
            seed = _config.check_seed(seed)
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63))
        obs, masks = self._core.reset(seed)
        return obs, {"action_mask": masks, "_action_mask": self._alive.copy()}

    def _flat_actions(self, actions: Any) -> np.ndarray:
        n = self.num_envs
        if self._kind == "dict":
            if not isinstance(actions, Mapping) or set(actions) != {"move", "schedule"}:
                raise ValueError('`actions` must be a dict with the keys "move" and "schedule"')
            move = np.asarray(actions["move"])
            schedule = np.asarray(actions["schedule"])
            if move.dtype.kind not in "iu" or schedule.dtype.kind not in "iu":
                raise ValueError('`actions["move"]` and `actions["schedule"]` must be integers')
            if move.shape != (n,) or schedule.ndim != 2 or schedule.shape[0] != n:
                raise ValueError(
                    f'`actions["move"]` must have shape ({n},) and `actions["schedule"]` '
                    f"({n}, C), got {move.shape} and {schedule.shape}"
                )
            flat = np.concatenate((move.reshape(n, 1), schedule), axis=1)
        else:
            flat = np.asarray(actions)
            if flat.dtype.kind not in "iu":
                raise ValueError(f"`actions` must be integers, got {flat.dtype}")
            want = (n,) if self._kind == "trajectory" else (n, self._core.action_len)
            if flat.shape != want:
                raise ValueError(f"`actions` must have shape {want}, got {flat.shape}")
        return np.ascontiguousarray(flat, dtype=np.int64).reshape(-1)

    def step(
        self, actions: Any
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Steps every environment with its action; see the class docs."""
        d = self._core.step(self._flat_actions(actions))
        ended = d["ended"]
        infos: dict = {}
        if ended.any():
            alive = ~ended
            final_obs = np.full(self.num_envs, None, dtype=object)
            rows = d["final_obs"]
            for i in np.flatnonzero(ended):
                final_obs[i] = rows[i]
            infos["final_obs"] = final_obs
            infos["_final_obs"] = ended
            final_info: dict = {}
            for key, _ in SLOT_INFO:
                final_info[key] = np.where(ended, d[key], 0).astype(d[key].dtype, copy=False)
                final_info["_" + key] = ended
            final_info["action_mask"] = d["final_action_mask"]
            final_info["_action_mask"] = ended
            metrics = {}
            for key, column in d["metrics"].items():
                metrics[key] = column
                metrics["_" + key] = ended
            final_info["metrics"] = metrics
            final_info["_metrics"] = ended
            infos["final_info"] = final_info
            infos["_final_info"] = ended
            if alive.any():
                for key, _ in SLOT_INFO:
                    infos[key] = np.where(alive, d[key], 0).astype(d[key].dtype, copy=False)
                    infos["_" + key] = alive
        else:
            for key, _ in SLOT_INFO:
                infos[key] = d[key]
                infos["_" + key] = self._alive.copy()
        infos["action_mask"] = d["action_mask"]
        infos["_action_mask"] = self._alive.copy()
        return d["obs"], d["reward"], d["terminated"], d["truncated"], infos

    def action_masks(self) -> np.ndarray:
        """The current action masks, ``(num_envs, mask_len)``."""
        return self._core.action_masks()

    def metrics(self, i: int) -> dict:
        """The metrics so far of environment ``i``'s current episode."""
        return self._core.metrics(_config.check_int(i, "i"))

    @property
    def config(self) -> dict:
        """The resolved scenario config (every field)."""
        return json.loads(self._core.config_json())

    @property
    def env_config(self) -> dict:
        """The resolved MDP settings."""
        return json.loads(self._core.env_config_json())

    @property
    def threads(self) -> int:
        """Threads stepping the environments."""
        return self._core.threads

    def close_extras(self, **kwargs: Any) -> None:
        """Stops the worker threads."""
        core = getattr(self, "_core", None)
        if core is not None:
            core.close()
