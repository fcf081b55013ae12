# Robot-to-human handover: the rod starts in the robot's closed hand ({obj} = {tf}). Once the robot
# holds it still for 0.3 s, the person reaches for it (0.8 s), grasps (0.2 s), takes the weight and
# pulls with a force rising at 30 N/s up to 40 N until the hand opens, then withdraws with it.
name: receiver_default
seed: 4
duration: 20.0
human:
  role: receiver
  start_time: 0.5
  start_position: [0.95, 0.05, 0.15]
  reach_duration: 0.8
  grasp_time: 0.2
  pull_rate: 30.0
  pull_max: 40.0
