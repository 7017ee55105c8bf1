"""``RisUavEnv``: the RIS-UAV data-collection MDP as a ``gymnasium.Env``."""

from __future__ import annotations

import json
from typing import Any, Mapping, Optional, SupportsFloat, Tuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _config
from ._ris_uav import Env as _NativeEnv

#: The action encodings (``action_space=``) and what they are.
ACTION_SPACES = ("multi_discrete", "dict", "trajectory")

#: The moves, in action-index order.
MOVES = ("left", "right", "forward", "backward", "hover")


def make_spaces(core: Any) -> Tuple[spaces.Space, spaces.Space]:
    """The observation and action spaces of a native environment."""
    kind = core.action_space
    if kind == "trajectory":
        observation = spaces.Box(-3.0, 4.0, shape=(core.observation_len,), dtype=np.float32)
        return observation, spaces.Discrete(len(MOVES))
    observation = spaces.Box(-1.0, 1.0, shape=(core.observation_len,), dtype=np.float32)
    devices, channels = core.devices, core.channels
    if kind == "dict":
        action = spaces.Dict(
            {
                "move": spaces.Discrete(len(MOVES)),
                "schedule": spaces.MultiDiscrete(np.full(channels, devices + 1, dtype=np.int64)),
            }
        )
    else:
        action = spaces.MultiDiscrete(
            np.array([len(MOVES)] + [devices + 1] * channels, dtype=np.int64)
        )
    return observation, action


def _integers(value: Any, name: str) -> np.ndarray:
    """A 1-D array of integers (``int64``), else ``ValueError`` naming ``name``."""
    a = np.asarray(value)
    if a.dtype.kind not in "iu" or a.ndim != 1:
        raise ValueError(
            f"`{name}` must be a 1-D array of integers, got {a.dtype} of shape {a.shape}"
        )
    return np.ascontiguousarray(a, dtype=np.int64)


def flat_action(kind: str, action: Any) -> np.ndarray:
    """The paper's action as the flat ``[move, device per channel..]`` array."""
    if kind == "dict":
        if not isinstance(action, Mapping) or set(action) != {"move", "schedule"}:
            raise ValueError('`action` must be a dict with the keys "move" and "schedule"')
        move = _config.check_int(action["move"], 'action["move"]')
        schedule = _integers(action["schedule"], 'action["schedule"]')
        return np.concatenate((np.array([move], dtype=np.int64), schedule))
    return _integers(action, "action")


