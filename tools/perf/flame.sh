#!/usr/bin/env bash
# A flame graph of a whole process: `perf record` with DWARF call graphs over RUNS runs of the
# command, folded with inferno (`cargo install inferno`), written as an SVG.
# Usage: tools/perf/flame.sh OUT.svg [RUNS] -- COMMAND [ARGS...]
#   tools/perf/flame.sh target/perf/thumb.svg 20 -- target/release/rigpose render samples/humanoid.glb -o /tmp/t.png --size 256x256
# Short processes (a thumbnail's 10 ms) give few samples each: RUNS of them are folded into one
# graph. Frames are sampled at 4999 Hz in user and kernel space (the page faults and the copy a
# big file costs are the kernel's); `perf_event_paranoid` must allow it (run as root, or
# `sysctl kernel.perf_event_paranoid=-1`).
set -euo pipefail
out=$1
shift
runs=1
if [ "${1:-}" != "--" ]; then
	runs=$1
	shift
fi
[ "${1:-}" = "--" ] || { echo "usage: $0 OUT.svg [RUNS] -- COMMAND [ARGS...]" >&2; exit 2; }
shift
for tool in perf inferno-collapse-perf inferno-flamegraph; do
	command -v "$tool" >/dev/null || { echo "$0: $tool not found (perf: Debian's linux-perf; inferno: cargo install inferno)" >&2; exit 2; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for k in $(seq "$runs"); do
	perf record -q -F 4999 -g --call-graph dwarf,32768 -o "$work/$k.data" -- "$@" >/dev/null 2>&1
	perf script -i "$work/$k.data" 2>/dev/null | inferno-collapse-perf >"$work/$k.folded"
done
# inferno-flamegraph sorts its input and sums the counts of identical stacks, so the runs'
# folded stacks are simply concatenated.
cat "$work"/*.folded >"$work/all.folded"
inferno-flamegraph --title "$(basename "$1") ${*:2}" --countname events --minwidth 1 <"$work/all.folded" >"$out"
echo "$out: $(awk '{s += $NF} END {print s}' "$work/all.folded") events (cycles) over $runs run(s)"
