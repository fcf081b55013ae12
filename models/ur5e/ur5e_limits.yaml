# Acceleration and jerk limits of the tutorial's 6-DOF arm (models/ur5e/ur5e.urdf). The UR5e's
# datasheet gives no per-joint acceleration or jerk limits: these are conservative values chosen
# for the tutorial, not the vendor's. Units: rad/s^2 and rad/s^3.
robot: ur5e
joints:
  joint1: {acceleration: 8.0, jerk: 4000.0}
  joint2: {acceleration: 8.0, jerk: 4000.0}
  joint3: {acceleration: 8.0, jerk: 4000.0}
  joint4: {acceleration: 10.0, jerk: 5000.0}
  joint5: {acceleration: 10.0, jerk: 5000.0}
  joint6: {acceleration: 10.0, jerk: 5000.0}
