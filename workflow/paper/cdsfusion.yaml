# CDSFusion (../shared/papers/000_*.txt), the numbers as the paper prints them. The paper ran on
# the VINS-RGBD handheld / wheeled recordings (RealSense D435i, OptiTrack ground truth) on its CPU;
# semslam's analogue runs the generator's styles (workflow/config/cdsfusion*.yaml), so each of our
# styles is set beside the paper's nearest recording.
paper: "CDSFusion: Dense Semantic SLAM for Indoor Environment Using CPU Computing"
style_to_dataset:
  handheld: Handheld Normal
  wheeled_slow: Wheeled Slow
  wheeled_normal: Wheeled Normal
  wheeled_fast: Wheeled Fast
  uav: ""
  handheld_dark: ""        # the generator's dark stretch (1 s without light): no paper counterpart
  wheeled_normal_dark: ""
  uav_dark: ""
# Table 4: ATE RMSE (m); Table 2: success rate over 10 runs (FAST-VINS-Mono, the VIO CDSFusion builds on);
# Table 5: VIO front-end ms per frame.
table4_ate_m:
  Handheld Simple: {VINS-Mono: 0.24, VINS-RGBD: 0.07, CDSFusion: 0.068}
  Handheld Normal: {VINS-Mono: 0.20, VINS-RGBD: 0.13, CDSFusion: 0.143}
  Handheld With more Rotation: {VINS-Mono: 0.23, VINS-RGBD: 0.20, CDSFusion: 0.175}
  Wheeled Slow: {VINS-Mono: 0.27, VINS-RGBD: 0.16, CDSFusion: 0.269}
  Wheeled Normal: {VINS-Mono: 0.09, VINS-RGBD: 0.09, CDSFusion: 0.087}
  Wheeled Fast: {VINS-Mono: 0.31, VINS-RGBD: 0.20, CDSFusion: 0.125}
table2_success:
  Handheld Simple: {VINS-Mono: 1.0, ORB-VINS-Mono: 1.0, FAST-VINS-Mono: 1.0}
  Handheld Normal: {VINS-Mono: 1.0, ORB-VINS-Mono: 1.0, FAST-VINS-Mono: 1.0}
  Handheld With more Rotation: {VINS-Mono: 1.0, ORB-VINS-Mono: 1.0, FAST-VINS-Mono: 1.0}
  Wheeled Slow: {VINS-Mono: 0.9, ORB-VINS-Mono: 0.4, FAST-VINS-Mono: 0.9}
  Wheeled Normal: {VINS-Mono: 1.0, ORB-VINS-Mono: 0.9, FAST-VINS-Mono: 1.0}
  Wheeled Fast: {VINS-Mono: 0.9, ORB-VINS-Mono: 0.9, FAST-VINS-Mono: 0.9}
table5_frontend_ms:
  Handheld Simple: {VINS-RGBD: 15.1866, CDSFusion: 6.0474}
  Handheld Normal: {VINS-RGBD: 15.1558, CDSFusion: 5.8981}
  Handheld With more Rotation: {VINS-RGBD: 15.3102, CDSFusion: 5.7829}
  Wheeled Slow: {VINS-RGBD: 16.3647, CDSFusion: 6.5250}
  Wheeled Normal: {VINS-RGBD: 17.6998, CDSFusion: 6.5370}
  Wheeled Fast: {VINS-RGBD: 17.4734, CDSFusion: 7.0485}
# Tables 6-7: seconds per frame on the paper's room / office recordings (CPU).
table6_semantic_map_s: {room: {CDSSLAM: 3.118, GDSSLAM: 0.317, CDSFusion: 0.832}, office: {CDSSLAM: 3.818, GDSSLAM: 0.703, CDSFusion: 1.068}}
table7_segmentation_s: {room: {CDSSLAM: 2.133, GDSSLAM: 0.258, CDSFusion: 0.652}, office: {CDSSLAM: 3.091, GDSSLAM: 0.514, CDSFusion: 0.811}}
success_rule: "ATE RMSE < 0.05 m and every frame posed (completion_poses = 1)"
differences:
  - "data: the project's generator (exact ground truth, simulated RealSense-like depth/colour noise and a biased, noisy IMU) instead of the VINS-RGBD recordings; the styles are set beside the nearest recording, UAV has none"
  - "hardware: this machine's CPU (2 cores shared by every job of the study); the paper used one desktop CPU"
  - "success counts sequences (different scenes and noise), not ten runs of one recording"
