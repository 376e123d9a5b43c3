# The CI study (scripts/ci_study.sh; configs/ci_study/README.md): two generated indoor sequences,
# vio_run with its defaults (visual-inertial: the sequences have an IMU) and with --imu off (visual
# odometry), one seed, gated against the committed baseline; the clean sequence's TSDF mesh
# (fuse_tsdf on its own poses, depth and labels, scored by eval_completeness) and its object map
# (map_objects on its own instance masks, every 4th frame, scored by eval_objects), each gated
# against its committed baseline too (configs/ci_study/README.md).
bin: build/bin
out: out/ci_study
align: se3
sequences:
  synth_s1_clean:
    generate: "--seed 1 --frames 120 --width 320 --height 240"
  synth_s2_noisy:
    generate: "--seed 2 --frames 120 --width 320 --height 240 --depth_noise --color_noise"
methods:
  vio_run:
    tool: vio_run
  vio_run_vo:
    tool: vio_run
    args: "--imu off"
seeds: [1]
baseline: configs/ci_study/baseline/compare_table.json
max_regression: 10
reconstruction:
  sequences: [synth_s1_clean]
  methods:
    fuse_tsdf: "--labels {dataset} --voxel_size_m 0.04 --threads 2 --quiet"
  eval: "--observed_dataset {dataset} --density_per_m2 400 --no_colored --quiet"
  baseline: configs/ci_study/baseline/reconstruction_compare_table.json
objects:
  sequences: [synth_s1_clean]
  methods:
    map_objects: "--stride 4 --quiet"
  baseline: configs/ci_study/baseline/objects_compare_table.json
