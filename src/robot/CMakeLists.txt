# The robot layer (docs/realtime.md): above handover, beside sim. baton_robot never links the
# simulator; the sim driver is the adapter library baton_robot_sim (robot + sim), and the libfranka
# shell baton_robot_franka is built only where find_package(Franka) finds libfranka.
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
baton_add_layer(robot
  SOURCES clock.cpp cycle_statistics.cpp stop_ramp.cpp runner.cpp udp_protocol.cpp udp_driver.cpp
    franka_conversion.cpp
  DEPENDS baton_handover Threads::Threads $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

baton_add_layer(robot_sim
  SOURCES sim_driver.cpp udp_sim_robot.cpp
  DEPENDS baton_robot baton_sim)

# The Franka adapter: a thin shell over franka_conversion.cpp and the runner, built only where
# libfranka is installed (it is not in Debian; CI does not build it).
find_package(Franka QUIET)
if(Franka_FOUND)
  baton_add_layer(robot_franka
    SOURCES franka_driver.cpp
    DEPENDS baton_robot Franka::Franka)
  target_compile_definitions(baton_robot_franka PUBLIC BATON_HAVE_FRANKA=1)
  message(STATUS "baton: libfranka ${Franka_VERSION} found, building the Franka adapter")
else()
  message(STATUS "baton: libfranka not found (find_package(Franka)): the Franka adapter "
    "(baton run --driver franka) is skipped")
endif()
