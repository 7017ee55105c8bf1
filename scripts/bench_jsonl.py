#!/usr/bin/env python3
"""Throughput of `ris-uav optimise --jsonl` end to end through a pipe.

Writes N random BCD problems (M elements, K devices, 2-bit phases; complex
Gaussian cascaded terms, direct terms of the same power; numbers at full
precision as Python's json writes them, or rounded to DIGITS significant
digits) to a file, streams them through one `ris-uav optimise --jsonl`
process and reports problems per second, the median of REPEATS runs.

    python3 scripts/bench_jsonl.py [--bin target/release/ris-uav] [--n 100000]
        [--m 100] [--k 3] [--digits D] [--repeats 3]
"""
import argparse
import json
import os
import random
import statistics
import subprocess
import tempfile
import time


def problems(n, m, k, seed, digits):
    rng = random.Random(seed)
    r = (lambda x: x) if digits is None else (lambda x: float(f"{x:.{digits}g}"))
    g = lambda s: [r(rng.gauss(0.0, s)), r(rng.gauss(0.0, s))]
    for _ in range(n):
        yield {
            "problem": {
                "direct": [g((m / 2) ** 0.5) for _ in range(k)],
                "cascaded": [g(0.5 ** 0.5) for _ in range(k * m)],
                "snr_scale": [1.0] * k,
            },
            "bits": 2,
            "method": "bcd",
        }


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bin", default="target/release/ris-uav")
    p.add_argument("--n", type=int, default=100_000)
    p.add_argument("--m", type=int, default=100)
    p.add_argument("--k", type=int, default=3)
    p.add_argument("--digits", type=int, default=None)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()
    with tempfile.NamedTemporaryFile("w", suffix=".jsonl", delete=False) as f:
        for q in problems(a.n, a.m, a.k, seed=1, digits=a.digits):
            f.write(json.dumps(q) + "\n")
        path = f.name
    rates = []
    for _ in range(a.repeats):
        with open(path, "rb") as stdin:
            t = time.perf_counter()
            out = subprocess.run([a.bin, "optimise", "--jsonl"], stdin=stdin,
                                 stdout=subprocess.PIPE, check=True).stdout
            dt = time.perf_counter() - t
        assert out.count(b"\n") == a.n
        rates.append(a.n / dt)
    size = os.path.getsize(path) / a.n
    os.unlink(path)
    digits = "full precision" if a.digits is None else f"{a.digits} digits"
    print(f"{a.n} problems (M = {a.m}, K = {a.k}, b = 2, BCD; {digits}, "
          f"{size / 1000:.1f} kB each): "
          f"median {statistics.median(rates):,.0f} problems/s "
          f"(runs: {', '.join(f'{r:,.0f}' for r in rates)})")


if __name__ == "__main__":
    main()
