if(NOT TARGET baton_cli)
  return()
endif()
# CLI smoke tests: every subcommand's help, a demo, a tiny campaign and its merge, each exit
# status of the README ("The command line"), and bad input of every kind the CLI refuses.
# baton_cli_test(<name> <status> <regex> [IN <dir>] COMMAND <args...>): `baton <args>` must exit
# with <status> and print something matching <regex>.
set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(models ${PROJECT_SOURCE_DIR}/models)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
function(baton_cli_test name status regex)
  cmake_parse_arguments(ARG "" "IN" "COMMAND" ${ARGN})
  set(in)
  if(ARG_IN)
    set(in --in ${ARG_IN})
  endif()
  add_test(NAME cli.${name} COMMAND ${expect} ${status} ${regex} ${in} -- $<TARGET_FILE:baton_cli>
    ${ARG_COMMAND})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 300)
endfunction()

# Help of every subcommand.
foreach(cmd demo simulate run campaign "campaign merge" model "bench qp" "bench control"
    "bench qp-generate")
  string(REPLACE " " "_" id "${cmd}")
  separate_arguments(args UNIX_COMMAND "${cmd} --help")
  baton_cli_test(help.${id} 0 "Usage:.*${cmd}" COMMAND ${args})
endforeach()
baton_cli_test(version 0 "^baton [0-9]" COMMAND --version)

# Runs: the demo (exit 0, its outputs), a failing trial (exit 2), a tiny campaign and a merge.
baton_cli_test(demo 0 "wrote .*fig8.gp|wrote .*summary.json" IN ${work}/demo
  COMMAND demo --out out --no-figures)
baton_cli_test(simulate_fails_with_2 2 "FAILURE" IN ${work}/hold
  COMMAND simulate ${models}/scenarios/giver_hold_forever.yaml --out out --no-figures)
# The Fig. 8 figure (gnuplot) of a successful and a failing trial: a valid PNG with its curves,
# and its labels (fig8.sh; skipped without gnuplot, ffmpeg or python3).
add_test(NAME cli.fig8 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fig8.sh $<TARGET_FILE:baton_cli>
  ${work}/fig8 ${models})
set_tests_properties(cli.fig8 PROPERTIES LABELS cli TIMEOUT 300 SKIP_RETURN_CODE 77)
# Input names reach gnuplot as text, never as commands (figure_inputs.sh; skipped without gnuplot).
add_test(NAME cli.figure_inputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/figure_inputs.sh
  $<TARGET_FILE:baton_cli> ${work}/figure_inputs)
set_tests_properties(cli.figure_inputs PROPERTIES LABELS cli TIMEOUT 300 SKIP_RETURN_CODE 77)
# baton run (docs/realtime.md): the sim driver paced by the wall clock for 0.5 s (a time limit:
# the trial is not complete, exit 2; the overrun watchdog at 1 s, as this shared machine stalls
# for 100 ms at times), the udp driver without a robot, franka where not built.
baton_cli_test(run_sim_duration 2 "stop +duration" IN ${work}/run
  COMMAND run --driver sim --scenario ${models}/scenarios/giver_default.yaml --duration 0.5
  --no-realtime --overrun-limit 1 --out out)
baton_cli_test(run_udp_without_robot 1 "no state datagram from the robot"
  COMMAND run --driver udp --listen 0 --tracker-port 0 --out ${work}/run_udp)
if(NOT TARGET baton_robot_franka)
  baton_cli_test(run_franka_not_built 1 "no Franka adapter"
    COMMAND run --driver franka --out ${work}/run_franka)
endif()
baton_cli_test(run_sim_needs_a_scenario 1 "--scenario FILE is required" COMMAND run --driver sim)
baton_cli_test(campaign_shard_1 0 "wrote .*shard1/summary.json"
  COMMAND campaign --protocol paper28 --n 2 --shard 1/2 --out ${work}/shard1 --no-figures)
baton_cli_test(campaign_shard_2 0 "wrote .*shard2/summary.json"
  COMMAND campaign --protocol paper28 --n 2 --shard 2/2 --out ${work}/shard2 --no-figures)
set_tests_properties(cli.campaign_shard_1 cli.campaign_shard_2 PROPERTIES FIXTURES_SETUP shards)
baton_cli_test(campaign_merge 0 "2 trials from 2 folder"
  COMMAND campaign merge ${work}/shard1 ${work}/shard2 --out ${work}/merged --no-figures)
