# vio_run defaults (every key optional; unknown keys are errors). vio_run --config FILE loads
# this format; command-line flags override it.
seed: 1
first_frame: 0                # frames first_frame, first_frame + stride, ... (at most max_frames)
stride: 1
max_frames: 0                 # 0 = all frames
skip_bad_frames: false        # true: leave out frames whose image files are missing, corrupt or of the wrong type/size (warning each)
unregistered_depth: register  # register | as_is (only used when the dataset's depth is not registered to colour)
depth_fx: 585                 # depth camera (Kinect v1 / 7-Scenes)
depth_fy: 585
depth_cx: 320
depth_cy: 240
unregistered_color_fx: 525    # colour intrinsics used with "register" (0 = the dataset's)
unregistered_color_fy: 525
unregistered_color_cx: 320
unregistered_color_cy: 240
pose_frame: color             # color | depth | auto
depth_noise_source: auto      # auto (noise_free_* model on datasets declaring noise-free depth) | config
noise_free_sigma0_m: 0.0003
noise_free_k_per_m: 0.0002
imu: auto                     # auto (visual-inertial when the dataset has IMU) | on | off; docs/tools/vio_run.md
loop_closure: on              # on | off: keyframe loop detection + pose graph after the run (trajectory.txt loop-closed)
vocabulary: ""                # empty: configs/vio/vocabulary.bin (vio_run --train_vocabulary makes one)
tracker:
  detector: fast              # fast | shi_tomasi | orb
  max_features: 300
  min_distance_px: 15
  fast_threshold: 20
  fast_min_threshold: 7
  fast_surplus_factor: 4.0    # > 4 x max_features corners found: next frame starts 5 higher (textured scenes)
  fast_max_threshold: 50
  detect_below_fraction: 0.9  # detect only in frames with fewer than 0.9 x max_features alive (1: every loss)
  klt_window_px: 21
  klt_pyramid_levels: 3
  klt_max_iterations: 30
  klt_predict_flow: true      # initial KLT guess from each feature's previous displacement
  klt_predicted_levels: 1     # levels of the first pass from predicted positions (-1: one full-pyramid pass)
  fb_max_error_px: 0.5
  fb_pyramid_levels: 0        # backward check from the previous position, base level only
  rotation_prior: false       # off: no gain measured yet (docs/tools/vio_run.md); whole-image rotation from small blurry images: KLT guesses, lost-frame rotation
  rotation_prior_width_px: 80 # columns of the small image the rotation is aligned on
depth:
  window_radius_px: 1
  min_depth_m: 0.2
  max_depth_m: 6.0
  edge_abs_m: 0.02
  edge_rel: 0.03
depth_noise:                  # sigma(z) = sigma0 + k (z - z0)^2
  sigma0_m: 0.0012
  k_per_m: 0.0019
  z0_m: 0.4
pose:
  reprojection_sigma_px: 1.0
  inlier_threshold_px: 3.0
  min_inliers: 12
  ransac_max_iterations: 200
window:
  window_size: 15
  max_iterations: 15
  huber_sigmas: 2.0
  marginalize: true
keyframe:
  min_parallax_px: 10.0
  min_tracked_landmarks: 50
  max_interval_frames: 10
  min_parallax_interval_frames: 1  # parallax rule only N+ frames after the last keyframe (1: VINS as is; 2: faster, less accurate)
  compensate_rotation: false  # parallax after removing the tracked rotation (fewer keyframes, faster, less accurate here)
keyframe_fallback:            # PnP failed: match ORB against the last keyframes (loop closure's verification) before re-initializing
  enabled: true
  keyframes: 2                # last keyframes tried, newest first
  min_inliers: 20             # PnP RANSAC inliers to accept the pose (tracking needs 12, a loop 30)
  match_ratio: 0.9            # descriptor ratio test (loop closure: 0.8; the candidate here is a known recent keyframe)
loop:                         # loop detection (DBoW2-style; picked on synthetic sequences, docs/tools/vio_run.md)
  min_keyframe_gap: 30        # candidates at least this many keyframes ...
  min_time_gap_s: 10.0        # ... and seconds older than the query
  min_normalized_score: 0.3   # BoW score / score against the previous keyframe
  min_prior_score: 0.005
  max_candidates: 5
  consistency_queries: 2      # consecutive queries with candidates within consistency_window keyframes
  consistency_window: 4
  match_ratio: 0.8
  max_match_distance: 64
  ransac_reprojection_px: 3.0
  ransac_iterations: 200
  min_inliers: 30             # PnP RANSAC inliers to accept a loop
  min_inlier_ratio: 0.3
  depth_agreement_m: 0.02     # 3D check with the query's depth: within 2 cm + 2 % of depth ...
  depth_agreement_rel: 0.02
  min_depth_agreement: 0.7    # ... at 70 % of the inliers with depth
loop_orb:                     # ORB features of keyframes (loop detection and vocabulary training)
  max_features: 500
  pyramid_levels: 8
  scale_factor: 1.2
  fast_threshold: 20
pose_graph:                   # sigmas per edge (odometry between consecutive keyframes, loops)
  odometry_sigma_m: 0.002
  odometry_sigma_rad: 0.001
  loop_sigma_m: 0.02
  loop_sigma_rad: 0.01
  loop_huber: 1.0
  max_iterations: 50
  segment_sigma_m: 1.0        # the edge into a keyframe that began a tracking segment after a loss (relocalization)
  segment_sigma_rad: 1.0
