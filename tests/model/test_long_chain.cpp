// A URDF of any length builds without deep recursion: a 1000-link chain is built on a thread whose
// stack is far smaller than a recursive builder needs (≈ 1 KiB per link).
#include <gtest/gtest.h>
#include <pthread.h>

#include <string>

#include "baton/error.hpp"
#include "baton/model/robot_model.hpp"

namespace baton::model {
namespace {

constexpr int kLinks = 1000;
const std::string kTip = "l999";

std::string chain_urdf(int links = kLinks) {
  std::string xml = "<robot name='chain'><link name='l0'/>";
  for (int i = 1; i < links; ++i) {
    const std::string n = std::to_string(i);
    xml.append("<link name='l").append(n).append("'/><joint name='j").append(n);
    xml.append("' type='revolute'><parent link='l").append(std::to_string(i - 1));
    xml.append("'/><child link='l").append(n).append("'/><origin xyz='0 0 0.001'/>");
    xml.append("<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/>");
    xml.append("</joint>");
  }
  return xml + "</robot>";
}

std::string chain_limits(int links = kLinks) {
  std::string yaml = "joints:\n";
  for (int i = 1; i < links; ++i)
    yaml.append("  j").append(std::to_string(i)).append(": {acceleration: 10, jerk: 100}\n");
  return yaml;
}

struct Job {
  std::string urdf, limits;
  int joints = 0;
  double tip_height = 0.0;
  std::string error;
};

void* build(void* arg) {
  auto& job = *static_cast<Job*>(arg);
  try {
    const RobotModel model = RobotModel::from_strings(job.urdf, job.limits, {}, "chain.urdf");
    job.joints = model.num_joints();
    job.tip_height = model.link_pose(kTip, Eigen::VectorXd::Zero(model.num_joints())).p.z();
  } catch (const std::exception& e) {
    job.error = e.what();
  }
  return nullptr;
}

TEST(LongChain, ThousandLinksBuildOnASmallStack) {
  Job job{chain_urdf(), chain_limits()};
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  // 256 KiB: the recursive builder overflowed this (and the default 8 MiB under ASan).
  pthread_attr_setstacksize(&attr, 256 * 1024);
  pthread_t thread;
  ASSERT_EQ(pthread_create(&thread, &attr, build, &job), 0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
  EXPECT_EQ(job.error, "");
  EXPECT_EQ(job.joints, kLinks - 1);
  EXPECT_NEAR(job.tip_height, 0.001 * (kLinks - 1), 1e-9);
}

// Deeper chains are refused with a message: a link's pose expression nests one product per link
// and compiling it recurses (a 20000-link chain overflowed the default 8 MiB stack in `baton
// model`). 1001 links (depth 1000) load, 1002 do not.
TEST(LongChain, ChainsDeeperThanTheLimitAreRefused) {
  EXPECT_NO_THROW(RobotModel::from_strings(chain_urdf(1001), chain_limits(1001), {}, "c.urdf"));
  try {
    RobotModel::from_strings(chain_urdf(1002), chain_limits(1002), {}, "c.urdf");
    ADD_FAILURE() << "a 1002-link chain loaded";
  } catch (const Error& e) {
    EXPECT_NE(
        std::string(e.what()).find("c.urdf: link 'l1001' is more than 1000 links from the base"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace baton::model
