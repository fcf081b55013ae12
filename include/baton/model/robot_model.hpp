#pragma once
// A robot's kinematic tree loaded from URDF (urdfdom), its joint limits up to jerk, its collision
// capsules, and the pose of every link as an expression of the joint variables.

#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "baton/expr/expression.hpp"
#include "baton/expr/types.hpp"
#include "baton/model/robot_description.hpp"

namespace baton::model {

/// The URDF joint types baton models (planar and floating joints are rejected at load).
enum class JointType {
  revolute,    ///< rotation about the axis within [lower, upper] [rad]
  continuous,  ///< rotation about the axis without position limits [rad]
  prismatic,   ///< translation along the axis within [lower, upper] [m]
  fixed        ///< no motion: the child link is rigidly attached
};

/// Limits of one actuated joint: [rad], [rad/s], [rad/s²], [rad/s³] for rotational joints,
/// [m], [m/s], [m/s²], [m/s³] for prismatic ones. Position bounds are ±inf for continuous joints.
struct JointLimits {
  double lower = -std::numeric_limits<double>::infinity();  ///< lowest position [rad] or [m]
  double upper = std::numeric_limits<double>::infinity();   ///< highest position [rad] or [m]
  double velocity = 0.0;      ///< largest |velocity| [rad/s] or [m/s] (URDF `velocity`)
  double acceleration = 0.0;  ///< largest |acceleration| [rad/s²] or [m/s²] (limits file)
  double jerk = 0.0;          ///< largest |jerk| [rad/s³] or [m/s³] (limits file)
};

/// An actuated joint (revolute, continuous or prismatic).
struct Joint {
  std::string name;                             ///< the URDF joint name
  JointType type = JointType::revolute;         ///< revolute, continuous or prismatic
  std::string parent_link;                      ///< the URDF parent link
  std::string child_link;                       ///< the URDF child link, moved by this joint
  expr::Frame origin;                           ///< joint frame in the parent link frame
  expr::Vector3 axis = expr::Vector3::UnitZ();  ///< unit axis, in the joint frame
  int index = -1;                               ///< column among the actuated joints
  JointLimits limits;                           ///< position, velocity, acceleration, jerk
};

/// A capsule: the points within `radius` [m] of the segment a–b, given in the frame of `link`.
struct Capsule {
  std::string link;                         ///< the link it is fixed to
  expr::Vector3 a = expr::Vector3::Zero();  ///< one end of the core segment [m], in the link frame
  expr::Vector3 b =
      expr::Vector3::Zero();  ///< the other end [m], in the link frame (= a: a sphere)
  double radius = 0.0;        ///< [m]
};

/// Which part of the URDF becomes the model.
struct LoadOptions {
  /// The model's base link, in whose frame every pose is expressed; empty: the URDF's root.
  std::string base;
  /// If set, only the joints on the path from `base` to `tip` are actuated; every other joint
  /// below the base is locked at its zero position.
  std::string tip;
  /// If set, the robot description file (YAML, docs/model.md "Robot description") the model
  /// carries; the simulated worlds and the handover skill need one.
  std::filesystem::path description;
};

/// The kinematic model of a robot. Setup-time object: loading allocates and throws baton::Error
/// (naming the file and the problem); `forward_kinematics` is allocation-free.
///
/// Joint order: the actuated joints in depth-first order from the base, the children of a link
/// taken in the order of their joint names. For a serial chain this is the chain order.
class RobotModel {
 public:
  /// Loads a URDF and its limits file (YAML: `joints: {<name>: {acceleration: A, jerk: J}}`,
  /// required for every actuated joint; see docs/model.md), and `options.description` if set.
  static RobotModel load(const std::filesystem::path& urdf_file,
                         const std::filesystem::path& limits_file, const LoadOptions& options = {});

  /// The same from in-memory texts; `source` names them in error messages. A non-empty
  /// `description_yaml` is the robot description (`options.description` is not read).
  static RobotModel from_strings(std::string_view urdf_xml, std::string_view limits_yaml,
                                 const LoadOptions& options = {},
                                 std::string_view source = "<string>",
                                 std::string_view description_yaml = {});

  /// The Panda shipped in models/panda (URDF, limits file and robot description).
  static RobotModel panda(const std::filesystem::path& models_dir);

  /// Whether the model carries a robot description.
  bool has_description() const noexcept { return description_.has_value(); }
  /// The robot description; throws baton::Error naming the robot if it has none.
  const RobotDescription& description() const;
  /// Sets the robot description after checking it against the model
  /// (RobotDescription::validate; throws baton::Error).
  void set_description(RobotDescription description);

