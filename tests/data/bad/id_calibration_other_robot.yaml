%YAML:1.0
---
# a calibration file of another robot given to `wmrid identify --calibration`
robot: "pioneer3dx"
drives:
  left:
    torque_constant_Nm_per_A: 0.0198
