%YAML:1.0
---
# Bad-input corpus: datasets/borealtc/mapping.yaml with one defect: no channel gives the right current.
# BorealTC (Husky A200) proprioceptive logs -> wmrid run logs. See README.md in this folder.
# wmrid import --mapping datasets/borealtc/mapping.yaml --in ../shared/real/borealtc --out DIR
format: "wmrid-import-mapping 1"
robot: husky_a200
# Recorded in each log's metadata; the description itself ships with the identification work.
robot_description: datasets/borealtc/husky.yaml
# pro_NN.csv is already on a fixed 1/6.5 s grid upstream: the logs keep it.
rate_hz: 6.5
wheel_radius: 0.13
# The track; the skid-steer effective track is about 1.1 m (Reina et al. 2016).
wheel_separation: 0.55
# The run's folder is its terrain.
folder_metadata: terrain
metadata:
  dataset: "BorealTC (LaRocque et al., IROS 2024, arXiv:2403.16877), CC0 1.0"
csv:
  files:
    - name: "pro_{run}.csv"
      header_line: 1
      time: { column: time, unit: s }
      channels:
        # Side speeds in m/s (quantized to 1/127 m/s upstream), turned into wheel rad/s with
        # wheel_radius and integrated to wheel angles.
        - { column: velL, quantity: wheel_speed, side: left, unit: m/s }
        - { column: velR, quantity: wheel_speed, side: right, unit: m/s }
        # Motor currents of each side: unsigned, with a bias of about 0.59 A at rest.
        - { column: curL, quantity: current, side: left, unit: A }
    - name: "imu_{run}.csv"
      # Four runs have none upstream (FLOORING 04 and 06, ICE 01, MIXED 00).
      optional: true
      header_line: 1
      time: { column: time, unit: s }
      # 100 Hz; averaged over each 1/6.5 s period. Axes taken as the robot's (x forward, y left,
      # z up): upstream does not document the IMU frame.
      channels:
        - { column: wz, quantity: imu_yaw_rate, unit: rad/s }
        - { column: wx, quantity: imu_roll_rate, unit: rad/s }
        - { column: wy, quantity: imu_pitch_rate, unit: rad/s }
        - { column: ax, quantity: imu_accel_forward, unit: m/s2 }
        - { column: ay, quantity: imu_accel_lateral, unit: m/s2 }
        - { column: az, quantity: imu_accel_vertical, unit: m/s2 }
