// baton.sim: simulated trials (run, TrialSummary, the recorded trial) and campaigns (protocols,
// rows, summaries as the CLI writes them).

#include <memory>
#include <optional>

#include "baton/sim/campaign.hpp"
#include "baton/sim/recorder.hpp"
#include "baton/sim/trial.hpp"
#include "baton/sim/world_factory.hpp"
#include "common.hpp"

namespace baton::python {

namespace {

using sim::Trial;
using sim::TrialSummary;

py::object json_loads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

/// Runs the trial to its end, recording every cycle to `csv_file` if one is given.
const TrialSummary& run(Trial& trial, const std::optional<std::filesystem::path>& csv_file) {
  if (!csv_file) {
    py::gil_scoped_release release;
    return trial.run(nullptr);
  }
  sim::Recorder recorder(*csv_file);
  {
    py::gil_scoped_release release;
    trial.run(&recorder);
  }
  recorder.close();
  return trial.summary();
}

/// The factory of `kind`'s world, as the CLI builds it: the MuJoCo world from the Panda of the
/// models folder this copy of baton was built or installed with.
sim::WorldFactory world_factory(sim::WorldKind kind) {
  return sim::world_factory(
      kind, py::module_::import("baton._config").attr("MODELS_DIR").cast<std::filesystem::path>());
}

/// `world` (None, a WorldKind or its name) as a kind; None gives `fallback`.
sim::WorldKind world_kind(const py::object& world, sim::WorldKind fallback) {
  if (world.is_none()) return fallback;
  if (py::isinstance<sim::WorldKind>(world)) return world.cast<sim::WorldKind>();
  if (py::isinstance<py::str>(world)) {
    const auto name = world.cast<std::string>();
    const auto kind = sim::world_kind_from_string(name);
    if (!kind) throw py::value_error("world: '" + name + "' is not a world (kinematic or mujoco)");
    return *kind;
  }
  throw py::type_error("world: expected None, a sim.WorldKind or 'kinematic'/'mujoco'");
}

/// `spec` with every stage in `world` (None: the first stage's own), and that world's factory.
sim::WorldFactory trial_world(sim::TrialSpec& spec, const py::object& world) {
  if (spec.stages.empty()) throw py::value_error("spec: a trial needs at least one stage");
  const sim::WorldKind kind = world_kind(world, spec.stages.front().world.kind);
  for (sim::Scenario& stage : spec.stages)
    stage.world.kind = kind;
  return world_factory(kind);
}

/// The options with the protocol's world (Protocol.world) built.
sim::CampaignOptions with_world(const sim::Protocol& protocol, sim::CampaignOptions options) {
  options.world = world_factory(protocol.world);
  return options;
}

template <class T>
py::array_t<double> vec3(const T& v) {
  return copy_array(v.data(), 3);
}

}  // namespace

void bind_sim(py::module_& m) {
  py::enum_<sim::WorldKind>(m, "WorldKind", "The world a trial runs in (docs/physics.md).")
      .value("kinematic", sim::WorldKind::kinematic)
      .value("mujoco", sim::WorldKind::mujoco);
#ifdef BATON_HAVE_MUJOCO
  m.attr("has_mujoco") = true;
#else
  m.attr("has_mujoco") = false;
#endif
  py::class_<sim::Scenario>(m, "Scenario", "One stage of a trial (docs/sim.md keys).")
      .def_property(
          "world", [](const sim::Scenario& s) { return s.world.kind; },
          [](sim::Scenario& s, sim::WorldKind kind) { s.world.kind = kind; },
          "The world it runs in (the `world:` key).")
      .def_readwrite("name", &sim::Scenario::name)
      .def_readwrite("seed", &sim::Scenario::seed)
      .def_readwrite("duration", &sim::Scenario::duration)
      .def_readwrite("dt", &sim::Scenario::dt)
      .def_readwrite("q0", &sim::Scenario::q0);
  m.def("load_scenario", &sim::load_scenario, py::arg("file"));
  m.def("scenario_from_string", &sim::scenario_from_string, py::arg("yaml"),
        py::arg("source") = "<string>");

  py::class_<sim::TrialSpec>(m, "TrialSpec",
                             "A trial's stages (one scenario, or giver + receiver).")
      .def_readwrite("name", &sim::TrialSpec::name)
      .def_readwrite("seed", &sim::TrialSpec::seed)
      .def_readwrite("duration", &sim::TrialSpec::duration)
      .def_readwrite("stages", &sim::TrialSpec::stages);
  m.def("load_trial", &sim::load_trial, py::arg("file"));
  m.def("trial_from_string", &sim::trial_from_string, py::arg("yaml"),
        py::arg("source") = "<string>");
  m.def("set_seed", &sim::set_seed, py::arg("spec"), py::arg("seed"));

  auto failure = py::enum_<sim::FailureKind>(m, "FailureKind");
  for (int k = 0;; ++k) {
    const auto kind = static_cast<sim::FailureKind>(k);
    failure.value(std::string(sim::to_string(kind)).c_str(), kind);
    if (kind == sim::FailureKind::incomplete) break;
  }
  m.def("to_string", [](sim::FailureKind k) { return std::string(sim::to_string(k)); });
  m.def("category", &sim::category, py::arg("kind"));

  py::class_<sim::Violations>(m, "Violations")
      .def_readonly("position", &sim::Violations::position)
      .def_readonly("velocity", &sim::Violations::velocity)
      .def_readonly("acceleration", &sim::Violations::acceleration)
      .def_readonly("jerk", &sim::Violations::jerk)
      .def_readonly("rejected", &sim::Violations::rejected)
      .def("total", &sim::Violations::total);
  py::class_<sim::Outcome>(m, "Outcome")
      .def_readonly("kind", &sim::Outcome::kind)
      .def_readonly("time", &sim::Outcome::time)
      .def_readonly("link", &sim::Outcome::link)
      .def_readonly("other", &sim::Outcome::other)
      .def_readonly("value", &sim::Outcome::value)
      .def_readonly("count", &sim::Outcome::count)
      .def_readonly("detail", &sim::Outcome::detail);
  m.def("reason", &sim::reason, py::arg("outcome"));
  m.def("message", &sim::message, py::arg("outcome"));
  py::class_<sim::TransitionRecord>(m, "TransitionRecord")
      .def_readonly("t", &sim::TransitionRecord::t)
      .def_readonly("from_state", &sim::TransitionRecord::from)
      .def_readonly("to_state", &sim::TransitionRecord::to)
      .def_readonly("reason", &sim::TransitionRecord::reason);
  py::class_<sim::CollisionRecord>(m, "CollisionRecord")
      .def_readonly("t", &sim::CollisionRecord::t)
      .def_readonly("kind", &sim::CollisionRecord::kind)
      .def_readonly("link", &sim::CollisionRecord::link)
      .def_readonly("other", &sim::CollisionRecord::other)
      .def_readonly("depth", &sim::CollisionRecord::depth);

  py::class_<TrialSummary>(m, "TrialSummary", "A trial's outcome and metrics.")
      .def_readonly("scenario", &TrialSummary::scenario)
      .def_readonly("seed", &TrialSummary::seed)
      .def_readonly("bidirectional", &TrialSummary::bidirectional)
      .def_readonly("success", &TrialSummary::success)
      .def_readonly("outcome", &TrialSummary::outcome)
      .def_readonly("failure", &TrialSummary::failure)
      .def_readonly("duration_s", &TrialSummary::duration_s)
      .def_readonly("cycles", &TrialSummary::cycles)
      .def_readonly("grasped", &TrialSummary::grasped)
      .def_readonly("retracted", &TrialSummary::retracted)
      .def_readonly("taken", &TrialSummary::taken)
      .def_readonly("handover_time_s", &TrialSummary::handover_time_s)
      .def_readonly("give_time_s", &TrialSummary::give_time_s)
      .def_readonly("transitions", &TrialSummary::transitions)
      .def_readonly("max_contact_force_n", &TrialSummary::max_contact_force_n)
      .def_readonly("mean_contact_force_n", &TrialSummary::mean_contact_force_n)
      .def_readonly("violations", &TrialSummary::violations)
      .def_readonly("collisions", &TrialSummary::collisions)
      .def_readonly("peak_approach_speed_mps", &TrialSummary::peak_approach_speed_mps)
      .def_readonly("peak_speed_near_hand_mps", &TrialSummary::peak_speed_near_hand_mps)
      .def_readonly("speed_at_contact_mps", &TrialSummary::speed_at_contact_mps)
      .def_readonly("both_hold_time_s", &TrialSummary::both_hold_time_s)
      .def_readonly("failed_grasps", &TrialSummary::failed_grasps)
      .def_readonly("hand_command_changes", &TrialSummary::hand_command_changes)
      .def("to_json", &sim::summary_json, "summary.json's text (without its final newline).")
      .def(
          "to_dict", [](const TrialSummary& s) { return json_loads(sim::summary_json(s)); },
          "summary.json as a dict.");
  m.def("summary_json", &sim::summary_json, py::arg("summary"));
  m.def("write_summary", &sim::write_summary, py::arg("summary"), py::arg("file"),
        "Writes summary.json as `baton simulate` does.");
  m.def("csv_columns", &sim::csv_columns, "The recorded trial's columns (docs/sim.md).");

  py::class_<Trial>(m, "Trial", "One simulated handover: the skill driving the simulated world.")
      // The trial points into the robot model: keep it alive.
      .def(py::init([](const model::RobotModel& model, sim::TrialSpec spec,
                       const handover::Parameters& parameters, const py::object& world) {
             sim::WorldFactory factory = trial_world(spec, world);
             return std::make_unique<Trial>(model, std::move(spec), parameters, std::move(factory));
           }),
           py::arg("model"), py::arg("spec"), py::arg("parameters") = handover::Parameters{},
           py::arg("world") = py::none(), py::keep_alive<1, 2>(),
           "world: None (the spec's own `world:`), a sim.WorldKind or its name (overrides every "
           "stage's, as `--world` does).")
      .def(
          "world_name", [](const Trial& t) { return t.world().name(); },
          "The world backend's name (\"kinematic\", \"mujoco\").")
      .def(
          "step", [](Trial& t) { return t.step(nullptr); }, "One cycle; False once it has ended.")
      .def("run", &run, py::arg("csv_file") = py::none(), py::return_value_policy::copy,
           "Steps to the end (recording every cycle to csv_file if given); the TrialSummary.")
      .def("finish", &Trial::finish, py::return_value_policy::copy)
      .def("summary", &Trial::summary, py::return_value_policy::copy)
      .def("time", &Trial::time)
      .def("done", &Trial::done)
      .def("stage", &Trial::stage)
      .def("state", [](const Trial& t) { return t.skill().state(); });
  m.def(
      "run_trial",
      [](const model::RobotModel& model, sim::TrialSpec spec,
         const handover::Parameters& parameters,
         const std::optional<std::filesystem::path>& csv_file, const py::object& world) {
        sim::WorldFactory factory = trial_world(spec, world);
        Trial trial(model, std::move(spec), parameters, std::move(factory));
        return run(trial, csv_file);
      },
      py::arg("model"), py::arg("spec"), py::arg("parameters") = handover::Parameters{},
      py::arg("csv_file") = py::none(), py::arg("world") = py::none(),
      py::return_value_policy::copy, "As Trial(model, spec, parameters, world).run(csv_file).");

  // Campaigns.
  py::class_<sim::Protocol>(m, "Protocol", "A campaign's offers.")
      .def_readonly("name", &sim::Protocol::name)
      .def("size", &sim::Protocol::size)
      .def("__len__", &sim::Protocol::size)
      .def("truncate", &sim::Protocol::truncate, py::arg("n"))
      .def_readonly("world", &sim::Protocol::world,
                    "The world its trials run in (the file's `world:`, or set_world's).")
      .def(
          "set_world",
          [](sim::Protocol& p, const py::object& world) {
            p.set_world(world_kind(world, p.world));
          },
          py::arg("world"), "Runs every offer in `world` (a WorldKind or its name), as --world.")
      .def("scale_duration", &sim::Protocol::scale_duration, py::arg("factor"),
           "Multiplies every offer's time limit (a bidirectional campaign: 2, as the CLI).");
  m.def("make_protocol", &sim::make_protocol, py::arg("name_or_file"), py::arg("n") = 1,
        py::arg("seed") = 1, "paper28, random or workspace (n offers from seed), or a file.");
  m.def("paper28_protocol", [] { return sim::paper28_protocol(); });
  m.def(
      "random_protocol",
      [](std::size_t n, std::uint64_t seed) { return sim::random_protocol(n, seed); }, py::arg("n"),
      py::arg("seed"));
  m.def(
      "workspace_protocol",
      [](std::size_t n, std::uint64_t seed) { return sim::workspace_protocol(n, seed); },
      py::arg("n"), py::arg("seed"));
  m.def("load_protocol", &sim::load_protocol, py::arg("file"));

  py::class_<sim::Shard>(m, "Shard", "Trials i with i mod count = index − 1 (1-based index).")
      .def(py::init([](std::size_t index, std::size_t count) {
             return sim::parse_shard(std::to_string(index) + "/" + std::to_string(count));
           }),
           py::arg("index") = 1, py::arg("count") = 1)
      .def_readonly("index", &sim::Shard::index)
      .def_readonly("count", &sim::Shard::count)
      .def("contains", &sim::Shard::contains, py::arg("trial"));
  m.def("parse_shard", &sim::parse_shard, py::arg("text"));

  py::class_<sim::CampaignOptions>(m, "CampaignOptions")
      .def(py::init([](const handover::Parameters& parameters, std::uint64_t seed, std::size_t jobs,
                       const sim::Shard& shard) {
             sim::CampaignOptions o;
             o.parameters = parameters;
             o.seed = seed;
             o.jobs = jobs;
             o.shard = shard;
             return o;
           }),
           py::kw_only(), py::arg("parameters") = handover::Parameters{}, py::arg("seed") = 1,
           py::arg("jobs") = 1, py::arg("shard") = sim::Shard{})
      .def_readwrite("parameters", &sim::CampaignOptions::parameters)
      .def_readwrite("seed", &sim::CampaignOptions::seed)
      .def_readwrite("jobs", &sim::CampaignOptions::jobs)
      .def_readwrite("shard", &sim::CampaignOptions::shard);

  py::class_<sim::TrialRow>(m, "TrialRow", "One trial's row of trials.csv.")
      .def_readonly("index", &sim::TrialRow::index)
      .def_readonly("label", &sim::TrialRow::label)
      .def_property_readonly("offer_position",
                             [](const sim::TrialRow& r) { return vec3(r.offer_position); })
      .def_property_readonly("offer_axis",
                             [](const sim::TrialRow& r) { return vec3(r.offer_axis); })
      .def_readonly("seed", &sim::TrialRow::seed)
      .def_readonly("success", &sim::TrialRow::success)
      .def_readonly("failure_kind", &sim::TrialRow::failure_kind)
      .def_readonly("failure_reason", &sim::TrialRow::failure_reason)
      .def_readonly("failure", &sim::TrialRow::failure)
      .def_readonly("failure_time_s", &sim::TrialRow::failure_time_s)
      .def_readonly("grasped", &sim::TrialRow::grasped)
      .def_readonly("retracted", &sim::TrialRow::retracted)
      .def_readonly("taken", &sim::TrialRow::taken)
      .def_readonly("handover_time_s", &sim::TrialRow::handover_time_s)
      .def_readonly("reach_time_s", &sim::TrialRow::reach_time_s)
      .def_readonly("closing_time_s", &sim::TrialRow::closing_time_s)
      .def_readonly("holding_time_s", &sim::TrialRow::holding_time_s)
      .def_readonly("release_time_s", &sim::TrialRow::release_time_s)
      .def_readonly("give_time_s", &sim::TrialRow::give_time_s)
      .def_readonly("duration_s", &sim::TrialRow::duration_s)
      .def_readonly("max_contact_force_n", &sim::TrialRow::max_contact_force_n)
      .def_readonly("mean_contact_force_n", &sim::TrialRow::mean_contact_force_n)
      .def_readonly("peak_approach_speed_mps", &sim::TrialRow::peak_approach_speed_mps)
      .def_readonly("peak_speed_near_hand_mps", &sim::TrialRow::peak_speed_near_hand_mps)
      .def_readonly("speed_at_contact_mps", &sim::TrialRow::speed_at_contact_mps)
      .def_readonly("both_hold_time_s", &sim::TrialRow::both_hold_time_s)
      .def_readonly("violations", &sim::TrialRow::violations)
      .def_readonly("failed_grasps", &sim::TrialRow::failed_grasps)
      .def_readonly("hand_command_changes", &sim::TrialRow::hand_command_changes)
      .def_readonly("collisions", &sim::TrialRow::collisions)
      .def("__eq__", [](const sim::TrialRow& a, const sim::TrialRow& b) { return a == b; });

  m.def(
      "run_campaign",
      [](const model::RobotModel& model, const sim::Protocol& protocol,
         const sim::CampaignOptions& options) {
        const sim::CampaignOptions run = with_world(protocol, options);
        py::gil_scoped_release release;
        return sim::run_campaign(model, protocol, run);
      },
      py::arg("model"), py::arg("protocol"), py::arg("options") = sim::CampaignOptions{},
      "The rows of the shard's trials, in index order, in the protocol's world (Protocol.world).");

  py::class_<sim::CampaignInfo>(m, "CampaignInfo", "What identifies a campaign.")
      .def(py::init<>())
      .def_readwrite("protocol", &sim::CampaignInfo::protocol)
      .def_readwrite("seed", &sim::CampaignInfo::seed)
      .def_readwrite("offers", &sim::CampaignInfo::offers)
      .def_readwrite("reaching", &sim::CampaignInfo::reaching)
      .def_readwrite("bidirectional", &sim::CampaignInfo::bidirectional)
      .def_readwrite("params", &sim::CampaignInfo::params)
      .def_readwrite("replay", &sim::CampaignInfo::replay)
      .def_readwrite("world", &sim::CampaignInfo::world);
  py::class_<sim::CampaignSummary>(m, "CampaignSummary")
      .def_readonly("info", &sim::CampaignSummary::info)
      .def_readonly("trials", &sim::CampaignSummary::trials)
      .def_readonly("successes", &sim::CampaignSummary::successes)
      .def_readonly("excluded", &sim::CampaignSummary::excluded)
      .def_readonly("success_rate", &sim::CampaignSummary::success_rate)
      .def_readonly("success_rate_all", &sim::CampaignSummary::success_rate_all)
      .def_readonly("failures_by_reason", &sim::CampaignSummary::failures_by_reason)
      .def_readonly("failures_by_kind", &sim::CampaignSummary::failures_by_kind)
      .def_readonly("release_needs_pull", &sim::CampaignSummary::release_needs_pull)
      .def_readonly("release_needs_pull_failed", &sim::CampaignSummary::release_needs_pull_failed)
      .def(
          "to_json",
          [](const sim::CampaignSummary& s, const sim::Shard& shard) {
            return sim::campaign_summary_json(s, shard);
          },
          py::arg("shard") = sim::Shard{}, "summary.json's text, as `baton campaign` writes it.")
      .def(
          "to_dict",
          [](const sim::CampaignSummary& s, const sim::Shard& shard) {
            return json_loads(sim::campaign_summary_json(s, shard));
          },
          py::arg("shard") = sim::Shard{}, "summary.json as a dict.");
  m.def("summarize", &sim::summarize, py::arg("info"), py::arg("rows"));
  m.def("rows_csv", &sim::rows_csv, py::arg("rows"), "trials.csv's text.");
  m.def("rows_from_csv", &sim::rows_from_csv, py::arg("csv"), py::arg("source") = "<string>");
  m.def("write_campaign", &sim::write_campaign, py::arg("dir"), py::arg("info"), py::arg("rows"),
        py::arg("shard") = sim::Shard{}, "Writes trials.csv and summary.json into dir.");
  m.def("read_campaigns", &sim::read_campaigns, py::arg("dirs"));
}

}  // namespace baton::python
