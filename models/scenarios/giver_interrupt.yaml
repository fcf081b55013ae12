# The person starts an offer, breaks intent (withdraws with the rod) at 1.5 s, and re-offers at a
# different pose (rod tilted, to the robot's right) at 4.5 s — the paper's Fig. 7 (2)–(4).
name: giver_interrupt
seed: 2
duration: 25.0
human:
  role: giver
  start_time: 0.5
  offer_position: [0.55, 0.0, 0.40]
  offer_axis: [0, 0, 1]
  intent_break_time: 1.5
  reoffer_time: 4.5
  reoffer_position: [0.5, -0.15, 0.45]
  reoffer_axis: [0, 0.5, 1]