class RisUavEnv(gym.Env):
    """The MDP of RIS-assisted UAV data collection (Sec. IV-A of the paper).

    Each step is one slot: the UAV makes one of 5 moves (left, right, forward,
    backward, hover; a move out of the area keeps it in place), up to ``C``
    scheduled devices that are awake and unfinished send, the RIS phases are
    chosen by ``phase`` (BCD by default) and each sender gets
    ``B tau log2(1 + SNR)`` bits. The reward is the number of devices whose
    upload completed in the slot (with ``objective="served"``, the default).
    The episode terminates after slot ``N``.

    Args:
        preset: a scenario preset (``"paper"``, ``"fig4"``, ``"ris-regime"``;
            ``ris_uav.presets()`` lists them); ``"paper"`` when neither a
            preset nor ``toml_path`` is given.
        config: a dict in the config file's shape laid over the preset or the
            file, section by section, e.g. ``{"devices": {"count": 10}}``.
        toml_path: a ``.toml`` or ``.json`` scenario config file.
        phase: the phase method: ``"bcd"``, ``"exact_single_user"``,
            ``"quantised_alignment"``, ``"random"`` or ``"no_ris"``.
        channel: the channel model: ``"paper"`` (default) or ``"rician"``
            (Rician fading on the RIS links, the scattered part drawn each
            slot).
        rician_k_db: the RIS links' Rician factor K in dB (default: the
            scenario's, 10 dB in the paper preset).
        objective: the reward: ``"served"`` (default, the paper's),
            ``"aoi"`` (minus the Age of Information; an episode sums to minus
            its mean AoI) or ``"energy_efficiency"`` (bits per kJ, problem
            P2).
        aoi_miss_penalty: slots a device whose data never arrives adds to
            its age (default: its window length).
        env_config: further MDP settings: ``{"bcd": {...}, "shaping":
            {"progress_weight": w}, "delivered_bits": ..., "record_trace":
            ...}`` (``EnvConfig`` of the Rust crate ris-uav-env).
        action_space: ``"multi_discrete"`` (default), ``"dict"`` or
            ``"trajectory"``, see below.
        observed_devices: device blocks of the trajectory formulation's
            observation.
        render_mode: ``"rgb_array"`` or ``None``.
        render_size: ``(width, height)`` of the rendered image in pixels.

    Action spaces:
        - ``"multi_discrete"``: ``MultiDiscrete([5, I + 1, ..., I + 1])``: the
          move, then one device per channel (``C`` entries); ``I`` leaves the
          channel unused, and a device repeated in one action is scheduled
          once.
        - ``"dict"``: ``Dict(move=Discrete(5), schedule=MultiDiscrete([I + 1] * C))``,
          the same action with names.
        - ``"trajectory"``: ``Discrete(5)``, the move only; the channels go to
          GreedyDeadline's earliest-deadline rule at the landing position and
          the observation is the trajectory formulation's (``3 + 12 K``
          entries in ``[-3, 4]``), as the learned controller of the Rust PPO
          crate plays it.

    Observation (paper): ``6 I + 3`` entries in ``[-1, 1]``: the UAV position,
    the devices' positions, window starts and deadlines relative to the slot,
    data received and remaining, the slot (docs/env.md).

    Info: ``slot``, ``served_now``, ``bits``, ``wasted_channels``,
    ``blocked_move``, ``phase_objective``, ``energy_j`` (propulsion energy
    of the slot) and ``action_mask`` (devices that can
    send in the next slot, or for ``"trajectory"`` the moves that stay in the
    area); the step that ends an episode adds ``metrics`` (served devices,
    bits, energy, energy efficiency, mean and peak AoI). ``reset`` gives
    ``action_mask``.

    ``reset(seed=s)`` plays the Rust environment's episode of seed ``s``
    exactly; ``reset()`` without a seed draws the next seed from the
    environment's ``np_random``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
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
        render_mode: Optional[str] = None,
        render_size: Tuple[int, int] = (480, 480),
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f'`render_mode` = {render_mode!r}: expected "rgb_array" or None')
        self._core = _NativeEnv(
            **_config.world(preset, _config.with_rician_k(config, rician_k_db), toml_path),
            **_config.settings(env_config, phase, channel, objective, aoi_miss_penalty),
            action_space=action_space,
            observed_devices=_config.check_int(observed_devices, "observed_devices"),
        )
        self._kind = self._core.action_space
        self.observation_space, self.action_space = make_spaces(self._core)
        self.render_mode = render_mode
        self.render_size = (
            _config.check_int(render_size[0], "render_size[0]"),
            _config.check_int(render_size[1], "render_size[1]"),
        )

    # Gymnasium API.

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> Tuple[np.ndarray, dict]:
        """Starts an episode: the Rust environment's episode of ``seed``, or of
        a seed drawn from ``np_random`` when ``seed`` is ``None``. No
        ``options`` are defined."""
        if seed is not None:
            seed = _config.check_seed(seed)
        super().reset(seed=seed)
        if options:
            raise ValueError(f"`options`: RisUavEnv takes none, got {options!r}")
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63))
        return self._core.reset(seed)

    def step(self, action: Any) -> Tuple[np.ndarray, SupportsFloat, bool, bool, dict]:
        """Plays one slot with ``action`` (in ``action_space``)."""
        if self._kind == "trajectory":
            return self._core.step_move(_config.check_int(action, "action"))
        return self._core.step(flat_action(self._kind, action))

    def render(self) -> Optional[np.ndarray]:
        """The area, the devices and the UAV's path as a ``(height, width, 3)``
        ``uint8`` image: served devices blue, awake and unfinished ones
        orange, not yet awake grey rings, expired unserved reddish-purple
        rings, the RIS green, the path vermillion, a bar along the top for
        the slot."""
        if self.render_mode is None:
            gym.logger.warn(
                'render() needs render_mode="rgb_array", e.g. '
                'gymnasium.make("RisUav-v0", render_mode="rgb_array")'
            )
            return None
        return self.rgb_array()

    # Beyond Gymnasium.

    def rgb_array(self, width: Optional[int] = None, height: Optional[int] = None) -> np.ndarray:
        """The rendered image whatever ``render_mode`` is (see ``render``)."""
        w, h = self.render_size
        return self._core.render(
            w if width is None else _config.check_int(width, "width"),
            h if height is None else _config.check_int(height, "height"),
        )

    def action_mask(self) -> np.ndarray:
        """The current action mask (as in ``info["action_mask"]``)."""
        return self._core.action_mask()

    def metrics(self) -> dict:
        """The episode's metrics so far: ``served``, ``served_share``,
        ``bits_received``, ``bits_served``, ``energy_j``, ``distance_m``,
        ``energy_efficiency_bits_per_kj``, ``total_reward``, ``slots``,
        ``devices``."""
        return self._core.metrics()

    def scenario(self) -> dict:
        """The current episode's world: area, RIS, UAV start, and per device
        its position, window start, deadline and data size."""
        return self._core.scenario()

    def state(self) -> dict:
        """The episode state: slot, UAV position, bits received per device and
        the slot each device was served in (``-1``: not yet)."""
        return self._core.state()

    def path(self) -> np.ndarray:
        """The UAV's positions since the episode started, ``(n + 1, 2)`` metres."""
        return self._core.path()

    @property
    def config(self) -> dict:
        """The resolved scenario config (every field)."""
        return json.loads(self._core.config_json())

    @property
    def env_config(self) -> dict:
        """The resolved MDP settings."""
        return json.loads(self._core.env_config_json())

    @property
    def devices(self) -> int:
        """Number of devices ``I``."""
        return self._core.devices

    @property
    def channels(self) -> int:
        """Number of channels ``C``."""
        return self._core.channels

    @property
    def horizon(self) -> int:
        """Slots per episode ``N``."""
        return self._core.horizon

    @property
    def action_space_kind(self) -> str:
        """The action encoding: ``"multi_discrete"``, ``"dict"`` or ``"trajectory"``."""
        return self._kind
