#!/bin/bash
# The keyframe fallback before a re-initialization (issue 16; docs/tools/vio_run.md "Keyframe
# fallback"): vio_run with keyframe_fallback.enabled false (before) and true (after, the default),
# same binary, same run, on
#   hard:    the generator's fast blurred turn, 320x240, every 7th frame (frame-to-frame KLT breaks),
#            held-out seeds 11-13 (seeds 1-2 were used during development);
#   normal:  the generator's handheld sequence with depth and colour noise, 320x240, seeds 1-3;
#   kitchen: 7-Scenes RedKitchen frames 0-299 at full rate and every 15th frame (the stride at
#            which it loses tracking), then once the held-out frames 300-599 (full rate).
# One line per run: name, frames, lost, re-initializations, recovered frames, ATE RMSE (cm),
# rotation RMSE (deg), from run.json and eval_ate.
# Usage: benchmarks/vio/keyframe_fallback_study.sh BIN_DIR WORK_DIR [KITCHEN_DIR] [PARTS]
#   PARTS: any of hard normal kitchen heldout (default: all four)
set -euo pipefail
bin=$1
work=$2
kitchen=${3:-/work/shared/data/7scenes_redkitchen}
parts=${4:-hard normal kitchen heldout}
mkdir -p "$work"
printf 'keyframe_fallback:\n  enabled: false\n' > "$work/off.yaml"
printf 'keyframe_fallback:\n  enabled: true\n' > "$work/on.yaml"

run() {  # run NAME DATASET VIO_RUN_ARGS...
  local name=$1 data=$2
  shift 2
  for mode in off on; do
    local out="$work/$name.$mode"
    rm -rf "$out" "$out.eval"
    nice -n 19 "$bin/vio_run" --dataset "$data" --out "$out" --config "$work/$mode.yaml" --imu off --quiet "$@" \
      > "$out.log" 2>&1 || true
    nice -n 19 "$bin/eval_ate" --gt "$data" --est "$out/trajectory.txt" --out "$out.eval" > "$out.ate" 2>&1 || true
    python3 - "$out" "$name" "$mode" <<'PY'
import json, re, sys
out, name, mode = sys.argv[1:4]
try:
    s = json.load(open(out + '/run.json'))['results']
except Exception as e:
    print(name, mode, 'no run.json', e); sys.exit(0)
m = re.search(r'ate.rmse ([0-9.e+-]+) m.*rotation rmse ([0-9.e+-]+)', open(out + '.ate').read())
ate = '%.2f cm / %.2f deg' % (float(m.group(1)) * 100, float(m.group(2))) if m else 'no ATE'
print('%-28s %-3s frames %4d lost %3d reinit %2d recovered %2d  %s' % (
    name, mode, s['frames'], s['lost_frames'], s['reinitializations'], s.get('recovered_frames', 0), ate))
PY
  done
}

synth() {  # synth OUT ARGS...
  local out=$1
  shift
  [ -f "$out/groundtruth.txt" ] || nice -n 19 "$bin/dataset" synth --out "$out" --no_progress "$@" > /dev/null
}

for part in $parts; do
  case $part in
    hard)
      for s in 11 12 13; do
        synth "$work/fast_s$s" --seed "$s" --width 320 --height 240 --frames 240 --fast_rotation_start_s 3 \
          --fast_rotation_duration_s 3 --fast_rotation_rate_rad_s 2.5 --motion_blur --color_noise --depth_noise
        run "fast_s$s stride 7" "$work/fast_s$s" --stride 7
      done ;;
    normal)
      for s in 1 2 3; do
        synth "$work/normal_s$s" --seed "$s" --width 320 --height 240 --frames 240 --color_noise --depth_noise
        run "normal_s$s" "$work/normal_s$s"
      done ;;
    kitchen)
      run "kitchen 0-299 stride 15" "$kitchen" --max_frames 20 --stride 15
      run "kitchen 0-299" "$kitchen" --max_frames 300 ;;
    heldout)
      run "kitchen 300-599 (held out)" "$kitchen" --first_frame 300 --max_frames 300 ;;
  esac
done