set_tests_properties(cli.campaign_merge PROPERTIES FIXTURES_REQUIRED shards)
# The robot_to_human policy (README, "The command line"): `campaign` runs human-to-robot unless
# the parameter file sets robot_to_human itself (or --bidirectional); a file without the key
# keeps the campaign's default.
baton_cli_test(campaign_human_to_robot_by_default 0 "human-to-robot"
  COMMAND campaign --protocol paper28 --n 1 --out ${work}/r2h_default --no-figures)
baton_cli_test(campaign_keeps_a_files_robot_to_human 0 "minimum_jerk, bidirectional, parameters"
  COMMAND campaign --protocol paper28 --n 1 --params ${CMAKE_CURRENT_SOURCE_DIR}/params/robot_to_human.yaml
  --out ${work}/r2h_file --no-figures)
# A bidirectional trial is two handovers: its default time limit is twice the protocol's (with
# 15 s, the first two paper28 offers ended `timeout: still retracting (empty)`).
baton_cli_test(campaign_bidirectional_has_time_for_both 0 "successes +2 \\(100.0 %"
  COMMAND campaign --protocol paper28 --n 2 --bidirectional --out ${work}/bidirectional --no-figures)
baton_cli_test(campaign_file_without_robot_to_human 0 "minimum_jerk, human-to-robot, parameters"
  COMMAND campaign --protocol paper28 --n 1 --params ${models}/parameters/rest_palm_forward.yaml
  --out ${work}/r2h_other --no-figures)
# examples/slurm: the job array's scripts run as Slurm runs its tasks; merged = the whole campaign.
add_test(NAME cli.slurm_array
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_local.sh $<TARGET_FILE:baton_cli> ${work}/slurm)
set_tests_properties(cli.slurm_array PROPERTIES LABELS cli TIMEOUT 300)
baton_cli_test(model 0 "panda_joint7 .*rev. \\[rad\\]" COMMAND model)
baton_cli_test(model_description 0 "description: flange 'panda_link8', hand 'panda_hand', tool 'panda_grasp_centre'"
  COMMAND model --urdf ${models}/panda/panda.urdf)
baton_cli_test(model_description_of_another_robot 1
  "panda_description.yaml: key 'flange': 'panda_link8' is not a link of robot 'ur5e'"
  COMMAND model --urdf ${models}/ur5e/ur5e.urdf --description ${models}/panda/panda_description.yaml)
baton_cli_test(model_json 0 "\"jacobian\"" COMMAND model --json)
baton_cli_test(bench_qp 0 "reach_seq .* 0$" COMMAND bench qp ${models}/qp/reach_seq.txt.gz
  --repeats 1)
baton_cli_test(bench_control 0 "max: the longest single cycle" COMMAND bench control --cycles 2000)
baton_cli_test(bench_control_json 0 "\"avoidance_rows\": [1-9][0-9]*," COMMAND bench control --cycles 2000 --json)

# Bad input: exit status 1, the option or key named, the range printed.
baton_cli_test(unknown_command 1 "unknown command 'frobnicate'. the commands are: demo, simulate"
  COMMAND frobnicate)
baton_cli_test(no_command 1 "a command is required: demo, simulate" COMMAND)
baton_cli_test(unknown_bench 1 "baton bench: unknown command 'frob'. the commands are: qp, control"
  COMMAND bench frob)
baton_cli_test(n_zero 1 "--n must be an integer between 1 and 10000000, got '0'"
  COMMAND campaign --protocol random --n 0)
baton_cli_test(n_huge 1 "--n must be an integer between 1 and [0-9]+, got '10+\\.\\.\\.'$"
  COMMAND campaign --protocol random --n 10000000000000000000000000000000000000000000000000000)
baton_cli_test(seed_negative 1 "--seed must be an integer ≥ 0, got '-1'"
  COMMAND campaign --protocol random --seed -1)
baton_cli_test(simulate_seed_negative 1 "--seed must be an integer ≥ 0"
  COMMAND simulate ${models}/scenarios/giver_default.yaml --seed -1)
baton_cli_test(duration_nan 1 "--duration must be a number > 0 and ≤ 3600 \\[s\\], got 'nan'"
  COMMAND campaign --protocol random --duration nan)
baton_cli_test(jobs_zero 1 "--jobs must be an integer between 1 and 1024"
  COMMAND campaign --protocol paper28 --jobs 0)
baton_cli_test(repeats_zero 1 "--repeats must be an integer between 1"
  COMMAND bench qp ${models}/qp/reach.txt.gz --repeats 0)
baton_cli_test(replay_transform_needs_replay 1 "--replay-transform requires --replay"
  COMMAND campaign --protocol paper28 --replay-transform 1 2 3)
baton_cli_test(limits_needs_urdf 1 "--limits requires --urdf"
  COMMAND model --limits ${models}/panda/panda_limits.yaml)
