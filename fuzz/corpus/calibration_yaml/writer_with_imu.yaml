# semslam calibration (docs/formats.md). Camera axes: x right, y down, z forward.
camera:
  model: pinhole
  width: 640
  height: 480
  fx: 525
  fy: 525
  cx: 319.5
  cy: 239.5
  distortion: [0, 0, 0, 0]
depth_units_per_metre: 5000
imu_from_cam:
  rotation_xyzw: [0, 0, 0.14943813247359924, 0.9887710779360424]
  translation: [0.01, 0.02, 0.03]
imu_noise:
  gyro_noise_density: 0.00016968
  gyro_random_walk: 1.9393e-05
  accel_noise_density: 0.002
  accel_random_walk: 0.003
camera_rate_hz: 30
imu_rate_hz: 200
