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
# libfranka is installed (it is not in Debian; CI does not build it). BATON_FRANKA: AUTO builds it
# when find_package(Franka) finds libfranka, ON requires it, OFF skips it. libfranka outside the
# default prefixes: -DFranka_DIR=<libfranka's build or lib/cmake/Franka directory> or
# -DCMAKE_PREFIX_PATH=<its install prefix>.
set(BATON_FRANKA AUTO CACHE STRING "Build the Franka adapter (libfranka): AUTO, ON or OFF")
set_property(CACHE BATON_FRANKA PROPERTY STRINGS AUTO ON OFF)
string(TOUPPER "${BATON_FRANKA}" baton_franka)
if(NOT baton_franka MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "baton: BATON_FRANKA is '${BATON_FRANKA}': AUTO, ON or OFF")
endif()
set(baton_franka_found OFF)
if(NOT baton_franka STREQUAL "OFF")
  find_package(Franka QUIET)
  set(baton_franka_found ${Franka_FOUND})
endif()
if(baton_franka_found)
  baton_add_layer(robot_franka
    SOURCES franka_driver.cpp
    DEPENDS baton_robot Franka::Franka)
  target_compile_definitions(baton_robot_franka PUBLIC BATON_HAVE_FRANKA=1)
  message(STATUS "baton: libfranka ${Franka_VERSION} found, building the Franka adapter")
elseif(baton_franka STREQUAL "ON")
  message(FATAL_ERROR "baton: BATON_FRANKA is ON but find_package(Franka) did not find libfranka "
    "(it is not a Debian package): build and install libfranka "
    "(https://github.com/frankaemika/libfranka), then configure with "
    "-DFranka_DIR=<its build directory> or -DCMAKE_PREFIX_PATH=<its install prefix>; "
    "or -DBATON_FRANKA=AUTO to build without the Franka adapter")
elseif(baton_franka STREQUAL "OFF")
  message(STATUS "baton: BATON_FRANKA is OFF: the Franka adapter (baton run --driver franka) is "
    "skipped")
else()
  message(STATUS "baton: libfranka not found (find_package(Franka)): the Franka adapter "
    "(baton run --driver franka) is skipped (docs/realtime.md, \"Franka\")")
endif()
# For the installed package's config (batonConfig.cmake: find_dependency(Franka)).
set(BATON_HAVE_FRANKA ${baton_franka_found} CACHE INTERNAL "libfranka found: the Franka adapter is built")
