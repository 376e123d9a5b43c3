# 002 (../shared/papers/002_*.txt): Table 2 (TUM RGB-D ATE RMSE, 10^-2 m: the paper's semantic
# SLAM, ORB-SLAM2, RGBD-SLAMv2), a selection of its static and dynamic rows, and the map-building
# timing figures (Figs. 16-18 give no numbers in the text: what it says is quoted).
paper: "Semantic SLAM Based on Object Detection and Improved Octomap (002)"
table2_ate_cm:
  - {sequence: Fre1_desk (static), ours_002: 2.0537, ORB-SLAM2: 1.9618, RGBD-SLAMv2: 4.6471}
  - {sequence: Fre1_xyz (static), ours_002: 1.3363, ORB-SLAM2: 1.0843, RGBD-SLAMv2: 1.1953}
  - {sequence: Fre2_desk (static), ours_002: 1.8023, ORB-SLAM2: 1.3807, RGBD-SLAMv2: 6.3590}
  - {sequence: Fre2_desk_with_person (static), ours_002: 2.4953, ORB-SLAM2: 1.3823, RGBD-SLAMv2: 4.1659}
  - {sequence: Fre3_sitting_xyz (static), ours_002: 2.7856, ORB-SLAM2: 1.5187, RGBD-SLAMv2: 1.0985}
  - {sequence: Fre3_walking_half (dynamic), ours_002: 6.3607, ORB-SLAM2: 17.8241, RGBD-SLAMv2: 61.7521}
  - {sequence: Fre3_walking_xy (dynamic), ours_002: 3.3594, ORB-SLAM2: 27.8164, RGBD-SLAMv2: 88.0750}
  - {sequence: Fre3_walking_xyz_val (dynamic), ours_002: 3.8746, ORB-SLAM2: 30.0308, RGBD-SLAMv2: 145.3703}
octomap_figures: "30 consecutive TUM frames at five resolutions, 5 runs: empty-voxel computation about 2x faster than OctoMap (Fig. 17), voxel insertion about 4x faster with 8 threads (Fig. 18); map building 66.5 % faster than RGB-D SLAM (abstract)"
differences:
  - "data: the generator's indoor sequences, static (handheld_*) and with a walking person and a pushed chair (dynamic_handheld_*, dataset synth --dynamic_objects 2: 002's dynamic rows; the moving objects never cover more than half of the view, so the static scene stays in sight, docs/synth.md) and, for the imported rows, TUM ground truth with published estimates from ../shared/data/trajectories (evo's test data)"
  - "methods: vio_run (RGB-D odometry) without a mask (VO), with the person-class mask of the generator's labels (VO+dynamic_mask: it also masks the scene's static people), and with map_objects' dynamic-object masks (VO+object_dynamic_mask: 002's dynamic filtering, from the object map's moving objects), against 002's ORB-SLAM2-based system"
  - "octree timing: bench_octree on this machine (2 cores) against liboctomap 1.9.7's insertPointCloud, same scans, same run; 002 timed its own OctoMap variant on its CPU"
