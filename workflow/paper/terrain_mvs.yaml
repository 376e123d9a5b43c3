# 004 (../shared/papers/004_*.txt) Tables 1-2 as the paper prints them ("Ours" rows; TX2 GPU,
# flying heights 800/1000/1200 m, relief 100/200/300 m). semslam's generator scales them to
# 40/60/80 m and 9/18/36 m (workflow/config/terrain_mvs*.yaml).
paper: "Onboard Real-Time Dense Reconstruction in Large Terrain Scene Using Embedded UAV Platform (004)"
rows:
  - {name: "height 800 m (ours: 40 m)", within_1pct: 83.741, outliers: 0.706}
  - {name: "height 1000 m (ours: 60 m)", within_1pct: 81.542, outliers: 1.227}
  - {name: "height 1200 m (ours: 80 m)", within_1pct: 85.974, outliers: 1.261}
  - {name: "relief 100 m (ours: 9 m)", within_1pct: 77.273, outliers: 0.612}
  - {name: "relief 200 m (ours: 18 m)", within_1pct: 83.791, outliers: 1.347}
  - {name: "relief 300 m (ours: 36 m)", within_1pct: 78.389, outliers: 1.682}
  - {name: "Table 2 (all)", density: 93.391, s_per_keyframe: 0.229}
differences:
  - "data: the generator's terrain (fBm hills, buildings, trees; exact depth) instead of 004's simulated terrain scenes, heights and relief scaled by 1/20 and 1/11"
  - "hardware: this machine's CPU (2 cores shared by the study's jobs) instead of a Jetson TX2 GPU"
  - "outliers: |e - g| > 10 % of the true depth (004 gives no threshold)"
