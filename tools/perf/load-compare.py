#!/usr/bin/env python3
"""Whole-process load time of the meshopt-compressed humanoid against the plain one.

Runs `rigpose inspect FILE` alternately on the files (interleaved, so machine noise falls on
all alike) and prints the median wall time of each and the ratio of the second file to the
first. Given --rigpose more than once (say a build of main and one of a branch), every binary
runs on every file in the same interleaved rounds, so the builds are compared fairly too. With
--cold, each file is evicted from the page cache (posix_fadvise DONTNEED) before every run, so
the read comes from disk; eviction needs permission to drop the file's pages (root, or the
file's owner).

Usage: tools/perf/load-compare.py [--runs N] [--cold] [--rigpose PATH]... [FILE ...]
Defaults: 41 runs, target/release/rigpose, the plain and the gltfpack -cc khr humanoid.
"""

import argparse
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_FILES = [
    "tests/fixtures/models/humanoid_basic.glb",
    "tests/fixtures/variants/humanoid_basic.gltfpack-cc-khr.glb",
]


def evict(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
        os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
    finally:
        os.close(fd)


def run_once(rigpose, path, cold):
    if cold:
        evict(path)
    t0 = time.perf_counter()
    done = subprocess.run([rigpose, "inspect", path], stdout=subprocess.DEVNULL)
    t1 = time.perf_counter()
    if done.returncode != 0:
        sys.exit(f"{rigpose} inspect {path} exited with {done.returncode}")
    return t1 - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=41)
    ap.add_argument("--cold", action="store_true", help="evict each file before each run")
    ap.add_argument("--rigpose", action="append", help="binary to run (repeatable)")
    ap.add_argument("files", nargs="*")
    args = ap.parse_args()
    binaries = args.rigpose or [os.path.join(ROOT, "target/release/rigpose")]
    files = [os.path.join(ROOT, f) for f in (args.files or DEFAULT_FILES)]
    cases = [(b, f) for b in binaries for f in files]
    # One untimed run each: the binaries and the files are then in the page cache (unless
    # --cold).
    for b, f in cases:
        run_once(b, f, False)
    times = {c: [] for c in cases}
    for _ in range(args.runs):
        for c in cases:
            times[c].append(run_once(*c, args.cold))
    mode = "cold file" if args.cold else "warm cache"
    print(f"rigpose inspect, {args.runs} interleaved runs each, {mode}:")
    for b in binaries:
        print(f" {b}:")
        medians = []
        for f in files:
            t = sorted(times[(b, f)])
            m = statistics.median(t)
            medians.append(m)
            print(
                f"  {os.path.relpath(f, ROOT)}: median {m * 1e3:.3f} ms "
                f"(min {t[0] * 1e3:.3f}, max {t[-1] * 1e3:.3f})"
            )
        if len(medians) >= 2:
            print(f"  ratio second/first: {medians[1] / medians[0]:.3f}")


if __name__ == "__main__":
    main()
