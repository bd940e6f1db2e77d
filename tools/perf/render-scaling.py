#!/usr/bin/env python3
"""Whole-process `rigpose render` (and `inspect`, `pose --rotate`) time and peak memory against
triangle count.

Builds the humanoid fixture cut N ways (tools/node/subdivide.mjs; N² triangles per triangle) for
each --split value (2 gives 9,824 triangles, 22 gives 1,188,704), then times each --job as whole
processes: `rigpose render MODEL --size S -o OUT` (render), `rigpose inspect MODEL` (inspect) and
`rigpose pose MODEL --rotate spine=10,0,0 -o OUT` (pose), the binaries given interleaved run by run, and prints the median wall time the median CPU time
(user + system: what a loaded machine still measures fairly) and the peak RSS (/usr/bin/time -v,
the largest of the runs). Time per triangle should stay flat: costs grow
linearly.

  tools/perf/render-scaling.py [--runs 7] [--size 512x512] [--splits 2,3,6,10,14,22]
                               [--job render|inspect|pose ...] [--bin target/release/rigpose ...]
                               [--model FILE ...]

Needs node and `npm ci --prefix tools/node` for the split files (written to target/perf).
"""

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def split_file(n):
    path = os.path.join(ROOT, "target", "perf", f"split{n}.glb")
    if not os.path.exists(path):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        subprocess.run(
            ["node", "tools/node/subdivide.mjs", "tests/fixtures/models/humanoid_basic.glb", path, "--split", str(n)],
            cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    return path


def triangles(binary, model):
    out = subprocess.run([binary, "inspect", model], capture_output=True, text=True).stdout
    counts = re.findall(r"^mesh .*?(\d+) triangles", out, re.M)
    return sum(int(c) for c in counts) or None


def command(job, binary, model, size, tmp):
    if job == "render":
        return [binary, "render", model, "--size", size, "-q", "-o", os.path.join(tmp, "out.png")]
    if job == "inspect":
        return [binary, "inspect", model]
    out = os.path.join(tmp, "out" + os.path.splitext(model)[1])
    if os.path.exists(out):
        os.remove(out)
    return [binary, "pose", model, "--rotate", "spine=10,0,0", "-q", "-o", out]


def run_once(job, binary, model, size, tmp):
    cmd = ["/usr/bin/time", "-v"] + command(job, binary, model, size, tmp)
    start = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed: {p.stderr}")
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    cpu = sum(float(re.search(rf"{k} time \(seconds\): ([\d.]+)", p.stderr).group(1)) for k in ("User", "System"))
    return wall, cpu, rss


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--splits", default="2,3,6,10,14,22")
    ap.add_argument("--job", action="append", choices=["render", "inspect", "pose"], default=[])
    ap.add_argument("--model", action="append", default=[], help="time these files instead of splits")
    ap.add_argument("--bin", action="append", default=[])
    a = ap.parse_args()
    bins = a.bin or [os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")), "release", "rigpose")]
    models = a.model or [split_file(int(n)) for n in a.splits.split(",")]
    jobs = a.job or ["render"]
    print(f"{'job':<8} {'model':<28} {'triangles':>10} {'MB':>6} {'binary':<44} {'median ms':>9} {'cpu ms':>7} {'ns/tri':>7} {'peak MB':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        for job in jobs:
            for model in models:
                tris = triangles(bins[0], model)
                times = {b: [] for b in bins}
                cpus = {b: [] for b in bins}
                rss = {b: 0 for b in bins}
                for b in bins:
                    run_once(job, b, model, a.size, tmp)  # warm the page cache
                for _ in range(a.runs):
                    for b in bins:
                        wall, cpu, peak = run_once(job, b, model, a.size, tmp)
                        times[b].append(wall)
                        cpus[b].append(cpu)
                        rss[b] = max(rss[b], peak)
                for b in bins:
                    med = statistics.median(times[b]) * 1e3
                    per = med * 1e6 / tris if tris else float("nan")
                    print(f"{job:<8} {os.path.basename(model):<28} {tris or 0:>10} {os.path.getsize(model) / 1e6:>6.1f} "
                          f"{b[-44:]:<44} {med:>9.1f} {statistics.median(cpus[b]) * 1e3:>7.0f} {per:>7.0f} {rss[b] / 1024:>8.1f}")


if __name__ == "__main__":
    main()
