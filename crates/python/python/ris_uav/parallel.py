"""``parallel_env``: a fleet of UAVs as a PettingZoo ``ParallelEnv``."""

from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import _config
from ._ris_uav import Fleet as _NativeFleet
from .env import MOVES


class RisUavParallelEnv(ParallelEnv):
    """A fleet of ``U`` UAVs collecting data through one RIS (the paper's
    future work), one agent per UAV: ``uav_0``, ``uav_1``, ...

    Each step is one slot. Every agent chooses its UAV's move
    (``Discrete(5)``: left, right, forward, backward, hover); its ``C``
    channels go to GreedyDeadline's earliest-deadline rule at its landing
    position among the devices the agents before it left, so no device is
    scheduled twice; one RIS configuration (BCD by default) serves all links.
    A move that would bring two UAVs closer than ``min_separation`` metres
    becomes hovering (``separation="shield"``, the default) or costs reward
    (``"penalty"``). The reward is shared: the devices served in the slot
    (with the default objective), unless ``agent_reward`` says otherwise. The
    episode ends after slot ``N`` for every agent.

    Observations follow PettingZoo's masking convention: a dict with
    ``"observation"`` (``float32``, entries in ``[-3, 4]``: the trajectory
    formulation's view from the agent's UAV, then its 3 nearest other UAVs,
    nearest first, each ``1`` and its offset over the area's size, zeros
    where the fleet has fewer others; then, for each observed device, how
    many moves nearer it is to this UAV than to any other, in ``[-3, 3]``;
    so the length does not depend on the number of UAVs) and ``"action_mask"`` (``int8``,
    1 for the moves that stay inside the area and keep the separation from
    the other UAVs' current positions). ``state()`` is the world's
    observation (every UAV's position and every device), for a centralised
    critic. Infos are per agent: the slot's summary (``served_now``, ``bits``,
    ``energy_j``, ``blocked_moves``, ...), the same for all.

    Args:
        preset: a scenario preset (``"multi-uav"`` is the paper's world with
            100 devices and 3 UAVs kept 20 m apart); ``"multi-uav"`` when
            neither a preset nor ``toml_path`` is given.
        uavs: the number of UAVs (default: the scenario's); another count
            than the scenario's starts them on the default spread.
        min_separation: the minimum separation in metres (default: the
            scenario's).
        separation: ``"shield"`` (default) or ``"penalty"``.
        separation_penalty: reward lost per pair too close in a slot, with
            ``"penalty"`` (default 1).
        config, toml_path, phase, channel, rician_k_db, objective,
        aoi_miss_penalty, env_config, observed_devices: as for
            ``ris_uav.RisUavEnv``.
        agent_reward: what each agent is rewarded with: ``"team"`` (default,
            the world's reward, shared), ``"own"`` (the objective's credit for
            the devices its UAV completed in the slot) or ``"completions"``
            (the credit for the devices the fleet completed, the same for
            every agent); the last two for the ``served`` and ``aoi``
            objectives (docs/marl.md).
        render_mode: ``"rgb_array"`` or ``None``; ``render()`` draws every
            UAV, its path and its separation circle.
        render_size: ``(width, height)`` of the rendered image in pixels.
    """

    metadata = {"render_modes": ["rgb_array"], "name": "ris_uav_fleet_v0", "render_fps": 4}

    def __init__(
        self,
        preset: Optional[str] = None,
        *,
        uavs: Optional[int] = None,
        min_separation: Optional[float] = None,
        separation: Optional[str] = None,
        separation_penalty: Optional[float] = None,
        config: Optional[Mapping[str, Any]] = None,
        toml_path: Optional[_config.PathLike] = None,
        phase: Optional[str] = None,
        channel: Optional[str] = None,
        rician_k_db: Optional[float] = None,
        objective: Optional[str] = None,
        aoi_miss_penalty: Optional[int] = None,
        env_config: Optional[Mapping[str, Any]] = None,
        observed_devices: int = 12,
        agent_reward: str = "team",
        render_mode: Optional[str] = None,
        render_size: Tuple[int, int] = (480, 480),
    ) -> None:
        # Every argument, for pickling (`__reduce__`); first, before any local.
        self._arguments = {k: v for k, v in locals().items() if k != "self"}
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f'`render_mode` = {render_mode!r}: expected "rgb_array" or None')
        if preset is None and toml_path is None:
            preset = "multi-uav"
        settings = dict(env_config or {})
        if separation is not None:
            if separation not in ("shield", "penalty"):
                raise ValueError(
                    f'`separation` = {separation!r}: expected "shield" or "penalty"'
                )
            settings["separation"] = separation
        if separation_penalty is not None:
            settings["separation_penalty"] = _config.check_float(
                separation_penalty, "separation_penalty"
            )
        self._core = _NativeFleet(
            **_config.world(preset, _config.with_rician_k(config, rician_k_db), toml_path),
            **_config.settings(settings, phase, channel, objective, aoi_miss_penalty),
            uavs=None if uavs is None else _config.check_count(uavs, "uavs"),
            min_separation=(
                None
                if min_separation is None
                else _config.check_float(min_separation, "min_separation")
            ),
            observed_devices=_config.check_int(observed_devices, "observed_devices"),
            agent_reward=agent_reward,
        )
        self.possible_agents = [f"uav_{u}" for u in range(self._core.agents)]
        self.agents = []
        self._observation_space = spaces.Dict(
            {
                "observation": spaces.Box(
                    -3.0, 4.0, shape=(self._core.observation_len,), dtype=np.float32
                ),
                "action_mask": spaces.Box(0, 1, shape=(len(MOVES),), dtype=np.int8),
            }
        )
        self._action_space = spaces.Discrete(len(MOVES))
        self.state_space = spaces.Box(-1.0, 1.0, shape=(self._core.state_len,), dtype=np.float32)
        self.render_mode = render_mode
        self.render_size = (
            _config.check_int(render_size[0], "render_size[0]"),
            _config.check_int(render_size[1], "render_size[1]"),
        )
        self._rng = np.random.default_rng()
        self._moves = np.zeros(self._core.agents, dtype=np.int64)

    def __reduce__(self):
        """Pickles the settings, not the running episode: the copy is a fresh
        environment built with the same arguments (what vector-env and
        multiprocessing wrappers, SuperSuit's among them, need)."""
        return (_rebuilt, (type(self), self._arguments))

    # PettingZoo API.

    def observation_space(self, agent: str) -> spaces.Space:
        """The same for every agent (class docs)."""
        return self._observation_space

    def action_space(self, agent: str) -> spaces.Space:
        """``Discrete(5)``: the moves of ``ris_uav.MOVES``."""
        return self._action_space

    def reset(
        self, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> Tuple[Dict[str, dict], Dict[str, dict]]:
        """Starts the Rust fleet's episode of ``seed`` (a seed drawn from the
        environment's generator when ``None``). No ``options`` are defined;
        a dict given is accepted and has no effect (PettingZoo's API test
        passes one)."""
        if options is not None and not isinstance(options, Mapping):
            raise ValueError(f"`options` must be a dict, got {type(options).__name__}")
        if seed is not None:
            seed = _config.check_seed(seed)
            self._rng = np.random.default_rng(seed)
        else:
            seed = int(self._rng.integers(0, 2**63))
        obs, masks = self._core.reset(seed)
        self.agents = list(self.possible_agents)
        return self._observations(obs, masks), {a: {} for a in self.agents}

    def step(self, actions: Mapping[str, Any]) -> Tuple[dict, dict, dict, dict, dict]:
        """Plays one slot with every live agent's move."""
        if not self.agents:
            raise ValueError("the episode is over: call reset() first")
        if set(actions) != set(self.agents):
            missing = sorted(set(self.agents) - set(actions))
            extra = sorted(set(actions) - set(self.agents))
            raise ValueError(f"`actions` must name every agent: missing {missing}, unknown {extra}")
        for u, agent in enumerate(self.possible_agents):
            self._moves[u] = _config.check_int(actions[agent], f"actions[{agent!r}]")
        obs, masks, reward, terminated, truncated, info = self._core.step(self._moves)
        agents = self.agents
        observations = self._observations(obs, masks)
        own = self._core.agent_rewards()
        if own is None:
            rewards = {a: reward for a in agents}
        else:
            rewards = {a: float(own[u]) for u, a in enumerate(self.possible_agents)}
        terminations = {a: terminated for a in agents}
        truncations = {a: truncated for a in agents}
        infos = {a: dict(info) for a in agents}
        if terminated or truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """The world's observation: every UAV's position and every device's
        position, window and progress (``RisUavEnv``'s observation)."""
        return self._core.state()

    def render(self) -> Optional[np.ndarray]:
        """The area, the devices, every UAV with its path and its separation
        circle as a ``(height, width, 3)`` ``uint8`` image."""
        if self.render_mode is None:
            return None
        w, h = self.render_size
        return self._core.render(w, h)

    def close(self) -> None:
        """Nothing to release."""

    # Beyond PettingZoo.

    def metrics(self) -> dict:
        """The episode's metrics so far, with the fleet's
        (``min_separation_m``, ``blocked_moves``, ``separation_violations``,
        ``contested_channels``, ``uav_energy_j``)."""
        return self._core.metrics()

    def positions(self) -> np.ndarray:
        """Every UAV's position, ``(U, 2)`` metres."""
        return self._core.positions()

    def _observations(self, obs: np.ndarray, masks: np.ndarray) -> Dict[str, dict]:
        return {
            a: {"observation": obs[u], "action_mask": masks[u]}
            for u, a in enumerate(self.possible_agents)
        }


def parallel_env(preset: Optional[str] = None, **kwargs: Any) -> RisUavParallelEnv:
    """A fleet of UAVs as a PettingZoo ``ParallelEnv`` (``RisUavParallelEnv``)."""
    return RisUavParallelEnv(preset, **kwargs)


def _rebuilt(cls, arguments):
    """An environment of class ``cls`` built with ``arguments`` (unpickling)."""
    return cls(**arguments)
