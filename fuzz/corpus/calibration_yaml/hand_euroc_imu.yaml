%YAML:1.0
sensor_type: imu
comment: imu0
T_BS:
  cols: 4
  rows: 4
  data: [1.0, 0.0, 0.0, 0.0,
         0.0, 1.0, 0.0, 0.0,
         0.0, 0.0, 1.0, 0.0,
         0.0, 0.0, 0.0, 1.0]
rate_hz: 200
gyroscope_noise_density: 1.7e-04     # [ rad / s / sqrt(Hz) ]
gyroscope_random_walk: 1.9e-05       # [ rad / s^2 / sqrt(Hz) ]
accelerometer_noise_density: 2.0e-3  # [ m / s^2 / sqrt(Hz) ]
accelerometer_random_walk: 3.0e-3    # [ m / s^3 / sqrt(Hz) ]
