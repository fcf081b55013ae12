#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <thread>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/handover/skill.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/clock.hpp"
#include "baton/robot/runner.hpp"
#include "baton/robot/udp_driver.hpp"
#include "baton/robot/udp_protocol.hpp"
#include "baton/robot/udp_sim_robot.hpp"
#include "baton/sim/trial.hpp"

namespace baton::robot {
namespace {

TEST(UdpProtocol, RoundTripsEveryMessage) {
  udp::StateMessage s;
  s.sequence = 41;
  s.time = 1.25;
  s.q[3] = -1.5;
  s.dq[6] = 0.25;
  s.wrench[5] = -0.125;
  s.hand = 2;
  s.hand_closure = 0.75;
  s.flags = udp::kRobotError;
  s.dq_c[1] = -0.5;
  s.ddq_c[6] = 3.5;
  std::array<std::byte, udp::kMaxDatagram> buffer{};
  ASSERT_EQ(udp::encode(s, buffer), udp::kStateSize);
  EXPECT_EQ(udp::kStateSize, 302u);
  udp::StateMessage s2;
  ASSERT_EQ(udp::decode(std::span(buffer.data(), udp::kStateSize), s2), udp::Decode::ok);
  EXPECT_EQ(s2.sequence, 41u);
  EXPECT_EQ(s2.time, 1.25);
  EXPECT_EQ(s2.q[3], -1.5);
  EXPECT_EQ(s2.dq[6], 0.25);
  EXPECT_EQ(s2.wrench[5], -0.125);
  EXPECT_EQ(s2.hand, 2);
  EXPECT_EQ(s2.hand_closure, 0.75);
  EXPECT_EQ(s2.flags, udp::kRobotError);
  EXPECT_EQ(s2.dq_c[1], -0.5);
  EXPECT_EQ(s2.ddq_c[6], 3.5);

  udp::CommandMessage c;
  c.sequence = 7;
  c.state_sequence = 41;
  c.state_time = 1.25;
  c.qdot[0] = 0.5;
  c.hand = 1;
  c.flags = udp::kFinal;
  ASSERT_EQ(udp::encode(c, buffer), udp::kCommandSize);
  udp::CommandMessage c2;
  ASSERT_EQ(udp::decode(std::span(buffer.data(), udp::kCommandSize), c2), udp::Decode::ok);
  EXPECT_EQ(c2.state_sequence, 41u);
  EXPECT_EQ(c2.qdot[0], 0.5);
  EXPECT_EQ(c2.flags, udp::kFinal);

  udp::ObjectMessage o;
  o.sequence = 3;
  o.stamp = 0.5;
  o.valid = 1;
  o.p = {0.5, -0.1, 0.4};
  o.rotation = {0.0, 1.0, 0.0, 0.0};
  ASSERT_EQ(udp::encode(o, buffer), udp::kObjectSize);
  udp::ObjectMessage o2;
  ASSERT_EQ(udp::decode(std::span(buffer.data(), udp::kObjectSize), o2), udp::Decode::ok);
  EXPECT_EQ(o2.p[1], -0.1);
  EXPECT_EQ(o2.rotation[1], 1.0);
}

TEST(UdpProtocol, RejectsWhatIsNotItsOwn) {
  std::array<std::byte, udp::kMaxDatagram> buffer{};
  udp::StateMessage s;
  udp::encode(s, buffer);
  udp::CommandMessage c;
  EXPECT_EQ(udp::decode(std::span(buffer.data(), udp::kStateSize), c), udp::Decode::wrong_type);
  EXPECT_EQ(udp::decode(std::span(buffer.data(), udp::kStateSize - 1), s), udp::Decode::wrong_size);
  EXPECT_EQ(udp::decode(std::span(buffer.data(), 5), s), udp::Decode::wrong_size);
  buffer[4] = std::byte{1};  // version 1, the one before
  EXPECT_EQ(udp::decode(std::span(buffer.data(), udp::kStateSize), s), udp::Decode::bad_version);
  buffer[0] = std::byte{'X'};
  EXPECT_EQ(udp::decode(std::span(buffer.data(), udp::kStateSize), s), udp::Decode::bad_magic);
  EXPECT_TRUE(udp::newer(0, 0xFFFFFFFFu));  // wraps
  EXPECT_FALSE(udp::newer(5, 5));
}

TEST(UdpEndpoint, ParsesAndRefuses) {
  const UdpEndpoint e = parse_endpoint("10.0.0.2:30201", "--robot");
  EXPECT_EQ(e.host, "10.0.0.2");
  EXPECT_EQ(e.port, 30201);
  EXPECT_EQ(parse_endpoint("30200", "--listen").host, "127.0.0.1");
  EXPECT_THROW(parse_endpoint("robot:30201", "--robot"), Error);
  EXPECT_THROW(parse_endpoint("127.0.0.1:70000", "--robot"), Error);
  EXPECT_THROW(parse_endpoint("127.0.0.1:", "--robot"), Error);
}

}  // namespace
}  // namespace baton::robot
