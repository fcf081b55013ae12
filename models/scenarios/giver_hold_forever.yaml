# A person who never lets go: the robot must not retract with the rod (time limit 15 s).
name: giver_hold_forever
seed: 3
duration: 15.0
human:
  role: giver
  hold_forever: true
