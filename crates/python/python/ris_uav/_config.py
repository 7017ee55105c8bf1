"""Arguments shared by every constructor: which world, which MDP settings."""

from __future__ import annotations

import json
import math
import operator
import os
from typing import Any, Mapping, Optional, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as JSON values."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not a config value")


def to_json(value: Optional[Mapping[str, Any]], name: str) -> Optional[str]:
    """A dict as JSON text for the Rust core (``None`` stays ``None``)."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise ValueError(f"`{name}` must be a dict, got {type(value).__name__}")
    try:
        return json.dumps(dict(value), default=_plain, allow_nan=True)
    except TypeError as e:
        raise ValueError(f"`{name}`: {e}") from None


def world(
    preset: Optional[str],
    config: Optional[Mapping[str, Any]],
    toml_path: Optional[PathLike],
) -> dict:
    """The keyword arguments naming a world for the native constructors."""
    if preset is not None and not isinstance(preset, str):
        raise ValueError(f"`preset` must be a preset name, got {preset!r}")
    return {
        "preset": preset,
        "toml_path": None if toml_path is None else os.fspath(toml_path),
        "config": to_json(config, "config"),
    }


CHANNELS = ("paper", "rician")
OBJECTIVES = ("served", "aoi", "energy_efficiency")


def settings(
    env_config: Optional[Mapping[str, Any]],
    phase: Optional[str],
    channel: Optional[str] = None,
    objective: Optional[str] = None,
    aoi_miss_penalty: Optional[int] = None,
) -> dict:
    """The keyword arguments of the MDP's settings for the native constructors.

    ``channel``, ``objective`` and ``aoi_miss_penalty`` override the same
    settings of ``env_config`` (``EnvConfig``'s ``channel``, ``objective`` and
    ``aoi_penalty``)."""
    if phase is not None and not isinstance(phase, str):
        raise ValueError(f"`phase` must be a phase method name, got {phase!r}")
    if env_config is not None and not isinstance(env_config, Mapping):
        raise ValueError(f"`env_config` must be a dict, got {type(env_config).__name__}")
    merged = dict(env_config or {})
    if channel is not None:
        if channel not in CHANNELS:
            raise ValueError(f"`channel` = {channel!r}: expected one of {CHANNELS}")
        merged["channel"] = channel
    if objective is not None:
        name = objective.replace("-", "_") if isinstance(objective, str) else objective
        if name not in OBJECTIVES:
            raise ValueError(f"`objective` = {objective!r}: expected one of {OBJECTIVES}")
        merged["objective"] = name
    if aoi_miss_penalty is not None:
        merged["aoi_penalty"] = {"slots": check_int(aoi_miss_penalty, "aoi_miss_penalty")}
    return {"env_config": to_json(merged, "env_config") or "{}", "phase": phase}


def with_rician_k(config: Optional[Mapping[str, Any]], rician_k_db: Optional[float]) -> Optional[Mapping[str, Any]]:
    """``config`` with the RIS links' Rician factor set, when given."""
    if rician_k_db is None:
        return config
    try:
        k = float(rician_k_db)
    except (TypeError, ValueError):
        raise ValueError(f"`rician_k_db` = {rician_k_db!r}: expected a finite number of dB") from None
    if not math.isfinite(k):
        raise ValueError(f"`rician_k_db` = {rician_k_db!r}: expected a finite number of dB")
    if config is not None and not isinstance(config, Mapping):
        raise ValueError(f"`config` must be a dict, got {type(config).__name__}")
    merged = dict(config or {})
    channel = merged.get("channel", {})
    if not isinstance(channel, Mapping):
        raise ValueError(f"`config[\"channel\"]` must be a dict, got {type(channel).__name__}")
    merged["channel"] = {**dict(channel), "rician_k_db": k}
    return merged


def check_seed(seed: Any, name: str = "seed") -> int:
    """A seed as an integer in ``0..2**64``."""
    try:
        value = operator.index(seed)
    except TypeError:
        value = None
    if isinstance(seed, (bool, np.bool_)) or value is None or not 0 <= value < 2**64:
        raise ValueError(f"`{name}` = {seed!r}: expected an integer in 0..2**64")
    return value


def check_float(value: Any, name: str) -> float:
    """A number argument (numpy numbers included) as a float, else
    ``ValueError``; the Rust core checks its range."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"`{name}` = {value!r}: expected a number")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"`{name}` = {value!r}: expected a number") from None


def check_count(value: Any, name: str) -> int:
    """A count in ``0..2**32`` (the Rust core checks its range further)."""
    n = check_int(value, name)
    if not 0 <= n < 2**32:
        raise ValueError(f"`{name}` = {value!r}: expected a count in 0..2**32")
    return n


def check_int(value: Any, name: str) -> int:
    """An integer argument (numpy integers included), else ``ValueError``."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"`{name}` = {value!r}: expected an integer")
    try:
        return operator.index(value)
    except TypeError:
        raise ValueError(f"`{name}` = {value!r}: expected an integer") from None
