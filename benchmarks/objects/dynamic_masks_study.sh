#!/bin/bash
# The moving-object study of docs/synth.md ("Moving objects"): per seed, a static and a
# --dynamic_objects 2 handheld sequence (300 frames, 320x240), map_objects on the dynamic one (the
# generator's instances as observations), and vio_run --imu off on the static one and on the
# dynamic one without a mask, with the generator's person-class labels and with map_objects'
# dynamic/ masks; eval_ate scores each. A sequence-level run by hand (minutes per seed), not a test.
# Usage: benchmarks/objects/dynamic_masks_study.sh OUT SEED... (tools from $SEMSLAM_BIN, default build/bin)
set -u
B=${SEMSLAM_BIN:-build/bin}
root=$1
shift
mkdir -p "$root"
for s in "$@"; do
  d=$root/syn$s
  rm -rf "$d" "$d.static" "$root"/v*_"$s" "$root/m_$s" "$root"/e*_"$s"
  "$B/dataset" synth --out "$d" --frames 300 --width 320 --height 240 --seed "$s" --dynamic_objects 2 --quiet || exit 1
  "$B/dataset" synth --out "$d.static" --frames 300 --width 320 --height 240 --seed "$s" --quiet || exit 1
  "$B/map_objects" --dataset "$d" --segmentation "$d" --out "$root/m_$s" --quiet >/dev/null 2>&1 || echo "map_objects failed on seed $s"
  for m in static none gtlabels dynmask; do
    data=$d extra=""
    [ "$m" = static ] && data=$d.static
    [ "$m" = gtlabels ] && extra="--labels $d"
    [ "$m" = dynmask ] && extra="--labels $root/m_$s/dynamic"
    # shellcheck disable=SC2086
    "$B/vio_run" --dataset "$data" --out "$root/v${m}_$s" --imu off --quiet $extra >/dev/null 2>&1 || echo "vio_run failed: seed $s, $m"
    "$B/eval_ate" --gt "$data/groundtruth.txt" --est "$root/v${m}_$s/trajectory.txt" --out "$root/e${m}_$s" --quiet >/dev/null 2>&1
  done
  python3 - "$root" "$s" <<'PY'
import json, sys
root, s = sys.argv[1], sys.argv[2]
row = []
for m in ["static", "none", "gtlabels", "dynmask"]:
    try:
        rmse = json.load(open(f"{root}/e{m}_{s}/results.json"))["ate"]["rmse"] * 1000
        lost = json.load(open(f"{root}/v{m}_{s}/run.json"))["results"]["lost_frames"]
        row.append(f"{m} {rmse:.1f} mm (lost {lost})")
    except (OSError, KeyError, ValueError):
        row.append(f"{m} ?")
objects = json.load(open(f"{root}/m_{s}/run.json"))["results"]
print("seed", s, " | ".join(row), "| dynamic objects", objects.get("dynamic_objects"))
PY
done
