# --quick: 3 sequences of 150 frames at 320x240, 10 octree frames. 002 Table 2 and octree-timing analogue (scripts/reproduce.sh semantic_octomap;
# workflow/paper/semantic_octomap.yaml): vio_run with and without its dynamic-class mask on the
# generator's handheld sequences (10), the same with a walking person and a pushed chair
# (--dynamic_objects 2), vio_run with map_objects' dynamic-object masks, imported estimates of RGBDSLAM and ORB-SLAM on TUM ground
# truth (evo's test data), and bench_octree at five resolutions on 30 frames.
bin: build/bin
out: out/reproduce/semantic_octomap_quick
align: se3
paper: semantic_octomap
sequence_matrix:
  - name: "{trajectory}_s{seed}"
    axes:
      trajectory: [handheld]
      seed: [1, 2, 3]
    generate: "--frames 150 --width 320 --height 240 --depth_noise --color_noise"
  - name: "dynamic_{trajectory}_s{seed}"
    axes:
      trajectory: [handheld]
      seed: [1, 2, 3]
    generate: "--frames 150 --width 320 --height 240 --depth_noise --color_noise --dynamic_objects 2"
sequences:
  fr1_xyz: {path: "{shared}/data/trajectories/evo_test_data/freiburg1_xyz-groundtruth.txt", gt_only: true}
  fr2_desk: {path: "{shared}/data/trajectories/evo_test_data/fr2_desk_groundtruth.txt", gt_only: true}
methods:
  VO:
    tool: vio_run
    args: "--imu off"
  VO+dynamic_mask:
    tool: vio_run
    args: "--imu off --labels {dataset}"
  VO+object_dynamic_mask:
    tool: vio_run
    args: "--imu off --labels {object_map}/dynamic"
    object_map: dynamic_objects
  RGBDSLAM:
    tool: import
    trajectories: {fr1_xyz: "{shared}/data/trajectories/evo_test_data/freiburg1_xyz-rgbdslam.txt"}
  ORB-SLAM:
    tool: import
    trajectories: {fr2_desk: "{shared}/data/trajectories/evo_test_data/fr2_desk_ORB.txt"}
seeds: [1]
octree:
  sequences: [handheld_s1]
  frames: 10
  stride: 1
  max_range_m: 4.0
  resolutions: [0.02, 0.04, 0.06, 0.08, 0.10]
  picture_resolution_m: 0.05
objects:
  methods:
    dynamic_objects: ""
