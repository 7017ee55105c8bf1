"""The channel model (eqs. 1-10 of the paper) for other tools: coefficients
ready for :mod:`ris_uav.phase`."""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence, Tuple

from . import _config
from ._ris_uav import channel_coefficients as _coefficients


def coefficients(
    preset: Optional[str],
    uav: Tuple[float, float],
    devices: Sequence[int],
    *,
    config: Optional[Mapping[str, Any]] = None,
    toml_path: Optional[_config.PathLike] = None,
    seed: int = 0,
) -> dict:
    """The channel of devices ``devices`` of the world generated with
    ``seed`` from the config (``preset``, ``"paper"`` when ``None``, or
    ``toml_path``, with ``config`` laid over it), with the UAV at ``uav``
    (x, y in metres, at the config's altitude), as ``ris-uav channel`` gives
    it:

    - ``direct_gain`` ``(K,)``: the direct amplitude ``h_{U,i}`` (eq. 3, or a
      sampled LoS state, eq. 2, seeded by ``seed``);
    - ``cascaded`` ``(K, M)`` complex: ``a_m = conj(h_RU[m]) h_Ri[m]``;
    - ``snr_scale``: ``P / sigma^2``, so the SNR of device ``k`` is
      ``snr_scale |h_d + sum_m a_m e^{j theta_m}|^2``;
    - ``bits_scale``: ``B tau``, bits per slot per ``log2(1 + SNR)``;
    - ``positions_m``, ``uav_m``, ``ris_m``, ``elements``, ``devices``.

    ``ris_uav.phase.bcd(c["direct_gain"], c["cascaded"], c["snr_scale"],
    bits)`` then optimises the phases for them."""
    idx = [_config.check_int(i, "devices[]") for i in devices]
    if any(i < 0 for i in idx):
        raise ValueError(f"`devices` = {list(devices)!r}: indices must be >= 0")
    x, y = (float(v) for v in uav)
    return _coefficients(
        (x, y), idx, **_config.world(preset, config, toml_path), seed=_config.check_seed(seed)
    )
