# A parameter file that sets robot_to_human itself: `baton campaign` keeps it (README, "The
# command line"); tests/cli/CMakeLists.txt.
robot_to_human: true
