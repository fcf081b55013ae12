# The paper's Fig. 7 sequence as one trial (`baton demo`): the person offers the rod, breaks intent
# (withdraws with it) while the robot approaches, and offers it again at another pose (tilted, to
# the robot's right); the robot takes it (passing), retracts, presents it, and the person takes it
# back (robot-to-human passing); the robot retracts empty. The simulated person is a giver here;
# with the skill's robot_to_human on, the trial adds the receiver stage (the default receiver,
# same rod, sensors and seed) when the robot starts presenting (docs/sim.md, "Trials").
name: demo_fig7
seed: 3
duration: 30.0
human:
  role: giver
  start_time: 0.5
  offer_position: [0.55, 0.0, 0.40]
  offer_axis: [0, 0, 1]
  intent_break_time: 1.5           # (2) withdraws with the rod during the approach
  reoffer_time: 4.5                # (3) offers again, once the robot has moved back
  reoffer_position: [0.5, -0.15, 0.45]
  reoffer_axis: [0, 0.5, 1]
tracker:
  dropout_rate: 0.0                # no random dropouts in the demo
