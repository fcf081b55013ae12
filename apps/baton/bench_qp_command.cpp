// `baton bench qp FILE...`: solves every instance of QP instance files with baton::qp and reports
// time per solve (cold, and warm-started along *_seq files) and agreement with the references.
//
// Timing follows docs/qp.md ("Measured"): one solve call (which reads J, b, w, forms H and g,
// and fills the result) timed on its own; each instance solved R times keeping the minimum, then
// the median and p99 over instances. Warm: the whole sequence replayed R times (step 0 cold, every
// later step warm-started from the previous step's working set), keeping the minimum per step.
// The cost of one pair of clock reads is subtracted.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "baton/qp/instance_file.hpp"
#include "baton/qp/solver.hpp"
#include "commands.hpp"

namespace baton::app {
namespace {

using Clock = std::chrono::steady_clock;

struct FileReport {
  std::string file;
  std::string family;
  int count = 0;
  double median_us = 0.0;
  double p99_us = 0.0;
  bool has_warm = false;
  double warm_median_us = 0.0;
  double warm_p99_us = 0.0;
  double mean_iterations = 0.0;
  double warm_mean_iterations = 0.0;
  double max_obj_rel_err = 0.0;
  double max_x_abs_err = 0.0;
  int non_optimal = 0;
  std::vector<std::string> failures;  ///< why instances were not solved (the first few)
};

// "instance 3: hard constraints are infeasible (A row 2: conflicts with the active ones)".
std::string failure_text(int index, const qp::Result& r) {
  std::string text = fmt::format("instance {}: {}", index, qp::to_string(r.status));
  const qp::Fault& f = r.fault;
  if (f.field != qp::Field::none || f.reason != qp::FaultReason::none) {
    text += fmt::format(" ({}{}{}: {})", qp::to_string(f.field),
                        f.row >= 0 ? fmt::format(" row {}", f.row) : std::string(),
                        f.column >= 0 ? fmt::format(" column {}", f.column) : std::string(),
                        qp::to_string(f.reason));
  }
  return text;
}

/// Accuracy of the solver's current result against an instance's reference.
void account(const qp::Result& r, const qp::Instance& inst, FileReport& rep) {
  if (r.status != qp::SolveStatus::optimal) {
    ++rep.non_optimal;
    if (rep.failures.size() < 5) rep.failures.push_back(failure_text(inst.index, r));
  }
  const double rel = std::abs(r.objective - inst.fref) / std::max(std::abs(inst.fref), 1e-300);
  rep.max_obj_rel_err = std::max(rep.max_obj_rel_err, rel);
  for (std::size_t i = 0; i < inst.xref.size(); ++i) {
    rep.max_x_abs_err = std::max(rep.max_x_abs_err, std::abs(r.x[i] - inst.xref[i]));
  }
}

FileReport bench_file(const std::string& path, const qp::InstanceFile& file, int repeats,
                      double overhead_ns) {
  FileReport rep;
  rep.file = path;
  rep.family = file.family;
  rep.count = static_cast<int>(file.instances.size());
  if (file.instances.empty()) return rep;
  qp::Dimensions dims{file.instances.front().problem.n, 0, 0};
  for (const qp::Instance& inst : file.instances) {
    dims.m_soft_max = std::max(dims.m_soft_max, inst.problem.m);
    dims.m_general_max = std::max(dims.m_general_max, inst.problem.ne + inst.problem.ni);
  }
  std::unique_ptr<qp::Solver> solver;
  auto solver_for = [&](int n) -> qp::Solver& {
    if (!solver || solver->dimensions().n != n) {
      solver = std::make_unique<qp::Solver>(qp::Dimensions{n, dims.m_soft_max, dims.m_general_max});
    }
    return *solver;
  };
  std::vector<qp::ProblemView> views;
  views.reserve(file.instances.size());
  for (const qp::Instance& inst : file.instances)
    views.push_back(inst.problem.view());

  // Cold: each instance R times, the minimum.
  std::vector<double> cold(views.size());
  double iterations = 0.0;
  for (std::size_t k = 0; k < views.size(); ++k) {
    qp::Solver& s = solver_for(views[k].n);
    double best = std::numeric_limits<double>::infinity();
    for (int rpt = 0; rpt < repeats; ++rpt) {
      const auto t0 = Clock::now();
      s.solve(views[k]);
      const auto t1 = Clock::now();
      best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count());
    }
    cold[k] = std::max(0.0, best - overhead_ns) * 1e-3;
    iterations += s.result().iterations;
    account(s.result(), file.instances[k], rep);
  }
  rep.median_us = quantile(cold, 0.5);
  rep.p99_us = quantile(cold, 0.99);
  rep.mean_iterations = iterations / static_cast<double>(views.size());

