// Tutorial step 10: the handover skill with your own parameters. The skill's parameters are a
// YAML file of sections (docs/handover.md lists every key, its unit and its range); anything left
// out keeps the paper's value. Here a slower reach and a shorter passing timeout, then one
// simulated trial of the shipped human-to-robot scenario, as `baton simulate` runs it.
#include <cstdio>
#include <filesystem>

#include "baton/handover/parameters.hpp"
#include "baton/sim/trial.hpp"

using namespace baton;

int main() {
  const std::filesystem::path models(BATON_MODELS_DIR);
  const auto panda = model::RobotModel::panda(models);
  const handover::Parameters parameters = handover::parse_parameters(R"(
reaching:
  speed: 0.3        # mean tool speed of a reach [m/s] (paper: 0.4)
passing:
  timeout: 6.0      # open and retract if the person has not let go after this long [s]
)",
                                                                     "tutorial parameters");
  const sim::TrialSpec trial = sim::load_trial(models / "scenarios" / "giver_default.yaml");
  const sim::TrialSummary summary = sim::run_trial(panda, trial, parameters);

  std::printf("trial '%s': %s\n", trial.name.c_str(),
              summary.success ? "success" : summary.failure.value_or("failure").c_str());
  if (summary.handover_time_s) std::printf("handover time %.3f s\n", *summary.handover_time_s);
  std::printf("max contact force %.1f N\n", summary.max_contact_force_n);
  return summary.success ? 0 : 1;
}
