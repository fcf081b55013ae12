#pragma once
// The subcommands of the `baton` program. Each returns the process exit status.

#include <filesystem>
#include <string>
#include <vector>

namespace baton::app {

/// Where the shipped models are: $BATON_MODELS_DIR, else <prefix>/share/baton/models next to an
/// installed binary, else the source tree this binary was built from.
std::filesystem::path models_dir();

/// Options of `baton model`.
struct ModelOptions {
  std::filesystem::path urdf;    ///< empty: the shipped Panda
  std::filesystem::path limits;  ///< empty: the shipped Panda's limits file
  std::string link;              ///< empty: the last link of the model
  std::vector<double> q;         ///< joint configuration [rad, m]; empty: the Panda's ready pose
  bool json = false;
};

/// `baton model`: the model's joints and limits, a link's pose and geometric Jacobian at q.
int model(const ModelOptions& options);

/// `baton demo`: the main job. Shows the Panda at its ready pose.
int demo(const std::filesystem::path& out_dir);

/// `baton bench qp FILE...`: solves every instance of each QP instance file and prints timings
/// and agreement with the reference solutions.
int bench_qp(const std::vector<std::string>& files, int repeats, bool json);

/// `baton bench control`: times `cycles` calls of Controller::update() for the reaching and the
/// passing spec and counts their heap allocations. Non-zero exit status if any allocated or
/// failed.
int bench_control(long cycles, bool json);

}  // namespace baton::app