  // Warm: the sequence replayed R times, the minimum per step.
  if (file.is_sequence()) {
    rep.has_warm = true;
    std::vector<double> warm(views.size(), std::numeric_limits<double>::infinity());
    double warm_iterations = 0.0;
    for (int rpt = 0; rpt < repeats; ++rpt) {
      for (std::size_t k = 0; k < views.size(); ++k) {
        qp::Solver& s = solver_for(views[k].n);
        const auto t0 = Clock::now();
        if (k == 0) {
          s.solve(views[k]);
        } else {
          s.solve_warm(views[k]);
        }
        const auto t1 = Clock::now();
        warm[k] = std::min(warm[k], std::chrono::duration<double, std::nano>(t1 - t0).count());
        if (rpt == repeats - 1) {
          warm_iterations += s.result().iterations;
          account(s.result(), file.instances[k], rep);
        }
      }
    }
    for (double& t : warm)
      t = std::max(0.0, t - overhead_ns) * 1e-3;
    rep.warm_median_us = quantile(warm, 0.5);
    rep.warm_p99_us = quantile(warm, 0.99);
    rep.warm_mean_iterations = warm_iterations / static_cast<double>(views.size());
  }
  return rep;
}

}  // namespace

int bench_qp(const std::vector<std::string>& files, int repeats, bool json) {
  const double overhead_ns = clock_read_overhead_ns();
  std::vector<FileReport> reports;
  // Every file is read before any is timed: a bad file is bad input (exit status 1).
  std::vector<qp::InstanceFile> read;
  for (const std::string& path : files)
    read.push_back(qp::read_instance_file(path));
  int status = kExitOk;
  for (std::size_t i = 0; i < files.size(); ++i) {
    reports.push_back(bench_file(files[i], read[i], repeats, overhead_ns));
    if (reports.back().non_optimal > 0) status = kExitFailed;
  }
  for (const FileReport& r : reports) {
    for (const std::string& why : r.failures)
      std::cerr << "baton: " << r.file << ": " << why << '\n';
    if (r.non_optimal > static_cast<int>(r.failures.size())) {
      std::cerr << "baton: " << r.file << ": "
                << r.non_optimal - static_cast<int>(r.failures.size()) << " more not solved\n";
    }
  }
  if (json) {
    nlohmann::json results = nlohmann::json::array();
    for (const FileReport& r : reports) {
      nlohmann::json o;
      o["file"] = r.file;
      o["family"] = r.family;
      o["count"] = r.count;
      o["median_us"] = r.median_us;
      o["p99_us"] = r.p99_us;
      o["warm_median_us"] = r.has_warm ? nlohmann::json(r.warm_median_us) : nlohmann::json(nullptr);
      o["warm_p99_us"] = r.has_warm ? nlohmann::json(r.warm_p99_us) : nlohmann::json(nullptr);
      o["max_obj_rel_err"] = r.max_obj_rel_err;
      o["max_x_abs_err"] = r.max_x_abs_err;
      results.push_back(std::move(o));
    }
    std::cout << nlohmann::json{{"results", results}}.dump(2) << '\n';
    return status;
  }
  fmt::print(
      "baton::qp on QP instance files ({} repeats per instance, minimum kept; times in µs)\n",
      repeats);
  fmt::print("{:<14} {:>6} {:>8} {:>8} {:>9} {:>9} {:>7} {:>7} {:>10} {:>10} {:>6}\n", "family",
             "count", "median", "p99", "warm med", "warm p99", "iter", "w.iter", "obj relerr",
             "x abserr", "fail");
  for (const FileReport& r : reports) {
    const std::string wm = r.has_warm ? fmt::format("{:.3f}", r.warm_median_us) : "-";
    const std::string wp = r.has_warm ? fmt::format("{:.3f}", r.warm_p99_us) : "-";
    const std::string wi = r.has_warm ? fmt::format("{:.2f}", r.warm_mean_iterations) : "-";
    fmt::print(
        "{:<14} {:>6} {:>8.3f} {:>8.3f} {:>9} {:>9} {:>7.2f} {:>7} {:>10.2e} {:>10.2e} {:>6}\n",
        r.family, r.count, r.median_us, r.p99_us, wm, wp, r.mean_iterations, wi, r.max_obj_rel_err,
        r.max_x_abs_err, r.non_optimal);
  }
  return status;
}

}  // namespace baton::app
