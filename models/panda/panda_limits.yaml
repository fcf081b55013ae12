# Acceleration and jerk limits of the Franka Emika Panda (Franka's "Robot and interface
# specifications", libfranka 0.9.x). URDF has no field for them; baton requires both for every
# actuated joint. Units: rad/s^2 and rad/s^3.
robot: panda
joints:
  panda_joint1: {acceleration: 15.0, jerk: 7500.0}
  panda_joint2: {acceleration: 7.5, jerk: 3750.0}
  panda_joint3: {acceleration: 10.0, jerk: 5000.0}
  panda_joint4: {acceleration: 12.5, jerk: 6250.0}
  panda_joint5: {acceleration: 15.0, jerk: 7500.0}
  panda_joint6: {acceleration: 20.0, jerk: 10000.0}
  panda_joint7: {acceleration: 20.0, jerk: 10000.0}
