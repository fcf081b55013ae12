#pragma once
// The shipped Panda with the fingers' envelope (docs/model.md, "The fingers' envelope"): a link
// `panda_fingers` at {tf} carrying three capsules that enclose the physics world's two fingers
// at every closure, named by the description's `fingers`. Generated from models/panda by text
// insertion, for the tests of the envelope (the shipped description does not name it yet:
// docs/handover.md, "Collision avoidance", says what it costs).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "renamed_panda.hpp"

namespace baton::test {

/// The envelope's link and joint, as URDF text: its frame is {tf}; the capsules' cores run along
/// y_tf from −0.07 to 0.07 m, 1.5 cm in front of the rod's axis, at z_tf = −0.02, 0 and 0.02 m,
/// radius 2.25 cm (docs/model.md).
inline constexpr const char* kFingersUrdf =
    R"(  <link name="panda_fingers">
    <collision><origin xyz="0.015 0 -0.02" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0225" length="0.14"/></geometry></collision>
    <collision><origin xyz="0.015 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0225" length="0.14"/></geometry></collision>
    <collision><origin xyz="0.015 0 0.02" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0225" length="0.14"/></geometry></collision>
  </link>
  <joint name="panda_fingers_joint" type="fixed"><parent link="panda_hand"/><child link="panda_fingers"/><origin xyz="0 0 0.1034" rpy="0 -1.5707963267948966 0"/></joint>
)";

/// `text` with `insert` placed before the first `before` (the test fails if it is absent).
inline std::string insert_before(std::string text, const std::string& before,
                                 const std::string& insert) {
  const auto at = text.find(before);
  EXPECT_NE(at, std::string::npos) << before;
  if (at != std::string::npos) text.insert(at, insert);
  return text;
}

/// The fingered Panda's URDF text.
inline std::string fingered_panda_urdf(const std::filesystem::path& models) {
  return insert_before(read_text(models / "panda" / "panda.urdf"), "</robot>", kFingersUrdf);
}

/// The fingered Panda's description text: the shipped one with `fingers: panda_fingers` and the
/// never-collide pair (hand, fingers).
inline std::string fingered_panda_description(const std::filesystem::path& models) {
  std::string text = read_text(models / "panda" / "panda_description.yaml");
  text = insert_before(text, "on_table:", "fingers: panda_fingers\n");
  return insert_before(text, "  - [panda_link1, panda_link3]", "  - [panda_hand, panda_fingers]\n");
}

/// Writes the fingered Panda's URDF, limits and description into `folder`/<the running test's
/// name> (a models directory: <dir>/panda/...) and returns that directory.
inline std::filesystem::path write_fingered_panda(const std::filesystem::path& models,
                                                  const std::filesystem::path& folder) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = folder / (test ? test->name() : "outside_a_test");
  std::filesystem::create_directories(dir / "panda");
  std::ofstream(dir / "panda" / "panda.urdf", std::ios::binary) << fingered_panda_urdf(models);
  std::ofstream(dir / "panda" / "panda_limits.yaml", std::ios::binary)
      << read_text(models / "panda" / "panda_limits.yaml");
  std::ofstream(dir / "panda" / "panda_description.yaml", std::ios::binary)
      << fingered_panda_description(models);
  return dir;
}

}  // namespace baton::test
