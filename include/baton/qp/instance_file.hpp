#pragma once
// Reader and writer of QP instance files (format: docs/qp.md, "Instance files"; models/qp/), gzip
// or plain.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "baton/qp/problem.hpp"

namespace baton::qp {

/// One instance: the problem, the data the file adds (q, H, g, c) and the reference solution.
struct Instance {
  int index = 0;             ///< its index in the file (the cycle of a sequence)
  Problem problem;           ///< the QP
  std::vector<double> q;     ///< configuration (dim n)
  std::vector<double> H;     ///< n × n, row-major
  std::vector<double> g;     ///< dim n
  double c = 0.0;            ///< the objective's constant: f(x) = ½ xᵀH x + gᵀx + c
  std::vector<double> xref;  ///< reference optimal x (dim n)
  double fref = 0.0;         ///< objective at xref
};

/// A whole instance file.
struct InstanceFile {
  std::string family;               ///< e.g. "reach", "limit_seq"
  std::string kind;                 ///< "cold" or "seq"
  double dt = 0.0;                  ///< [s], 0 for independent instances
  std::vector<Instance> instances;  ///< in file order

  /// Whether the instances are consecutive cycles (solved warm, one after the other).
  [[nodiscard]] bool is_sequence() const noexcept { return kind == "seq"; }
};

/// The largest instance file read_instance_file accepts, uncompressed [bytes].
inline constexpr std::size_t kMaxInstanceFileBytes = std::size_t{1} << 30;

/// Reads an instance file (gzip-compressed or plain text). Throws baton::Error naming the file
/// and line on malformed input, when the file cannot be opened, or when it is larger than
/// kMaxInstanceFileBytes uncompressed. Memory is bounded by the file's size: counts and dimensions
/// in the file are checked against the numbers actually present, never reserved up front.
InstanceFile read_instance_file(const std::filesystem::path& path);

/// Parses instance-file text; `name` is used in error messages.
InstanceFile parse_instance_file(const std::string& text, const std::string& name);

/// Fills an instance's H = JᵀWJ + μ·diag(wq), g = −JᵀWb, c = ½ bᵀWb from its problem and fref
/// from its xref (the objective ½ xᵀHx + gᵀx + c). The problem and xref must be set (dim n).
void complete_instance(Instance& instance);

/// The text of an instance file (every number `%.17g`, so parsing it gives the same doubles).
/// `comment` lines are written after the header, each prefixed with "# ".
std::string format_instance_file(const InstanceFile& file,
                                 const std::vector<std::string>& comment = {});

/// Writes an instance file, gzip-compressed when the path ends in ".gz", to a temporary name
/// beside it and then renamed: the file is whole or absent. Throws baton::Error naming the path.
void write_instance_file(const std::filesystem::path& path, const InstanceFile& file,
                         const std::vector<std::string>& comment = {});

}  // namespace baton::qp