  /// The URDF robot name.
  const std::string& name() const { return name_; }
  /// The base link: the frame {base} every pose is expressed in (LoadOptions::base).
  const std::string& base_link() const { return links_.front().name; }

  /// Number of actuated joints (dim q).
  int num_joints() const { return static_cast<int>(joints_.size()); }
  /// The actuated joints, in column order.
  const std::vector<Joint>& joints() const { return joints_; }
  /// The actuated joint of that name; throws baton::Error if there is none.
  const Joint& joint(std::string_view name) const;

  /// Links below the base, parents before children; index 0 is the base.
  int num_links() const { return static_cast<int>(links_.size()); }
  /// The name of link `index` (0 ≤ index < num_links()).
  const std::string& link_name(int index) const {
    return links_.at(static_cast<std::size_t>(index)).name;
  }
  /// Whether the model has a link of that name.
  bool has_link(std::string_view name) const;
  /// Index of a link's parent link, -1 for the base.
  int link_parent(int index) const { return links_.at(static_cast<std::size_t>(index)).parent; }
  /// The links from the base to `link` (both included), parents first; throws baton::Error if
  /// the model has no such link.
  std::vector<int> chain_to(std::string_view link) const;
  /// Index of a link; throws baton::Error if the model has no such link.
  int link_index(std::string_view name) const;

  /// Collision capsules of all links: each URDF `<cylinder>` collision is the core segment of a
  /// capsule, each `<sphere>` a capsule of zero length; boxes and meshes are not used.
  const std::vector<Capsule>& collision_capsules() const { return capsules_; }

  /// Lower position limits, dim q in column order [rad] or [m] (−inf: continuous).
  Eigen::VectorXd position_lower() const;
  /// Upper position limits, dim q in column order [rad] or [m] (+inf: continuous).
  Eigen::VectorXd position_upper() const;
  /// Velocity limits, dim q in column order [rad/s] or [m/s].
  Eigen::VectorXd velocity_limits() const;
  /// Acceleration limits, dim q in column order [rad/s²] or [m/s²].
  Eigen::VectorXd acceleration_limits() const;
  /// Jerk limits, dim q in column order [rad/s³] or [m/s³].
  Eigen::VectorXd jerk_limits() const;

  /// Poses of all links in {base} at configuration q (dim q); `poses` has num_links() entries,
  /// indexed like link_index(). No allocation.
  void forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                          std::span<expr::Frame> poses) const noexcept;
  /// Pose of one link in {base} at q (convenience; allocates).
  expr::Frame link_pose(std::string_view link, const Eigen::Ref<const Eigen::VectorXd>& q) const;

  /// The joint variables (one expression variable per actuated joint, column order).
  const std::vector<expr::ScalarExpr>& joint_variables() const { return variables_; }
  /// Pose of a link in {base} as an expression of the joint variables.
  expr::FrameExpr pose(std::string_view link) const;
  /// Pose in {base} of a tool frame fixed to a link (`offset`: tool frame in the link frame).
  expr::FrameExpr pose(std::string_view link, const expr::Frame& offset) const;
  /// Pose of `link` in the frame of `reference` (any two links of the model).
  expr::FrameExpr relative_pose(std::string_view link, std::string_view reference) const;

 private:
  struct Link {
    std::string name;
    int parent = -1;                    // index of the parent link, -1 for the base
    expr::Frame origin;                 // joint frame in the parent link frame
    JointType type = JointType::fixed;  // type of the joint from the parent
    expr::Vector3 axis = expr::Vector3::UnitZ();
    int column = -1;         // actuated joint column, -1 if fixed or locked
    int unit_axis = -1;      // 0, 1 or 2 if axis is ±x, ±y or ±z exactly, else -1 (fast FK path)
    double axis_sign = 1.0;  // the sign of that unit axis
  };

  std::string name_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<Capsule> capsules_;
  std::vector<expr::ScalarExpr> variables_;
  std::vector<expr::FrameExpr> link_poses_;
  std::optional<RobotDescription> description_;

  friend class ModelBuilder;
};

/// The shipped Panda's tool link: the grasp centre between the soft hand's fingers, {tf}
/// (docs/conventions.md), as its description (models/panda/panda_description.yaml) names it.
/// The simulated worlds and the skill take the tool from the model's description; this name is
/// for code written against the shipped Panda (its benchmarks, its examples).
inline constexpr std::string_view kPandaToolLink = "panda_grasp_centre";

/// The Panda's "ready" configuration q = [0, −π/4, 0, −3π/4, 0, π/2, π/4] [rad] (docs/panda.md):
/// the flange is at (0.3069, 0, 0.5903) m, pointing down.
Eigen::VectorXd panda_ready_configuration();

}  // namespace baton::model
