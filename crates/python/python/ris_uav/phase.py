"""Discrete RIS phase optimisation on numpy arrays (the Rust crate ris-uav-phase).

For ``K`` devices with direct terms ``direct[k]``, cascaded coefficients
``cascaded[k, m]`` (``K x M``) and SNR scales ``snr_scale[k] = P / sigma^2``,
choose one level ``q_m`` of a ``b``-bit codebook per RIS element to maximise
eq. 16 of the paper::

    f(q) = sum_k log2(1 + s_k |h_d[k] + sum_m a[k, m] exp(j 2 pi q_m / Q)|^2),  Q = 2^b

Every solver returns a :class:`Solution`; the results are the Rust solvers'
bit for bit. Errors (bad shapes, non-finite coefficients, too many
configurations) raise ``ValueError`` with the Rust message.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any, Optional, Tuple

import numpy as np

from . import _config
from ._ris_uav import phase_objective as _objective
from ._ris_uav import phase_solve as _solve


@dataclasses.dataclass(frozen=True)
class Solution:
    """One solve: the phase ``indices`` (one codebook level per element),
    each device's ``rates`` (``log2(1 + SNR)``), the ``objective`` (their
    sum, recomputed from scratch), BCD's ``sweeps``, the candidates scored
    (``evaluations``) and whether the solver finished by its own rule
    (``converged``)."""

    indices: np.ndarray
    rates: np.ndarray
    objective: float
    sweeps: int
    evaluations: int
    converged: bool

    def phases(self, bits: int) -> np.ndarray:
        """The phases in radians, ``2 pi q / 2^bits``."""
        return phases(self.indices, bits)


def phases(indices: Any, bits: int) -> np.ndarray:
    """Codebook levels as phases in radians, ``2 pi q / 2^bits``."""
    return 2.0 * np.pi * np.asarray(indices, dtype=np.float64) / float(2 ** int(bits))


def _problem(direct: Any, cascaded: Any, snr_scale: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    d = np.asarray(direct)
    if d.ndim == 0:
        d = d.reshape(1)
    if d.ndim != 1:
        raise ValueError(f"`direct` must be 1-D (one term per device), got shape {d.shape}")
    d = np.ascontiguousarray(d, dtype=np.complex128)
    a = np.asarray(cascaded)
    if a.ndim == 1 and len(d) == 1:
        a = a.reshape(1, -1)
    if a.ndim != 2:
        raise ValueError(f"`cascaded` must be 2-D (K x M), got shape {a.shape}")
    a = np.ascontiguousarray(a, dtype=np.complex128)
    s = np.asarray(snr_scale, dtype=np.float64)
    try:
        s = np.ascontiguousarray(np.broadcast_to(s, d.shape))
    except ValueError:
        raise ValueError(
            f"`snr_scale` must be a number or one per device ({len(d)}), got shape {s.shape}"
        ) from None
    return d, a, s


def _run(method: str, direct: Any, cascaded: Any, snr_scale: Any, bits: int,
         options: Optional[dict] = None, start: Any = None) -> Solution:
    d, a, s = _problem(direct, cascaded, snr_scale)
    bits = _config.check_int(bits, "bits")
    if bits < 0:
        raise ValueError(f"codebook bits must be in 1..=8, got bits = {bits}")
    if start is not None:
        start = np.asarray(start)
        if start.dtype.kind not in "iu" or start.ndim != 1:
            raise ValueError("`start` must be a 1-D array of codebook levels")
        start = np.ascontiguousarray(start, dtype=np.int64)
    r = _solve(method, d, a, s, bits, json.dumps(options or {}), start)
    return Solution(**r)


def bcd(direct: Any, cascaded: Any, snr_scale: Any, bits: int = 2, *,
        init: str = "align", align_device: Optional[int] = None,
        max_sweeps: int = 100, min_relative_gain: float = 1e-12,
        start: Any = None) -> Solution:
    """Block coordinate descent, Algorithm 2 of the paper: element by element,
    the best level with the others fixed, until a sweep changes nothing.

    ``init``: ``"align"`` (the quantised alignment to the strongest device, or
    to ``align_device``; the default), ``"zeros"``, or ``"given"`` (start from
    ``start``, ``M`` levels). ``max_sweeps`` caps the sweeps (reaching it gives
    ``converged=False``); a level replaces the current one only if it raises
    ``prod_k (1 + s_k |.|^2)`` by more than ``min_relative_gain``."""
    if init == "align":
        target: Any = "strongest" if align_device is None else {
            "device": _config.check_int(align_device, "align_device")}
        init_json: Any = {"align": target}
    elif init in ("zeros", "given"):
        if align_device is not None:
            raise ValueError('`align_device` goes with init="align"')
        init_json = init
    else:
        raise ValueError(f'`init` = {init!r}: expected "align", "zeros" or "given"')
    if (init == "given") != (start is not None):
        raise ValueError('`start` is needed with init="given" and only then')
    options = {"init": init_json, "max_sweeps": _config.check_int(max_sweeps, "max_sweeps"),
               "min_relative_gain": float(min_relative_gain)}
    return _run("bcd", direct, cascaded, snr_scale, bits, options, start)


def exhaustive(direct: Any, cascaded: Any, snr_scale: Any, bits: int = 2, *,
               max_configurations: int = 1 << 24) -> Solution:
    """The global optimum by enumerating all ``Q^M`` configurations (Gray-code
    order); refused beyond ``max_configurations``."""
    limit = _config.check_int(max_configurations, "max_configurations")
    if limit < 0:
        raise ValueError(f"`max_configurations` = {limit}: expected an integer >= 1")
    return _run("exhaustive", direct, cascaded, snr_scale, bits, {"max_configurations": limit})


def exact_single_user(direct: Any, cascaded: Any, snr_scale: Any, bits: int = 2) -> Solution:
    """The exact optimum for one device (``K = 1``) in ``O(M log M + M Q)``."""
    return _run("exact_single_user", direct, cascaded, snr_scale, bits)


def quantised_alignment(direct: Any, cascaded: Any, snr_scale: Any, bits: int = 2, *,
                        device: Optional[int] = None) -> Solution:
    """The continuous optimum for one device (the strongest, or ``device``),
    rounded to the codebook."""
    options = {} if device is None else {"device": _config.check_int(device, "device")}
    if device is not None and options["device"] < 0:
        raise ValueError(f"`device` = {device}: expected a device index >= 0")
    return _run("quantised_alignment", direct, cascaded, snr_scale, bits, options)


def random(direct: Any, cascaded: Any, snr_scale: Any, bits: int = 2, *, seed: int = 0) -> Solution:
    """Uniformly random levels (the paper's "Random Theta"); the same seed
    gives the same phases."""
    return _run("random", direct, cascaded, snr_scale, bits, {"seed": _config.check_seed(seed)})


def objective(direct: Any, cascaded: Any, snr_scale: Any, bits: int, indices: Any) -> float:
    """Eq. 16 at the levels ``indices``."""
    return rates(direct, cascaded, snr_scale, bits, indices, _with_objective=True)[0]


def rates(direct: Any, cascaded: Any, snr_scale: Any, bits: int, indices: Any,
          _with_objective: bool = False) -> Any:
    """Each device's ``log2(1 + SNR)`` at the levels ``indices``."""
    d, a, s = _problem(direct, cascaded, snr_scale)
    q = np.asarray(indices)
    if q.dtype.kind not in "iu" or q.ndim != 1:
        raise ValueError("`indices` must be a 1-D array of codebook levels")
    value, per_device = _objective(d, a, s, _config.check_int(bits, "bits"),
                                   np.ascontiguousarray(q, dtype=np.int64))
    return (value, per_device) if _with_objective else per_device
