"""The RIS-UAV MDP written the obvious way in numpy + Gymnasium, for
comparison with ris_uav.RisUavEnv (the benchmark in bench_env.py).

The same MDP as the Rust environment with the paper preset's channel
choices (expected direct gain, eq. 3; the literal UAV altitude in eqs. 1-2;
Rician LoS RIS links, eqs. 4-7) and BCD phases (Algorithm 2, aligned start,
one element at a time over all Q levels, vectorised over devices and
levels). Scenarios are drawn with numpy's generator, or taken from a
ris_uav environment (``scenario=env.scenario()``) to check that both give
the same slots.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

MOVES = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, -1.0], [0.0, 0.0]])


class NumpyRisUavEnv(gym.Env):
    """Paper preset: 300 m x 300 m, N = 100 slots, I = 50 devices of 50 bits
    with 10-slot windows, M = 100 elements, b = 2, C = 3, UAV at 50 m, 10 m
    per move, start at the centre; MultiDiscrete actions as RisUavEnv's."""

    metadata = {"render_modes": []}

    def __init__(self, devices=50, horizon=100, elements=100, bits=2, channels=3, scenario=None):
        self.I, self.N, self.M, self.C = devices, horizon, elements, channels
        self.X = self.Y = 300.0
        self.L, self.Z = 10, 50.0
        self.z_uav, self.z_dev, self.V = 50.0, 1.0, 10.0
        self.ris = np.array([150.0, 0.0, 1.0])
        self.Q = 2**bits
        self.W = np.exp(2j * np.pi * np.arange(self.Q) / self.Q)
        # Channel parameters (the paper preset).
        self.eta1, self.eta2, self.beta1, self.beta2 = 11.95, 0.136, 3.0, 0.1
        self.rho = 10 ** (-10 / 10)
        self.alpha = 4.0
        k = 10 ** (10 / 10)
        self.los_fraction = k / (1 + k)
        wavelength = 299_792_458.0 / 2.4e9
        self.kd = 2 * np.pi * (wavelength / 2) / wavelength
        self.snr_scale = (10 ** (20 / 10) / 1000) / (10 ** (-110 / 10) / 1000)
        self.fixed = scenario
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(6 * self.I + 3,), dtype=np.float32)
        self.action_space = spaces.MultiDiscrete([5] + [self.I + 1] * self.C)

    # The channel (eqs. 1-7).

    def _ris_channel(self, end):
        d = max(np.linalg.norm(self.ris - end), 1.0)
        cos = (self.ris[0] - end[0]) / d
        amplitude = np.sqrt(self.rho * d ** (-self.alpha) * self.los_fraction)
        return amplitude * np.exp(-1j * np.arange(self.M) * self.kd * cos)

    def _direct_gain(self, uav, device):
        horizontal = np.hypot(uav[0] - device[0], uav[1] - device[1])
        vertical = uav[2]
        distance = max(np.hypot(horizontal, vertical), 1.0)
        elevation = np.degrees(np.arctan2(vertical, horizontal))
        p_los = 1.0 / (1.0 + self.eta1 * np.exp(-self.eta2 * (elevation - self.eta1)))
        los = distance ** (-self.beta1)
        return p_los * los + (1 - p_los) * self.beta2 * los

    # BCD (Algorithm 2).

    def _bcd(self, direct, cascaded, s):
        k = len(direct)
        strongest = np.argmax(s * (np.abs(direct) + np.abs(cascaded).sum(axis=1)) ** 2)
        ref = np.conj(direct[strongest]) if direct[strongest] != 0 else 1.0
        q = np.argmax(np.real((cascaded[strongest] * ref)[:, None] * self.W[None, :]), axis=1)
        sums = direct + cascaded @ self.W[q]
        for _ in range(100):
            changed = False
            for m in range(self.M):
                without = sums - cascaded[:, m] * self.W[q[m]]
                cand = without[:, None] + cascaded[:, m, None] * self.W[None, :]
                score = np.prod(1 + s[:, None] * np.abs(cand) ** 2, axis=0)
                best = int(np.argmax(score))
                if best != q[m] and score[best] > score[q[m]] * (1 + 1e-12):
                    q[m] = best
                    sums = cand[:, best]
                    changed = True
            if not changed:
                break
        return np.log2(1 + s * np.abs(sums) ** 2), k

    # Gymnasium API.

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if self.fixed is not None:
            pos = self.fixed["device_positions_m"]
            self.dev = np.array(pos, dtype=np.float64)
            self.T = np.array(self.fixed["window_start"])
            self.F = np.array(self.fixed["deadline"])
            self.data = np.array(self.fixed["data_bits"], dtype=np.float64)
        else:
            xy = self.np_random.random((self.I, 2)) * [self.X, self.Y]
            self.dev = np.column_stack([xy, np.full(self.I, self.z_dev)])
            self.T = self.np_random.integers(0, self.N - self.L + 1, self.I)
            self.F = self.T + self.L
            self.data = np.full(self.I, self.Z)
        self.h_ri = np.array([self._ris_channel(d) for d in self.dev])
        self.uav = np.array([self.X / 2, self.Y / 2, self.z_uav])
        self.fetched = np.zeros(self.I)
        self.done = np.zeros(self.I, dtype=bool)
        self.n = 0
        return self._obs(), {"action_mask": self._mask()}

    def _mask(self):
        n = self.n + 1
        return (self.T < n) & (n <= self.F) & ~self.done & (self.n < self.N)

    def _obs(self):
        z_max = self.data.max()
        return np.concatenate([
            [self.uav[0] / self.X, self.uav[1] / self.Y],
            self.dev[:, 0] / self.X,
            self.dev[:, 1] / self.Y,
            (self.T - self.n) / self.N,
            (self.F - self.n) / self.N,
            np.minimum(self.fetched, self.data) / z_max,
            np.maximum(self.data - self.fetched, 0) / z_max,
            [self.n / self.N],
        ]).astype(np.float32)

    def step(self, action):
        action = np.asarray(action)
        move = int(action[0])
        schedule = []
        for d in action[1:]:
            d = int(d)
            if d < self.I and d not in schedule:
                schedule.append(d)
        n = self.n + 1
        target = self.uav[:2] + MOVES[move] * self.V
        blocked = not (0 <= target[0] <= self.X and 0 <= target[1] <= self.Y)
        if not blocked:
            self.uav[:2] = target
        senders = [i for i in schedule if self.T[i] < n <= self.F[i] and not self.done[i]]
        served_now, bits = 0, 0.0
        if senders:
            h_ru = self._ris_channel(self.uav)
            direct = np.array([self._direct_gain(self.uav, self.dev[i]) for i in senders], dtype=complex)
            cascaded = np.conj(h_ru)[None, :] * self.h_ri[senders]
            rates, _ = self._bcd(direct, cascaded, np.full(len(senders), self.snr_scale))
            for i, r in zip(senders, rates):
                self.fetched[i] += r
                bits += r
                if self.fetched[i] >= self.data[i]:
                    self.done[i] = True
                    served_now += 1
        self.n = n
        terminated = n >= self.N
        info = {"slot": n, "served_now": served_now, "bits": bits,
                "wasted_channels": len(schedule) - len(senders), "blocked_move": blocked and move != 4,
                "action_mask": self._mask()}
        return self._obs(), float(served_now), terminated, False, info
