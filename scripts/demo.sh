#!/usr/bin/env bash
# One command: install what is missing, build, then run the main job end to end on the built-in
# default input (the project's own synthetic indoor scene, generated on the fly):
#   synthetic RGB-D+IMU sequence -> RGB-D odometry -> trajectory evaluation -> semantic segmentation
#   (segment with the shared ESPNetv2 model where present, else the generator's class images, and
#   the report says which) -> semantic TSDF fusion (estimated poses) -> semantic mesh -> semantic
#   occupancy octree -> reconstruction evaluation against the scene mesh -> pictures and a 3D viewer.
# Output: out/demo/ with a short report (out/demo/report.md) and out/demo/viewer/index.html.
# Environment: SEMSLAM_DEMO_FRAMES (default 300), SEMSLAM_DEMO_SEED (default 1), SEMSLAM_MODELS_DIR
# (default ../shared/models).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SEMSLAM_BUILD_DIR:-$root/build}"
frames="${SEMSLAM_DEMO_FRAMES:-300}"
seed="${SEMSLAM_DEMO_SEED:-1}"
out="$root/out/demo"
bin="$build/bin"
models="${SEMSLAM_MODELS_DIR:-$root/../shared/models}"

"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"

rm -rf "$out"
mkdir -p "$out"
step() { echo; echo "=== $* ==="; }

step "1/9 synthetic indoor sequence ($frames frames, seed $seed)"
"$bin/dataset" synth --out "$out/synth" --frames "$frames" --seed "$seed"
"$bin/dataset" info "$out/synth"

step "2/9 RGB-D odometry (vio_run)"
"$bin/vio_run" --dataset "$out/synth" --out "$out/vio"

step "3/9 trajectory evaluation (eval_ate, SE(3) alignment)"
"$bin/eval_ate" --gt "$out/synth/groundtruth.txt" --est "$out/vio/trajectory.txt" --align se3 \
  --max_time_diff_s 0.02 --out "$out/ate"

# The labels fused below: the shared ESPNetv2 model's (mapped to the indoor classes, floor / walls /
# ceiling from depth) when the model is there, else the generator's exact class images.
if [[ -d "$models/espnetv2_voc" ]]; then
  labels_from="segment (ESPNetv2 VOC 320x256, --indoor) from $models"
  step "4/9 semantic segmentation: $labels_from"
  "$bin/segment" --dataset "$out/synth" --model_config "$root/configs/models/espnetv2_voc_320x256.yaml" \
    --models_root "$models" --indoor --out "$out/segment"
  labels="$out/segment"
else
  labels_from="the generator's class images (no segmentation model at $models)"
  step "4/9 semantic labels: $labels_from"
  labels="$out/synth"
fi
echo "$labels_from" >"$out/labels_source.txt"

# vio_run starts at the identity; eval_ate's alignment.txt (gt_from_est) maps the estimate into the
# ground-truth world frame, so the fused mesh can be compared with the scene mesh directly.
step "5/9 semantic TSDF fusion with the estimated poses (in the GT frame) (fuse_tsdf)"
"$bin/fuse_tsdf" --dataset "$out/synth" --trajectory "$out/vio/trajectory.txt" \
  --transform "$out/ate/alignment.txt" --labels "$labels" \
  --voxel_size_m 0.03 --truncation_m 0.12 --out "$out/fusion"

step "6/9 semantic occupancy octree, 5 cm, same poses and labels (fuse_octree)"
"$bin/fuse_octree" --dataset "$out/synth" --trajectory "$out/vio/trajectory.txt" \
  --transform "$out/ate/alignment.txt" --labels "$labels" --resolution_m 0.05 --out "$out/octree"

step "7/9 reconstruction evaluation against the scene mesh (eval_completeness)"
# Scored over the space the frames observed (--observed_dataset), so unseen parts of the room do not
# count as missing; semantic metrics compare the mesh's fused labels with the scene's classes.
"$bin/eval_completeness" --rec "$out/fusion/mesh.ply" --gt "$out/synth/scene_mesh.ply" \
  --observed_dataset "$out/synth" --out "$out/completeness"

step "8/9 pictures and the 3D viewer (render_mesh_png, view_scene)"
mkdir -p "$out/pictures"
"$bin/render_mesh_png" "$out/fusion/mesh.ply" "$out/pictures/semantic_mesh.png" 960 720 35 40 --color_by label \
  --label_set "$out/fusion/labels.csv"
"$bin/render_mesh_png" "$out/fusion/mesh.ply" "$out/pictures/rgb_mesh.png" 960 720 35 40 --color_by vertex
"$bin/render_mesh_png" "$out/octree/occupied.ply" "$out/pictures/octree_occupied.png" 960 720 35 40 --color_by label \
  --label_set "$out/octree/labels.csv"
"$bin/view_scene" --mesh "$out/fusion/mesh.ply" --eval "$out/completeness" \
  --trajectory "$out/ate/aligned.txt" --gt_trajectory "$out/synth/groundtruth.txt" \
  --out "$out/viewer"

step "9/9 report"
/usr/bin/python3 - "$out" <<'PY'
import json, sys, pathlib
out = pathlib.Path(sys.argv[1])
ate = json.loads((out / "ate" / "results.json").read_text())
m = json.loads((out / "completeness" / "metrics.json").read_text())
octree = json.loads((out / "octree" / "run.json").read_text())
lines = ["# semslam demo report", ""]
lines.append(f"- labels: {(out / 'labels_source.txt').read_text().strip()}")
lines.append(f"- ATE RMSE (SE(3) aligned): {ate['ate']['rmse']*100:.2f} cm over {ate['ate']['pairs']} poses")
lines.append(f"- mesh accuracy mean {m['accuracy']['mean']*100:.2f} cm / median {m['accuracy']['median']*100:.2f} cm, "
             f"completeness mean {m['completeness']['mean']*100:.2f} cm / median {m['completeness']['median']*100:.2f} cm (observed space)")
sem = m.get("semantic") or {}
if "miou" in sem:
    lines.append(f"- semantic mIoU of the mesh against the scene's classes: {sem['miou']:.3f}")
res = octree.get("results", {})
lines.append(f"- octree: {res['occupied_voxels']} occupied voxels at 5 cm ({res['labelled_voxels']} labelled) ({out / 'octree' / 'map.ot'}, octovis: map_color.ot)")
lines += ["", "![semantic mesh](pictures/semantic_mesh.png)", "", "![RGB mesh](pictures/rgb_mesh.png)", "",
          "![octree, occupied voxels by class](pictures/octree_occupied.png)", "",
          "3D viewer (opens from file://, no server): [viewer/index.html](viewer/index.html)",
          f"- semantic mesh: {out / 'fusion' / 'mesh.ply'}"]
(out / "report.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
PY
echo
echo "demo finished: $out/report.md"
