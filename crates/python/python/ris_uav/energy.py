"""UAV propulsion power (eq. 13 of the paper, or Zeng et al. 2019's model)."""

from __future__ import annotations

from typing import Any, Mapping, Optional, Union

import numpy as np

from . import _config
from ._ris_uav import energy_power as _power


def power(
    speed: Any,
    preset: Optional[str] = None,
    *,
    config: Optional[Mapping[str, Any]] = None,
    toml_path: Optional[_config.PathLike] = None,
) -> Union[float, np.ndarray]:
    """Propulsion power in watts at horizontal speed ``speed`` (m/s, a number
    or an array) with the propulsion model of the config (``preset``,
    ``"paper"`` when ``None``: Zeng's rotary wing, 168.49 W in hover; set
    ``config={"uav": {"propulsion": {"model": "paper_eq13", ...}}}`` for the
    paper's eq. 13). A negative, non-finite or too large speed raises
    ``ValueError``."""
    v = np.asarray(speed, dtype=np.float64)
    out = _power(np.ascontiguousarray(v.reshape(-1)), **_config.world(preset, config, toml_path))
    if v.ndim == 0:
        return float(out[0])
    return out.reshape(v.shape)


def hover_power(
    preset: Optional[str] = None,
    *,
    config: Optional[Mapping[str, Any]] = None,
    toml_path: Optional[_config.PathLike] = None,
) -> float:
    """Power in watts when hovering, ``P(0)``."""
    return float(power(0.0, preset, config=config, toml_path=toml_path))
