sensors:
  - {frequency_hz: 30, min_range: 10, max_range: 5, layers: []}
  - {frequency_hz: 50, step_deg: 0, layers: [{elevation_deg: 0, min_azimuth_deg: 10, max_azimuth_deg: -10}]}
sensor_defaults: [1, 2]
