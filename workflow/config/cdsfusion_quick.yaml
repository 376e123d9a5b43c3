# --quick: 3 sequences per style, 150 frames at 320x240. CDSFusion Tables 1-7 analogue (scripts/reproduce.sh cdsfusion; workflow/paper/cdsfusion.yaml):
# the generator's handheld, wheeled (slow, normal, fast) and UAV styles, 10 generated sequences
# (scene + trajectory + noise seeds) each, 640x480 with the depth and colour noise models and the
# IMU's noise and biases; VO (vio_run --imu off), VIO (--imu on) and VIO + loop closure,
# each named by its flags. Tables 6-7: segment (ESPNetv2,
# 320x256) on every 5th frame, then fuse_tsdf with its labels, on the handheld sequence of seed 1;
# semantic_map (both in one process) on the same frames --sequential and pipelined, and on every
# frame with every 5th segmented (--label_stride 5, the frames segment labels).
bin: build/bin
out: out/reproduce/cdsfusion_quick
align: se3
paper: cdsfusion
sequence_matrix:
  - name: "{trajectory}_s{seed}"
    axes:
      trajectory: [handheld, wheeled_slow, wheeled_normal, wheeled_fast, uav]
      seed: [1, 2, 3]
    generate: "--frames 150 --width 320 --height 240 --depth_noise --color_noise"
  # Vision-failure segment (issue 16 item 7): the lights out for 1 s (docs/synth.md "A dark stretch").
  - name: "{trajectory}_dark_s{seed}"
    axes:
      trajectory: [handheld, uav]
      seed: [1, 2, 3]
    generate: "--frames 150 --width 320 --height 240 --depth_noise --color_noise --dark_start_s 2 --dark_duration_s 1"
methods:
  VO:
    tool: vio_run
    args: "--imu off --loop_closure off"
  VIO:
    tool: vio_run
    args: "--imu on --loop_closure off"
  VIO+loop:
    tool: vio_run
    args: "--imu on --loop_closure on"
seeds: [1]
semantic_map:
  sequences: [handheld_s1]
  segment: "--indoor --stride 5"
  fuse: "--stride 5"
  map: "--indoor --stride 5"
  keyframes: "--indoor --label_stride 5"
