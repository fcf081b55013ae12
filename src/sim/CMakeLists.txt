# nlohmann_json (header-only) writes summary.json in recorder.cpp; the top level finds it only for
# the apps, so find it here too. BUILD_INTERFACE: consumers of the installed library need nothing.
find_package(nlohmann_json 3 REQUIRED)
baton_add_layer(sim
  SOURCES geometry.cpp fingers.cpp scenario.cpp soft_hand.cpp robot.cpp human.cpp tracker.cpp
    wrench_sensor.cpp sensor_variation.cpp world_base.cpp world.cpp trial.cpp recorder.cpp output_file.cpp replay.cpp
    protocol.cpp campaign.cpp
  DEPENDS baton_model baton_handover yaml-cpp $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# The physics world (docs/physics.md): its own library, built when MuJoCo is found
# (scripts/install-deps installs Debian's libmujoco-dev 2.2.2 and what its CMake config needs).
find_package(mujoco 2.2 QUIET)
if(mujoco_FOUND)
  baton_add_layer(sim_mujoco
    SOURCES mujoco_model.cpp mujoco_world.cpp mujoco_render.cpp
    DEPENDS baton_sim mujoco::mujoco urdfdom::urdfdom_model ZLIB::ZLIB ${CMAKE_DL_LIBS})
  target_compile_definitions(baton_sim_mujoco PUBLIC BATON_HAVE_MUJOCO=1)
  set(BATON_HAVE_MUJOCO ON CACHE INTERNAL "MuJoCo found: the physics world is built")
  message(STATUS "baton: MuJoCo ${mujoco_VERSION} found, building the physics world")
else()
  set(BATON_HAVE_MUJOCO OFF CACHE INTERNAL "MuJoCo found: the physics world is built")
  message(STATUS "baton: MuJoCo not found: the physics world (--world mujoco) is not built")
endif()
