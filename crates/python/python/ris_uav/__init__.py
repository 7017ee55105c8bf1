"""ris-uav for Python: RIS-assisted UAV data collection from time-constrained
IoT devices, on a Rust core.

- :class:`RisUavEnv`: the paper's MDP as a ``gymnasium.Env``, registered as
  ``RisUav-v0`` (``gymnasium.make("RisUav-v0", preset="paper")``).
- :class:`VecRisUavEnv`: many environments stepped in one Rust call, a
  Gymnasium ``VectorEnv`` with same-step autoreset.
- :func:`parallel_env`: a fleet of UAVs as a PettingZoo ``ParallelEnv``, one
  agent per UAV (needs ``pettingzoo``: ``pip install ris-uav[pettingzoo]``).
- :mod:`ris_uav.policies`: ``GreedyDeadline``, ``Stationary``, ``RandomWalk``
  and the ``Planner``, acting or playing whole episodes.
- :mod:`ris_uav.phase`, :mod:`ris_uav.channel`, :mod:`ris_uav.energy`: the
  phase solvers, the channel model and the propulsion model on numpy arrays.
"""

from __future__ import annotations

import json
from typing import Any, Mapping, Optional

import gymnasium as _gym

from . import _config, channel, energy, phase, policies
from ._ris_uav import episode_seed, simd_kernel
from ._ris_uav import presets as _presets
from ._ris_uav import resolve_config as _resolve_config
from .env import ACTION_SPACES, MOVES, RisUavEnv
from .vector import VecRisUavEnv

__version__ = "0.1.0"

__all__ = [
    "ACTION_SPACES",
    "MOVES",
    "RisUavEnv",
    "VecRisUavEnv",
    "channel",
    "energy",
    "episode_seed",
    "parallel_env",
    "phase",
    "policies",
    "presets",
    "scenario_config",
    "simd_kernel",
]


def parallel_env(preset: Optional[str] = None, **kwargs: Any) -> Any:
    """A fleet of UAVs as a PettingZoo ``ParallelEnv``
    (:class:`ris_uav.parallel.RisUavParallelEnv`, whose docs list the
    arguments); ``preset`` defaults to ``"multi-uav"``. Imports
    ``pettingzoo`` (``pip install ris-uav[pettingzoo]``)."""
    from .parallel import parallel_env as _parallel_env

    return _parallel_env(preset, **kwargs)


def presets() -> dict:
    """The scenario presets, name to description."""
    return dict(_presets())


def scenario_config(
    preset: Optional[str] = None,
    *,
    config: Optional[Mapping[str, Any]] = None,
    toml_path: Optional[_config.PathLike] = None,
) -> dict:
    """The complete scenario config that ``RisUavEnv`` builds from the same
    arguments (every field, validated)."""
    return json.loads(_resolve_config(**_config.world(preset, config, toml_path)))


if "RisUav-v0" not in _gym.registry:
    _gym.register(id="RisUav-v0", entry_point="ris_uav.env:RisUavEnv")
