# The CI study (scripts/ci_study.sh; configs/ci_study/README.md): two generated indoor sequences,
# vio_run with its defaults (visual-inertial: the sequences have an IMU) and with --imu off (visual
# odometry), one seed, gated against the committed baseline.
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
