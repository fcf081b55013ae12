# The skill's defaults (the paper's values), but resting with the palm towards the person and the
# grasp axis up — the retract configuration — instead of the Panda's ready pose (palm down).
# Used to compare the paper's reaching with baton's from a start where the palm already faces the
# offers (docs/campaign.md): baton campaign --protocol paper28 --params this-file [--linear]
idle:
  rest_configuration: [0, -0.9, 0, -2.8, 0, 3.4, -2.356]
