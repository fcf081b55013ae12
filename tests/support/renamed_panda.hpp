#pragma once
// A copy of the shipped Panda whose every link, joint and robot name is different, generated
// from models/panda (URDF, limits and robot description) by text substitution, for the tests
// that show nothing in baton depends on the Panda's names.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

namespace baton::test {

/// The renamed copy's files.
struct RenamedPanda {
  std::filesystem::path urdf;         ///< the URDF
  std::filesystem::path limits;       ///< its limits file
  std::filesystem::path description;  ///< its robot description
};

/// `text` with the Panda's names replaced: panda_grasp_centre → gripper_tcp, panda_hand →
/// gripper_palm, panda_linkN → arm_segmentN, panda_jointN → arm_axisN, the robot panda →
/// renamed_arm, and every other "panda" (comments) → "arm".
inline std::string rename_panda(std::string text) {
  const std::pair<const char*, const char*> substitutions[] = {
      {"panda_grasp_centre", "gripper_tcp"},
      {"panda_hand", "gripper_palm"},
      {"panda_link", "arm_segment"},
      {"panda_joint", "arm_axis"},
      {"name=\"panda\"", "name=\"renamed_arm\""},
      {"robot: panda", "robot: renamed_arm"},
      {"panda", "arm"},
      {"Panda", "Arm"}};
  for (const auto& [from, to] : substitutions) {
    const std::string f(from), t(to);
    for (std::size_t at = text.find(f); at != std::string::npos; at = text.find(f, at + t.size())) {
      text.replace(at, f.size(), t);
    }
  }
  return text;
}

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  EXPECT_TRUE(in) << file;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes the renamed copy of `models/panda` into `folder`/<the running test's name> (created;
/// ctest runs the tests of one binary in parallel processes) and returns its files; fails the
/// test if a "panda" is left in any of them.
inline RenamedPanda write_renamed_panda(const std::filesystem::path& models,
                                        const std::filesystem::path& folder) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = folder / (test ? test->name() : "outside_a_test");
  std::filesystem::create_directories(dir);
  RenamedPanda out{dir / "arm.urdf", dir / "arm_limits.yaml", dir / "arm_description.yaml"};
  const std::pair<const char*, std::filesystem::path> files[] = {
      {"panda.urdf", out.urdf},
      {"panda_limits.yaml", out.limits},
      {"panda_description.yaml", out.description}};
  for (const auto& [name, target] : files) {
    const std::string text = rename_panda(read_text(models / "panda" / name));
    EXPECT_EQ(text.find("panda"), std::string::npos) << name;
    std::ofstream(target, std::ios::binary) << text;
  }
  return out;
}

}  // namespace baton::test
