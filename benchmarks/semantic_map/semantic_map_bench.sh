#!/bin/bash
# Semantic map seconds per frame (CDSFusion Tables 6-7 analogue, docs/tools/semantic_map.md): on one
# dataset, in the same run, segment alone, fuse_tsdf --labels alone, and semantic_map sequential,
# pipelined and keyframes-only (every frame fused, every K-th segmented), each mode REPEATS times
# alternating, every run in its own process. Prints per mode the median over repeats of wall s per
# frame (run.json), CPU s per frame (user + sys of the process, /usr/bin/time) and the
# sequential / pipelined ratio. A run by hand (tens of seconds per repeat), not a test.
# Usage: benchmarks/semantic_map/semantic_map_bench.sh OUT DATASET FRAMES STRIDE K REPEATS "SEMANTIC_MAP FLAGS"
#   e.g. ... /tmp/smb ../shared/data/7scenes_redkitchen 150 5 5 3 "--segment_threads 1 --threads 1"
# Tools from $SEMSLAM_BIN (default build/bin); model config $MODEL (default the 320x256 ESPNetv2),
# models root $SEMSLAM_MODELS_DIR (default ../shared/models).
set -u
B=${SEMSLAM_BIN:-build/bin}
MODEL=${MODEL:-configs/models/espnetv2_voc_320x256.yaml}
ROOT=${SEMSLAM_MODELS_DIR:-../shared/models}
out=$1 data=$2 frames=$3 stride=$4 k=$5 repeats=$6 flags=${7:-}
mkdir -p "$out"
common="--dataset $data --model_config $MODEL --models_root $ROOT --indoor --quiet"
timed() {  # timed NAME CMD...: runs CMD, CPU seconds into $out/NAME.cpu
  local name=$1
  shift
  rm -rf "${out:?}/$name"
  /usr/bin/time -f "%U %S" -o "$out/$name.cpu" "$@" >"$out/$name.log" 2>&1 || { echo "FAILED: $name"; cat "$out/$name.log"; }
}
n=$((frames / stride))
for r in $(seq 1 "$repeats"); do
  # shellcheck disable=SC2086
  timed "segment_$r" "$B/segment" $common --stride "$stride" --max_frames "$n" --out "$out/segment_$r" --threads 0
  # shellcheck disable=SC2086
  timed "fuse_$r" "$B/fuse_tsdf" --dataset "$data" --labels "$out/segment_$r" --stride "$stride" --max_frames "$n" \
    --quiet --out "$out/fuse_$r"
  for mode in sequential pipelined; do
    extra=""
    [ "$mode" = sequential ] && extra="--sequential"
    # shellcheck disable=SC2086
    timed "${mode}_$r" "$B/semantic_map" $common --stride "$stride" --max_frames "$n" $flags $extra --out "$out/${mode}_$r"
  done
  # shellcheck disable=SC2086
  timed "keyframes_$r" "$B/semantic_map" $common --max_frames "$frames" --label_stride "$k" $flags --out "$out/keyframes_$r"
done
python3 - "$out" "$repeats" "$n" "$frames" "$k" <<'PY'
import json, os, statistics, sys
out, repeats, n, frames, k = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
def load(name):
    with open(os.path.join(out, name, "run.json")) as f:
        run = json.load(f)
    with open(os.path.join(out, name + ".cpu")) as f:
        cpu = sum(float(v) for v in f.read().split()[-2:])
    return run, cpu
rows = {}
for r in range(1, repeats + 1):
    seg, seg_cpu = load(f"segment_{r}")
    fuse, fuse_cpu = load(f"fuse_{r}")
    nf = fuse["results"]["frames_fused"]
    rows.setdefault("segment alone (frame_total mean)", []).append((seg["timings"]["frame_total"]["mean_ms"] / 1000, seg_cpu / n))
    rows.setdefault("fuse_tsdf --labels alone (total / frames)", []).append((fuse["timings"]["total_s"] / nf, fuse_cpu / nf))
    for mode in ("sequential", "pipelined", "keyframes"):
        run, cpu = load(f"{mode}_{r}")
        res = run["results"]
        label = {"sequential": "semantic_map --sequential", "pipelined": "semantic_map (pipelined)",
                 "keyframes": f"semantic_map --label_stride {k}, every frame fused"}[mode]
        rows.setdefault(label, []).append((res["s_per_frame"], cpu / res["frames_fused"]))
        if mode == "keyframes":
            rows.setdefault(f"  same, per keyframe ({res['frames_segmented']} of {res['frames_fused']})", []).append(
                (res["s_per_keyframe"], cpu / res["frames_segmented"]))
        if mode == "pipelined":
            t = run["timings"]
            rows.setdefault("  pipelined: inference median ms / wait median ms", []).append(
                (t["segment"]["inference"]["median_ms"], t["fuse"]["wait"]["median_ms"]))
print(f"{out}: {n} frames (stride) / {frames} frames (keyframes run), {repeats} repeats, medians over repeats")
print(f"{'mode':62s} {'wall s/frame':>12s} {'CPU s/frame':>12s}")
for label, vals in rows.items():
    w = statistics.median(v[0] for v in vals)
    c = statistics.median(v[1] for v in vals)
    print(f"{label:62s} {w:12.4f} {c:12.4f}")
seq = [v[0] for v in rows["semantic_map --sequential"]]
pipe = [v[0] for v in rows["semantic_map (pipelined)"]]
ratios = [a / b for a, b in zip(seq, pipe)]
print(f"sequential / pipelined wall per frame: median ratio {statistics.median(ratios):.3f} (per repeat: "
      + ", ".join(f"{x:.3f}" for x in ratios) + ")")
PY
