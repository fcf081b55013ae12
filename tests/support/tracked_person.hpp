#pragma once
// The person as a world's trackers report them (WorldBase, both worlds): with noise off and the
// person holding still, each tracked point is the body's (the default tracker's calibration error
// is a few millimetres at most).

#include <gtest/gtest.h>

#include <cstddef>

#include "baton/sim/human.hpp"
#include "baton/sim/world_backend.hpp"

namespace baton::test {

/// The arm (hand centre, wrist, elbow) and the body (shoulder, pelvis, head) in `m` are the
/// points of `body`, within 1 cm.
inline void expect_tracked_person(const sim::Measurements& m, const sim::Body& body) {
  using sim::BodyPart;
  const auto at = [&](BodyPart part) -> const sim::WorldCapsule& {
    return body[static_cast<std::size_t>(part)];
  };
  ASSERT_TRUE(m.person_hand.valid && m.person_wrist.valid && m.person_elbow.valid);
  EXPECT_LT((m.person_hand.pose.p - at(BodyPart::hand).a).norm(), 0.01);
  EXPECT_LT((m.person_wrist.pose.p - at(BodyPart::hand).b).norm(), 0.01);
  EXPECT_LT((m.person_elbow.pose.p - at(BodyPart::forearm).b).norm(), 0.01);
  EXPECT_GT((m.person_elbow.pose.p - m.person_hand.pose.p).norm(), 0.1);
  ASSERT_TRUE(m.person_shoulder.valid && m.person_pelvis.valid && m.person_head.valid);
  EXPECT_LT((m.person_shoulder.pose.p - at(BodyPart::upper_arm).b).norm(), 0.01);
  EXPECT_LT((m.person_pelvis.pose.p - at(BodyPart::torso).a).norm(), 0.01);
  EXPECT_LT((m.person_head.pose.p - at(BodyPart::head).a).norm(), 0.01);
  EXPECT_GT(m.person_head.pose.p.z() - m.person_pelvis.pose.p.z(), 0.5);
}

}  // namespace baton::test
