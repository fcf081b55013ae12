// The QP instance-file reader: well-formed text, gzip and plain files, errors naming the line,
// and the shipped instances (models/qp/) against their references.

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "baton/error.hpp"
#include "baton/qp/instance_file.hpp"
#include "baton/qp/solver.hpp"

namespace baton::qp {
namespace {

const char* const kGood =
    "QPANCHORS 1\n"
    "# a comment\n"
    "family tiny\n"
    "kind cold\n"
    "dt 0\n"
    "count 1\n"
    "inst 0 n 2 m 1 ne 0 ni 1\n"
    "q 0 0\n"
    "J 1 0\n"
    "b 2\n"
    "w 1\n"
    "wq 1 1\n"
    "mu 0.001\n"
    "lb -1 -1\n"
    "ub 1 1\n"
    "A 1 0\n"
    "lA -1e+20\n"
    "uA 0.5\n"
    "H 1.001 0 0 0.001\n"
    "g -2 0\n"
    "c 2\n"
    "xref 0.5 0\n"
    "fref 1.125125\n"
    "end\n";

std::string replace_line(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos);
  return text.replace(pos, from.size(), to);
}

std::string error_of(const std::string& text) {
  try {
    parse_instance_file(text, "t.txt");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(InstanceFile, ParsesAWellFormedFile) {
  const InstanceFile f = parse_instance_file(kGood, "good.txt");
  EXPECT_EQ(f.family, "tiny");
  EXPECT_FALSE(f.is_sequence());
  ASSERT_EQ(f.instances.size(), 1u);
  const Instance& i = f.instances[0];
  EXPECT_EQ(i.problem.n, 2);
  EXPECT_EQ(i.problem.ni, 1);
  EXPECT_EQ(i.problem.lA[0], -1e20);
  EXPECT_DOUBLE_EQ(i.fref, 1.125125);
  Solver s(Dimensions{2, 1, 1});
  const Result& r = s.solve(i.problem.view());
  ASSERT_EQ(r.status, Status::optimal);
  EXPECT_NEAR(r.x[0], 0.5, 1e-12);
  EXPECT_NEAR(r.objective, i.fref, 1e-12);
}

TEST(InstanceFile, ErrorsNameFileAndLine) {
  EXPECT_EQ(error_of(replace_line(kGood, "b 2\n", "b 2 3\n")),
            "baton: t.txt:10: 'b' has more than 1 numbers");
  EXPECT_EQ(error_of(replace_line(kGood, "lb -1 -1\n", "lb -1\n")),
            "baton: t.txt:14: 'lb' has 1 numbers, expected 2");
  EXPECT_EQ(error_of(replace_line(kGood, "wq 1 1\n", "wq 1 x\n")),
            "baton: t.txt:12: invalid number 'x' for 'wq'");
  EXPECT_EQ(error_of(replace_line(kGood, "mu 0.001\n", "nu 0.001\n")),
            "baton: t.txt:13: expected 'mu', found 'nu'");
  EXPECT_EQ(error_of(replace_line(kGood, "QPANCHORS 1", "QPANCHORS 2")),
            "baton: t.txt:1: unsupported format version");
  EXPECT_EQ(error_of(replace_line(kGood, "end\n", "")),
            "baton: t.txt:23: unexpected end of file, expected 'end'");
  EXPECT_EQ(error_of(replace_line(kGood, "kind cold", "kind hot")),
            "baton: t.txt:4: kind must be 'cold' or 'seq'");
}

// Counts and dimensions are the file's claims: checked against the numbers present, never
// allocated up front (a reserve of 1e9 instances, or of n·n = 1e18 numbers, would throw bad_alloc
// or take the machine's memory).
TEST(InstanceFile, HugeCountsAndDimensionsAreNotAllocated) {
  EXPECT_EQ(error_of(replace_line(kGood, "count 1\n", "count 1000000000\n")),
            "baton: t.txt:24: unexpected end of file, expected 'inst'");
  EXPECT_EQ(error_of(replace_line(kGood, "n 2 m 1", "n 1000000000 m 1000000000")),
            "baton: t.txt:8: 'q' has 2 numbers, expected 1000000000");
  EXPECT_EQ(error_of(replace_line(kGood, "count 1\n", "count 99999999999\n")),
            "baton: t.txt:6: invalid integer '99999999999' for 'count'");
}

TEST(InstanceFile, ReadsGzipAndPlainFiles) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto plain = dir / "baton_qp_test_plain.txt";
  const auto gz = dir / "baton_qp_test.txt.gz";
  {
    std::ofstream out(plain);
    out << kGood;
  }
  {
    gzFile f = gzopen(gz.string().c_str(), "wb");
    ASSERT_NE(f, nullptr);
    gzputs(f, kGood);
    gzclose(f);
  }
  EXPECT_EQ(read_instance_file(plain).instances.size(), 1u);
  EXPECT_EQ(read_instance_file(gz).instances.size(), 1u);
  std::filesystem::remove(plain);
  std::filesystem::remove(gz);
  try {
    read_instance_file(dir / "baton_qp_no_such_file.txt.gz");
    ADD_FAILURE() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("baton_qp_no_such_file.txt.gz"), std::string::npos);
  }
}

// write_instance_file writes what read_instance_file reads back, bit for bit (gzip and plain), and
// complete_instance gives the H, g, c and fref of the format's definitions.
TEST(InstanceFile, WrittenFilesReadBackBitwise) {
  InstanceFile f = parse_instance_file(kGood, "t.txt");
  f.instances[0].H.clear();
  complete_instance(f.instances[0]);
  const InstanceFile original = parse_instance_file(kGood, "t.txt");
  for (std::size_t i = 0; i < original.instances[0].H.size(); ++i)
    EXPECT_NEAR(f.instances[0].H[i], original.instances[0].H[i], 1e-15) << i;
  EXPECT_NEAR(f.instances[0].fref, original.instances[0].fref, 1e-15);
  const auto dir = std::filesystem::temp_directory_path();
  for (const char* name : {"baton_qp_written.txt", "baton_qp_written.txt.gz"}) {
    const auto path = dir / name;
    write_instance_file(path, f, {"a comment"});
    const InstanceFile back = read_instance_file(path);
    ASSERT_EQ(back.instances.size(), 1u);
    EXPECT_EQ(back.family, f.family);
    EXPECT_EQ(back.instances[0].problem.J, f.instances[0].problem.J);
    EXPECT_EQ(back.instances[0].H, f.instances[0].H);
    EXPECT_EQ(back.instances[0].xref, f.instances[0].xref);
    EXPECT_EQ(back.instances[0].fref, f.instances[0].fref);
    EXPECT_FALSE(std::filesystem::exists(dir / (std::string(name) + ".tmp")));
    std::filesystem::remove(path);
  }
  EXPECT_THROW(write_instance_file(dir / "baton_no_such_dir" / "x.txt.gz", f), Error);
}

TEST(InstanceFile, ShippedInstancesMatchTheirReferences) {
  const std::filesystem::path dir = std::filesystem::path(BATON_SOURCE_DIR) / "models" / "qp";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".gz") continue;
    const InstanceFile f = read_instance_file(entry.path());
    ASSERT_FALSE(f.instances.empty());
    const Problem& p0 = f.instances[0].problem;
    Solver s(Dimensions{p0.n, p0.m, p0.ne + p0.ni});
    const std::size_t count = std::min<std::size_t>(f.instances.size(), 100);
    for (std::size_t k = 0; k < count; ++k) {
      const Instance& inst = f.instances[k];
      const Result& r = k == 0 || !f.is_sequence() ? s.solve(inst.problem.view())
                                                   : s.solve_warm(inst.problem.view());
      ASSERT_EQ(r.status, Status::optimal) << entry.path() << " instance " << k;
      EXPECT_LE(std::abs(r.objective - inst.fref), 1e-9 * std::abs(inst.fref))
          << entry.path() << " instance " << k;
      for (int i = 0; i < inst.problem.n; ++i) {
        EXPECT_NEAR(r.x[static_cast<std::size_t>(i)], inst.xref[static_cast<std::size_t>(i)], 1e-8);
      }
    }
    ++files;
  }
  EXPECT_GT(files, 0);
}

}  // namespace
}  // namespace baton::qp
