# The Panda's robot description (docs/model.md, "Robot description"): what the simulated worlds
# and the handover skill need beyond panda.urdf and panda_limits.yaml. Every link and joint named
# here is checked against the URDF when the model loads.
robot: panda
flange: panda_link8         # the mounting flange (Franka's F)
hand: panda_hand            # carries the palm's capsule, the wrist F/T sensor and the hand's mass
tool: panda_grasp_centre    # {tf}: the grasp centre the skill controls
# The base and the first link stand on the table (link 1's capsule reaches down to the mounting
# plate): neither is checked against it.
on_table: [panda_link0, panda_link1]
# Left out of the self-collision check: the adjacent links (consecutive links that carry
# capsules; panda_link8 has none), and link 1 with link 3, whose capsules lie on the joint-1 and
# joint-3 axes and overlap for |q2| >= 1.29 rad where the real links never touch (MoveIt's Panda
# SRDF lists the pair as never colliding; docs/sim.md, "Self-collision").
never_collide:
  - [panda_link0, panda_link1]
  - [panda_link1, panda_link2]
  - [panda_link2, panda_link3]
  - [panda_link3, panda_link4]
  - [panda_link4, panda_link5]
  - [panda_link5, panda_link6]
  - [panda_link6, panda_link7]
  - [panda_link7, panda_hand]
  - [panda_link1, panda_link3]
# The pairs the skill keeps apart (avoidance rows, docs/handover.md): the wrist folding onto the
# forearm (link 5 - hand), the folded elbow bringing the forearm to the shoulder (link 2 -
# link 5) and the wrist to it (link 2 - link 7, backing off from a push in `workspace-0653` with
# the shaped approach), the pairs a reach brought together in the `workspace` protocol.
avoid_self:
  - [panda_link5, panda_hand]
  - [panda_link2, panda_link5]
  - [panda_link2, panda_link7]
# q = [0, -pi/4, 0, -3 pi/4, 0, pi/2, pi/4] [rad] (docs/panda.md): the flange at
# (0.3069, 0, 0.5903) m, pointing down. Where the simulated robot starts unless a scenario sets q0.
ready_configuration:
  panda_joint1: 0.0
  panda_joint2: -0.7853981633974483
  panda_joint3: 0.0
  panda_joint4: -2.356194490192345
  panda_joint5: 0.0
  panda_joint6: 1.5707963267948966
  panda_joint7: 0.7853981633974483
