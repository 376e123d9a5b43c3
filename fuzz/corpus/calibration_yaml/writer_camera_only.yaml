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
