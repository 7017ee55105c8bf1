"""The paper's baselines, GreedyDeadline and the full-information planner,
acting on a ``RisUavEnv`` or playing whole episodes in Rust."""

from __future__ import annotations

from typing import Any, Iterable, List, Mapping, Optional

import numpy as np

from . import _config
from ._ris_uav import Policy as _NativePolicy
from ._ris_uav import served_upper_bound as _upper_bound
from .env import RisUavEnv


def _core(env: Any) -> Any:
    base = getattr(env, "unwrapped", env)
    if not isinstance(base, RisUavEnv):
        raise ValueError(f"`env` must be a ris_uav.RisUavEnv (or a wrapper of one), got {env!r}")
    return base


class Policy:
    """A decision rule of the Rust crate ris-uav-env. It sees the
    environment's full state (positions, windows, data), as the heuristics
    need; see the subclasses."""

    def __init__(self, kind: str, **options: Any) -> None:
        self._native = _NativePolicy(kind, **options)

    @property
    def name(self) -> str:
        """The policy's name in reports."""
        return self._native.name

    def reset(self, seed: int = 0) -> None:
        """Prepares for a new episode; ``seed`` drives any randomness."""
        self._native.reset(_config.check_seed(seed))

    def act(self, env: Any) -> Any:
        """The action for ``env``'s next slot, in ``env.action_space``: a
        ``[move, device per channel..]`` array (``I`` for an unused channel),
        a dict ``{"move", "schedule"}``, or a move for ``"trajectory"`` (whose
        schedule the formulation's rule makes)."""
        base = _core(env)
        flat = self._native.act(base._core)
        kind = base.action_space_kind
        if kind == "trajectory":
            return int(flat[0])
        if kind == "dict":
            return {"move": int(flat[0]), "schedule": flat[1:]}
        return flat

    def run_episode(self, env: Any, seed: int = 0) -> dict:
        """Resets ``env`` with ``seed`` and plays one whole episode of this
        policy on it in Rust; returns the episode's metrics (``served``,
        ``served_share``, ``bits_received``, ``bits_served``, ``energy_j``,
        ``distance_m``, ``energy_efficiency_bits_per_kj``, ``total_reward``,
        ``slots``, ``devices``). ``env`` is left at the episode's end, so
        ``env.rgb_array()`` shows the whole path. In the ``"trajectory"``
        formulation the policy makes the moves and the formulation's rule the
        schedule."""
        base = _core(env)
        return self._native.run_episode(base._core, _config.check_seed(seed))

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class GreedyDeadline(Policy):
    """Earliest deadline first with travel (ours): it flies toward the most
    urgent device that can still finish and schedules, earliest deadline
    first, the senders that can still finish, spare channels by rate."""

    def __init__(self) -> None:
        super().__init__("greedy_deadline")


class Stationary(Policy):
    """The paper's stationary UAV: flies to the area's centre and hovers;
    the channels go to the best rates."""

    def __init__(self) -> None:
        super().__init__("stationary")


class RandomWalk(Policy):
    """The paper's random-walk UAV: a uniformly random move each slot; the
    channels go to the best rates at the new position."""

    def __init__(self) -> None:
        super().__init__("random_walk")


class Planner(Policy):
    """The full-information, receding-horizon beam-search planner (ours):
    ``budget="fast"`` (beam 10, about 0.1 s per paper-preset episode) or
    ``"strong"`` (beam 150, about 0.7 s); ``beam_width``,
    ``replan_every_slots`` and ``dual_iterations`` override the budget's."""

    def __init__(
        self,
        budget: str = "fast",
        *,
        beam_width: Optional[int] = None,
        replan_every_slots: Optional[int] = None,
        dual_iterations: Optional[int] = None,
    ) -> None:
        options = {
            "budget": budget,
            "beam_width": beam_width,
            "replan_every_slots": replan_every_slots,
            "dual_iterations": dual_iterations,
        }
        for key in ("beam_width", "replan_every_slots", "dual_iterations"):
            if options[key] is not None:
                options[key] = _config.check_int(options[key], key)
                if options[key] < 0:
                    raise ValueError(f"`{key}` = {options[key]}: expected an integer >= 0")
        super().__init__("planner", **options)
        self._budget = budget

    def __repr__(self) -> str:
        return f"Planner(budget={self._budget!r})"


def upper_bound(env: Any) -> dict:
    """A number of served devices that no policy exceeds on ``env``'s current
    scenario (the scenario of its last reset; docs/env.md, "The bound's
    argument"): ``served``, the Lagrangian value ``dual`` it rounds down, and
    ``servable_alone``, the devices a UAV devoted to each alone could serve."""
    return _upper_bound(_core(env)._core)


def evaluate(
    policy: Policy,
    seeds: Iterable[int],
    env: Optional[RisUavEnv] = None,
    **env_kwargs: Any,
) -> List[dict]:
    """The metrics of one episode of ``policy`` per seed of ``seeds`` (each
    dict also holds its ``seed``), on ``env`` or on a new
    ``RisUavEnv(**env_kwargs)``."""
    if env is None:
        env = RisUavEnv(**env_kwargs)
    elif env_kwargs:
        raise ValueError("give either `env` or the arguments of a new RisUavEnv, not both")
    rows = []
    for seed in seeds:
        metrics = policy.run_episode(env, seed)
        metrics["seed"] = _config.check_seed(seed)
        rows.append(metrics)
    return rows


def summarise(rows: List[Mapping[str, Any]]) -> dict:
    """Mean and sample standard deviation of every metric of ``rows``."""
    out = {}
    for key in rows[0] if rows else ():
        if key == "seed":
            continue
        values = np.array([r[key] for r in rows], dtype=np.float64)
        out[key] = {
            "mean": float(values.mean()),
            "sd": float(values.std(ddof=1)) if len(values) > 1 else 0.0,
        }
    return out
