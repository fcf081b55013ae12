#pragma once
// Reader for QP instance files (format: /work/shared/qp-instances/FORMAT.md), gzip or plain.

#include <filesystem>
#include <string>
#include <vector>

#include "baton/qp/problem.hpp"

namespace baton::qp {

/// One instance: the problem, the data the file adds (q, H, g, c) and the reference solution.
struct Instance {
  int index = 0;
  Problem problem;
  std::vector<double> q;  ///< configuration (dim n)
  std::vector<double> H;  ///< n × n, row-major
  std::vector<double> g;  ///< dim n
  double c = 0.0;
  std::vector<double> xref;  ///< reference optimal x (dim n)
  double fref = 0.0;         ///< objective at xref
};

/// A whole instance file.
struct InstanceFile {
  std::string family;  ///< e.g. "reach", "limit_seq"
  std::string kind;    ///< "cold" or "seq"
  double dt = 0.0;     ///< [s], 0 for independent instances
  std::vector<Instance> instances;

  [[nodiscard]] bool is_sequence() const noexcept { return kind == "seq"; }
};

/// Reads an instance file (gzip-compressed or plain text). Throws baton::Error naming the file
/// and line on malformed input or when the file cannot be opened.
InstanceFile read_instance_file(const std::filesystem::path& path);

/// Parses instance-file text; `name` is used in error messages.
InstanceFile parse_instance_file(const std::string& text, const std::string& name);

}  // namespace baton::qp