baton_cli_test(model_finds_panda_limits 0 "robot 'panda': 7 actuated joints"
  COMMAND model --urdf ${models}/panda/panda.urdf)
# Its default q is the description's ready configuration (joint 4 at -3π/4), for any robot.
baton_cli_test(model_ready_from_description 0 "panda_joint4 rev. \\[rad\\] .* -2\\.3562"
  COMMAND model --urdf ${models}/panda/panda.urdf)
baton_cli_test(no_protocol 1 "--protocol NAME\\|FILE is required" COMMAND campaign)
baton_cli_test(missing_scenario 1 "File does not exist" COMMAND simulate /nonexistent.yaml)
baton_cli_test(receiver_alone 1 "must be a giver.*demo_fig7.yaml"
  COMMAND simulate ${models}/scenarios/receiver_default.yaml --out ${work}/receiver)
baton_cli_test(bad_qp_file 1 "expected the header 'QPANCHORS 1'"
  COMMAND bench qp ${models}/panda/panda_limits.yaml)
# An unusable --out is reported before any trial runs.
baton_cli_test(out_unusable 1 "cannot create the output folder"
  COMMAND campaign --protocol paper28 --out ${models}/panda/panda.urdf/out)
# Duplicate keys and a wrong type in a scenario file name the key.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/duplicate.yaml "name: a\nseed: 1\nseed: 2\n")
baton_cli_test(duplicate_key 1 "duplicate.yaml:3: key 'seed': appears twice"
  COMMAND simulate ${CMAKE_CURRENT_BINARY_DIR}/duplicate.yaml --out ${work}/duplicate)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/wrong_type.yaml "name: [1, 2]\n")
baton_cli_test(wrong_type 1 "key 'name'" COMMAND simulate ${CMAKE_CURRENT_BINARY_DIR}/wrong_type.yaml
  --out ${work}/wrong_type)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/q0_outside.yaml
  "name: q\nq0: [0, -0.785, 0, 0.5, 0, 1.571, 0.785]\n")
baton_cli_test(q0_outside_limits 1 "key 'q0': panda_joint4 = 0.5.* outside its limits"
  COMMAND simulate ${CMAKE_CURRENT_BINARY_DIR}/q0_outside.yaml --out ${work}/q0)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/offer_far.yaml
  "name: far\nhuman: {offer_position: [1e300, 0, 0.4]}\n")
baton_cli_test(offer_position_huge 1 "key 'human.offer_position': norm 1e\\+300 m is out of range"
  COMMAND simulate ${CMAKE_CURRENT_BINARY_DIR}/offer_far.yaml --out ${work}/far)
# A chain deeper than the model's limit (1000 links from the base) is refused, not a stack overflow.
set(deep_urdf "<robot name='deep'><link name='l0'/>")
set(deep_limits "joints:\n")
foreach(i RANGE 1 1001)
  math(EXPR parent "${i} - 1")
  string(APPEND deep_urdf "<link name='l${i}'/><joint name='j${i}' type='revolute'>"
    "<parent link='l${parent}'/><child link='l${i}'/><origin xyz='0 0 0.001'/><axis xyz='0 0 1'/>"
    "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint>")
  string(APPEND deep_limits "  j${i}: {acceleration: 10, jerk: 100}\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/deep.urdf "${deep_urdf}</robot>\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/deep_limits.yaml "${deep_limits}")
baton_cli_test(model_too_deep 1 "link 'l1001' is more than 1000 links from the base"
  COMMAND model --urdf ${CMAKE_CURRENT_BINARY_DIR}/deep.urdf)

# The QP instance generator writes files that `bench qp` solves to their references.
baton_cli_test(qp_generate 0 "reach_seq.txt.gz: 5 instances" COMMAND bench qp-generate --count 5
  --sequence-count 5 --out ${work}/qp)
baton_cli_test(qp_generated_solve 0 "mixed_seq" COMMAND bench qp ${work}/qp/reach.txt.gz
  ${work}/qp/mixed_seq.txt.gz ${work}/qp/rand_n25_m20.txt.gz)
set_tests_properties(cli.qp_generate PROPERTIES FIXTURES_SETUP qp_generated)
set_tests_properties(cli.qp_generated_solve PROPERTIES FIXTURES_REQUIRED qp_generated)
# The benchmark workloads on a renamed copy of the Panda (renamed_robot.sh): the same instances,
# no failed cycle.
add_test(NAME cli.renamed_robot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/renamed_robot.sh
  $<TARGET_FILE:baton_cli> ${work}/renamed_robot ${models})
set_tests_properties(cli.renamed_robot PROPERTIES LABELS cli TIMEOUT 300)
