%YAML:1.0
sensor_type: camera
T_BS: {cols: 4, rows: 4, data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
rate_hz: 20
resolution: [512, 512]
camera_model: pinhole
intrinsics: [190.9, 190.9, 254.9, 256.8]
distortion_model: equidistant
distortion_coefficients: [0.003, 0.0007, -0.002, 0.0002]
