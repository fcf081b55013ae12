#pragma once
/// @file
/// The factory of a world kind, for the applications on baton::baton (the CLI, the Python module):
/// the MuJoCo backend is its own library, linked by baton::baton where it was built
/// (BATON_HAVE_MUJOCO), so the choice between the backends is made here, in the application.

#include <filesystem>

#include "baton/error.hpp"
#include "baton/sim/scenario.hpp"
#include "baton/sim/world_backend.hpp"
#ifdef BATON_HAVE_MUJOCO
#include "baton/sim/mujoco_world.hpp"
#endif

namespace baton::sim {

/// The factory of `kind`'s world: the kinematic world, or the MuJoCo world built from the Panda
/// of `models_dir` (`models_dir/panda/panda.urdf`). Throws Error for the mujoco world in a baton
/// built without MuJoCo, saying how to get it.
inline WorldFactory world_factory(WorldKind kind, const std::filesystem::path& models_dir) {
  if (kind == WorldKind::kinematic) return kinematic_world_factory();
#ifdef BATON_HAVE_MUJOCO
  return mujoco_world_factory(models_dir / "panda" / "panda.urdf");
#else
  (void)models_dir;
  throw Error(
      "the mujoco world: this baton was built without MuJoCo (install libmujoco-dev with "
      "scripts/install-deps, then rebuild)");
#endif
}

}  // namespace baton::sim
