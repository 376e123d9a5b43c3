#!/usr/bin/env bash
# One command: install what is missing, build, then run the main job end to end on the built-in
# default input (the project's own synthetic indoor scene, generated on the fly):
#   synthetic RGB-D+IMU sequence -> RGB-D odometry -> trajectory evaluation -> semantic TSDF fusion
#   (with the estimated poses) -> semantic mesh -> reconstruction evaluation against the scene mesh.
# Output: out/demo/ with a short report (out/demo/report.md).
# Environment: SEMSLAM_DEMO_FRAMES (default 300), SEMSLAM_DEMO_SEED (default 1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SEMSLAM_BUILD_DIR:-$root/build}"
frames="${SEMSLAM_DEMO_FRAMES:-300}"
seed="${SEMSLAM_DEMO_SEED:-1}"
out="$root/out/demo"
bin="$build/bin"

"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"

rm -rf "$out"
mkdir -p "$out"
step() { echo; echo "=== $* ==="; }

step "1/6 synthetic indoor sequence ($frames frames, seed $seed)"
"$bin/dataset" synth --out "$out/synth" --frames "$frames" --seed "$seed"
"$bin/dataset" info "$out/synth"

step "2/6 RGB-D odometry (vio_run)"
"$bin/vio_run" --dataset "$out/synth" --out "$out/vio"

step "3/6 trajectory evaluation (eval_ate, SE(3) alignment)"
"$bin/eval_ate" --gt "$out/synth/groundtruth.txt" --est "$out/vio/trajectory.txt" --align se3 \
  --max_time_diff_s 0.02 --out "$out/ate"

# vio_run starts at the identity; eval_ate's alignment.txt (gt_from_est) maps the estimate into the
# ground-truth world frame, so the fused mesh can be compared with the scene mesh directly.
step "4/6 semantic TSDF fusion with the estimated poses (in the GT frame) and the sequence's class images (fuse_tsdf)"
"$bin/fuse_tsdf" --dataset "$out/synth" --trajectory "$out/vio/trajectory.txt" \
  --transform "$out/ate/alignment.txt" --labels "$out/synth" \
  --voxel_size_m 0.03 --truncation_m 0.12 --out "$out/fusion"

step "5/6 reconstruction evaluation against the scene mesh (eval_completeness)"
# Scored over the space the frames observed (--observed_dataset), so unseen parts of the room do not
# count as missing; semantic metrics compare the mesh's fused labels with the scene's classes.
"$bin/eval_completeness" --rec "$out/fusion/mesh.ply" --gt "$out/synth/scene_mesh.ply" \
  --observed_dataset "$out/synth" --out "$out/completeness"

step "6/6 report"
/usr/bin/python3 - "$out" <<'PY' || true
import json, sys, pathlib
out = pathlib.Path(sys.argv[1])
lines = ["# semslam demo report", ""]
try:
    ate = json.loads((out / "ate" / "results.json").read_text())
    lines.append(f"- ATE RMSE (SE(3) aligned): {ate['ate']['rmse']*100:.2f} cm over {ate['ate']['pairs']} poses")
except Exception as e:
    lines.append(f"- ATE: unavailable ({e})")
try:
    m = json.loads((out / "completeness" / "metrics.json").read_text())
    lines.append(f"- mesh accuracy mean {m['accuracy']['mean']*100:.2f} cm / median {m['accuracy']['median']*100:.2f} cm, "
                 f"completeness mean {m['completeness']['mean']*100:.2f} cm / median {m['completeness']['median']*100:.2f} cm (observed space)")
    sem = m.get('semantic') or {}
    if 'miou' in sem:
        lines.append(f"- semantic mIoU {sem['miou']:.3f}")
except Exception as e:
    lines.append(f"- reconstruction metrics: unavailable ({e})")
lines.append(f"- semantic mesh: {out / 'fusion' / 'mesh.ply'} (open in MeshLab / CloudCompare)")
(out / "report.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
PY
echo
echo "demo finished: $out/report.md"
