// Tutorial step 11: a campaign and its outputs. A protocol is a list of offers (where the person
// offers the rod, and who the person, the rod and the sensors are); a campaign runs one trial per
// offer on worker threads and summarises them by failure kind and region. Writes trials.csv and
// summary.json into the folder given (default: baton-campaign-example), which `baton campaign
// merge` and the figures read (`baton campaign` draws them). Prints the summary.
#include <cstdio>
#include <filesystem>

#include "baton/sim/campaign.hpp"

using namespace baton;

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "baton-campaign-example";
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  constexpr std::size_t kOffers = 20;
  constexpr std::uint64_t kSeed = 1;
  const sim::Protocol protocol = sim::random_protocol(kOffers, kSeed);

  sim::CampaignOptions options;  // the skill's default parameters, human-to-robot only: the
  options.parameters.robot_to_human = false;  // protocol's people give and do not take back
  options.seed = kSeed;
  options.jobs = 2;
  const std::vector<sim::TrialRow> rows = sim::run_campaign(panda, protocol, options);

  sim::CampaignInfo info;
  info.protocol = "random";
  info.seed = kSeed;
  info.offers = kOffers;
  const sim::CampaignSummary s = sim::write_campaign(out, info, rows);
  std::printf(
      "%zu trials: %zu successes (%.1f %% of those a robot could win), median handover "
      "%.2f s\n",
      s.trials, s.successes, 100 * s.success_rate, s.handover_time_s.median);
  for (const auto& [kind, count] : s.failures_by_kind)
    std::printf("  %3zu  %s\n", count, kind.c_str());
  std::printf("wrote %s/trials.csv and %s/summary.json\n", out.c_str(), out.c_str());
  return rows.size() == kOffers && s.trials == kOffers ? 0 : 1;
}
