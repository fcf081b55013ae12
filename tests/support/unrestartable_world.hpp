#pragma once
// A world backend that cannot be restarted: it forwards everything to the world W it owns but
// keeps WorldBackend's restart() (which refuses), so a trial builds each later stage's world
// when the stage starts, as trials did before they built them at setup. The tests compare that
// with the restarted worlds (kinematic: test_trial.cpp; MuJoCo: test_physics.cpp).

#include <span>
#include <string_view>
#include <utility>

#include "baton/sim/world_backend.hpp"

namespace baton::test {

template <class W>
class Unrestartable final : public sim::WorldBackend {
 public:
  template <class... Args>
  explicit Unrestartable(Args&&... args) : world_(std::forward<Args>(args)...) {}
  using sim::WorldBackend::step;
  const sim::Measurements& step(const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                handover::HandCommand hand) noexcept override {
    return world_.step(qdot, hand);
  }
  const sim::Measurements& measurements() const noexcept override { return world_.measurements(); }
  const sim::Truth& truth() const noexcept override { return world_.truth(); }
  const sim::WorldStatus& status() const noexcept override { return world_.status(); }
  std::span<const sim::CollisionEvent> collisions() const noexcept override {
    return world_.collisions();
  }
  const sim::Scenario& scenario() const noexcept override { return world_.scenario(); }
  const model::RobotModel& model() const noexcept override { return world_.model(); }
  const sim::Robot& robot() const noexcept override { return world_.robot(); }
  const sim::Human& human() const noexcept override { return world_.human(); }
  std::string_view name() const noexcept override { return world_.name(); }
  void continue_from(const sim::WorldBackend& previous) override {
    world_.continue_from(dynamic_cast<const Unrestartable&>(previous).world_);
  }
  const W& world() const noexcept { return world_; }

 private:
  W world_;
};

}  // namespace baton::test
