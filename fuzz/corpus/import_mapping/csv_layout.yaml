format: "wmrid-import-mapping 1"
robot: bench_bot
rate_hz: 10
folder_metadata: place
metadata: { operator: test }
csv:
  files:
    - name: "enc_{run}.txt"
      delimiter: ";"
      header_line: 3
      time: { column: stamp_ms, unit: ms }
      channels:
        - { column: encL_deg, quantity: wheel_angle, side: left, unit: deg }
        - { column: encR_deg, quantity: wheel_angle, side: right, unit: deg, sign: -1 }
        - { column: iL_mA, quantity: current, side: left, unit: mA }
        - { column: iR_mA, quantity: current, side: right, unit: mA }
    - name: "imu_{run}.csv"
      optional: true
      time: { sec: sec, nsec: nsec }
      channels:
        - { column: gz, quantity: imu_yaw_rate, unit: deg/s, resample: linear }
