#!/bin/bash
# The object-map table with a real detector (issue 19, "with YOLOX-nano detections the same table is
# reported on the COCO classes the scenes contain"): per seed, `dataset synth` (120 frames,
# 320x240), `segment` with the shared YOLOX-nano (every 4th frame; its instance masks from depth),
# map_objects on its output and, for the same frames, on the generator's own instance masks;
# eval_objects scores both on the indoor classes COCO covers. A sequence-level run by hand, not a test.
# Usage: benchmarks/objects/yolox_objects_study.sh OUT SEED...
#   (tools from $SEMSLAM_BIN, default build/bin; models from $SEMSLAM_MODELS_ROOT, default ../shared/models)
set -u
B=${SEMSLAM_BIN:-build/bin}
M=${SEMSLAM_MODELS_ROOT:-../shared/models}
CFG=$(dirname "$0")/../../configs/models/yolox_nano.yaml
CLASSES=chair,sofa,bed,table,tv_monitor,bottle,plant,person
root=$1
shift
mkdir -p "$root"
[ -f "$M/yolox_nano/yolox_nano.onnx" ] || { echo "no YOLOX-nano model under $M"; exit 2; }
for s in "$@"; do
  d=$root/syn$s
  rm -rf "$d" "$root"/seg_"$s" "$root"/{yolox,gt}_"$s" "$root"/e{yolox,gt}_"$s"
  "$B/dataset" synth --out "$d" --frames 120 --width 320 --height 240 --seed "$s" --quiet || exit 1
  "$B/segment" --dataset "$d" --model_config "$CFG" --models_root "$M" --stride 4 --out "$root/seg_$s" --quiet \
    >/dev/null 2>&1 || { echo "segment failed on seed $s"; continue; }
  "$B/map_objects" --dataset "$d" --segmentation "$root/seg_$s" --out "$root/yolox_$s" --quiet >/dev/null 2>&1 ||
    echo "map_objects (YOLOX) failed on seed $s"
  "$B/map_objects" --dataset "$d" --segmentation "$d" --stride 4 --out "$root/gt_$s" --quiet >/dev/null 2>&1 ||
    echo "map_objects (generator masks) failed on seed $s"
  for m in yolox gt; do
    "$B/eval_objects" --est "$root/${m}_$s/objects.json" --dataset "$d" --classes "$CLASSES" \
      --out "$root/e${m}_$s" --quiet >/dev/null 2>&1 || echo "eval_objects ($m) failed on seed $s"
  done
done
python3 - "$root" "$@" <<'PY'
import collections, json, statistics, sys
root, seeds = sys.argv[1], sys.argv[2:]
def metric(path, key):
    rows = json.load(open(path))
    rows = rows.get("rows", rows) if isinstance(rows, dict) else rows
    for r in rows:
        if r.get("metric") == key:
            return float(r["value"])
    return float("nan")
print("| observations | seeds | mAP@0.25 (median) | mAP@0.5 (median) | mAR@0.25 (median) | detections per frame |")
print("|---|---|---|---|---|---|")
for m, name in [("yolox", "YOLOX-nano (segment, every 4th frame)"), ("gt", "generator instance masks (every 4th frame)")]:
    vals = collections.defaultdict(list)
    for s in seeds:
        for k in ["mAP@0.25", "mAP@0.5", "mAR@0.25"]:
            try:
                vals[k].append(metric(f"{root}/e{m}_{s}/objects_metrics.json", k))
            except (OSError, KeyError, ValueError):
                pass
    dets = ""
    if m == "yolox":
        n = f = 0
        for s in seeds:
            try:
                fr = json.load(open(f"{root}/seg_{s}/detections.json"))["frames"]
            except (OSError, KeyError, ValueError):
                continue
            f += len(fr)
            n += sum(len(v["detections"]) for v in fr.values())
        dets = f"{n / max(f, 1):.2f}"
    med = {k: (f"{statistics.median(v):.3f}" if v else "?") for k, v in vals.items()}
    print(f"| {name} | {','.join(seeds)} | {med.get('mAP@0.25','?')} | {med.get('mAP@0.5','?')} | {med.get('mAR@0.25','?')} | {dets} |")
PY
