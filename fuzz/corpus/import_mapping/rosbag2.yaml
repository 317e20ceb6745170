format: "wmrid-import-mapping 1"
robot: skid4
robot_description: datasets/robots/skid4.yaml
period_s: 0.1
wheel_radius: 0.1
wheel_separation: 0.5
left_wheel_names: [front_left_wheel, rear_left_wheel]
right_wheel_names: [front_right_wheel, rear_right_wheel]
rosbag2:
  topics:
    - topic: /joint_states
      type: sensor_msgs/msg/JointState
      channels:
        - { field: velocity, quantity: wheel_speed, unit: rad/s }
        - { field: effort, quantity: current, unit: A, scale: 2 }
    - topic: /cmd_vel
      stamp: receive
      channels:
        - { field: linear.x, quantity: cmd_forward_speed, unit: m/s }
        - { field: angular.z, quantity: cmd_yaw_rate, unit: rad/s }
    - topic: /imu/data
      channels:
        - { field: angular_velocity.z, quantity: imu_yaw_rate, unit: rad/s }
        - { field: linear_acceleration.x, quantity: imu_accel_forward, unit: m/s2 }
    - topic: /odom
      optional: true
      channels:
        - { field: twist.twist.linear.x, quantity: odom_forward_speed, unit: m/s }
