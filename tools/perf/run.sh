#!/usr/bin/env bash
# Times the issue-13 performance targets in release builds and prints medians:
#   - `rigpose check` of a 100-case manifest, 4 frames of a clip per case at 256x256, with
#     --report (all passing, then all failing after the model's clip is changed);
#   - `rigpose diff-rig` of two 60-joint, 50 032-vertex rigs under 20 random poses.
# Usage: tools/perf/run.sh [RUNS]   (default 7 runs each; needs target/release/rigpose)
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${1:-7}
rigpose=$PWD/${RIGPOSE:-target/release/rigpose}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

median() { # seconds of each run of "$@", median printed
	local times=()
	for _ in $(seq "$runs"); do
		local t0 t1
		t0=$(date +%s.%N)
		"$@" >/dev/null 2>&1 || true
		t1=$(date +%s.%N)
		times+=("$(echo "$t1 - $t0" | bc)")
	done
	printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "median %.3f s (min %.3f, max %.3f, %d runs)\n", a[int((NR+1)/2)], a[1], a[NR], NR}'
}

cp samples/humanoid.glb "$work/model.glb"
{
	echo '[defaults]'
	echo 'size = [256, 256]'
	views=(front left right back three-quarter)
	for i in $(seq 0 99); do
		clip=$((i % 2))
		start=$(echo "scale=2; ($i % 5) / 20" | bc)
		echo
		echo '[[case]]'
		echo "name = \"case-$i\""
		echo 'model = "model.glb"'
		echo "animation = $clip"
		echo "frames = [$start, 0.3, 0.6, 0.9]"
		echo "view = \"${views[$((i % 5))]}\""
		echo "golden = \"golden/case-$i.png\""
	done
} >"$work/check.toml"
"$rigpose" check "$work/check.toml" --bless --out "$work/out" >/dev/null
echo "check: 100 cases x 4 frames at 256x256 (400 renders), --report, all passing:"
median "$rigpose" check "$work/check.toml" --out "$work/out" --report "$work/report.html"
"$rigpose" check "$work/check.toml" --out "$work/out" --report "$work/report.html" | tail -1 || true
# Every keyframe's rotations scaled: every frame but those at rest differs.
python3 - "$work/model.glb" <<'PY'
import json, struct, sys
p = sys.argv[1]
b = bytearray(open(p, "rb").read())
n = struct.unpack_from("<I", b, 12)[0]
doc = json.loads(b[20:20 + n])
binstart = 20 + n + 8
for anim in doc["animations"]:
    for ch in anim["channels"]:
        if ch["target"]["path"] != "rotation":
            continue
        acc = doc["accessors"][anim["samplers"][ch["sampler"]]["output"]]
        view = doc["bufferViews"][acc["bufferView"]]
        off = binstart + view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        for k in range(acc["count"]):
            x, y, z, w = struct.unpack_from("<4f", b, off + 16 * k)
            struct.pack_into("<4f", b, off + 16 * k, x * 1.5, y * 1.5, z * 1.5, w)
open(p, "wb").write(b)
PY
echo "check: the same, with the clips changed (failing frames write actual + diff PNGs):"
median "$rigpose" check "$work/check.toml" --out "$work/out" --report "$work/report.html"
"$rigpose" check "$work/check.toml" --out "$work/out" --report "$work/report.html" | tail -1 || true
ls -la "$work/report.html" | awk '{print "report size " $5 " bytes"}'

python3 tools/perf/make-rig.py "$work/a.glb" >/dev/null
python3 tools/perf/make-rig.py "$work/b.glb" --weights-changed >/dev/null
echo "diff-rig: 60 joints, 50 032 vertices, 20 random poses, A vs B (weights changed):"
median "$rigpose" diff-rig "$work/a.glb" "$work/b.glb" --random 20 --seed 1
echo "diff-rig: the same, A vs A:"
median "$rigpose" diff-rig "$work/a.glb" "$work/a.glb" --random 20 --seed 1
"$rigpose" diff-rig "$work/a.glb" "$work/b.glb" --random 20 --seed 1 | head -12 || true
