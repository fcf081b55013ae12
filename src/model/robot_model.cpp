#include "baton/model/robot_model.hpp"

#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>

#include "baton/error.hpp"
#include "common/yaml_check.hpp"

namespace baton::model {
namespace {

// The deepest chain a model may have [links from the base]: a link's pose expression nests one
// product per link, and the expression compiler recurses through it (a 20000-link chain overflowed
// the default 8 MiB stack; 5000 compiled in 5 s and 760 MB).
constexpr int kMaxChainDepth = 1000;

// Magnitudes a robot can mean (docs/model.md, "Ranges"): beyond them the joint-limit box and the
// QP's data lose all precision or overflow. Lengths: joint origins, collision capsules [m].
constexpr double kMaxLength = 1e3;        // [m]
constexpr double kMaxPosition = 1e3;      // |position limit| [rad] or [m]
constexpr double kMaxVelocity = 1e3;      // [rad/s] or [m/s]
constexpr double kMaxAcceleration = 1e5;  // [rad/s²] or [m/s²]
constexpr double kMaxJerk = 1e8;          // [rad/s³] or [m/s³]

std::string shown(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

using expr::Frame;
using expr::Matrix3;
using expr::Vector3;

// Collects what urdfdom reports through console_bridge while one document is parsed, so that the
// reason for a rejected URDF reaches the error message instead of the terminal.
class CapturingHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

std::string read_file(const std::filesystem::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(std::string("cannot read ") + what + " '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

urdf::ModelInterfaceSharedPtr parse_urdf(std::string_view xml, std::string_view source) {
  static std::mutex console_mutex;  // console_bridge's handler is process-global
  std::lock_guard lock(console_mutex);
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(std::string(xml));
  } catch (const std::exception& e) {
    handler.messages += (handler.messages.empty() ? "" : "; ") + std::string(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw Error(std::string(source) + ": not a valid URDF" +
                (handler.messages.empty() ? std::string() : ": " + handler.messages));
  }
  return model;
}

Frame to_frame(const urdf::Pose& pose) {
  Frame f;
  f.p = Vector3(pose.position.x, pose.position.y, pose.position.z);
  f.R = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
            .normalized()
            .toRotationMatrix();
  return f;
}

Frame compose(const Frame& a, const Frame& b) {
  Frame c;
  c.R = a.R * b.R;
  c.p = a.p + a.R * b.p;
  return c;
}

bool finite(const Vector3& v) {
  return v.allFinite();
}

// Reads `joints: {name: {acceleration: A, jerk: J}}` into the actuated joints' limits.
// Joints of the URDF that are not actuated in this model (locked, or outside the chain) may have
// entries; they are ignored. Names that are no joint of the URDF are errors.
void apply_limits(std::vector<Joint>& joints, const urdf::ModelInterface& urdf,
                  std::string_view yaml_text, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw Error(std::string(source) + ": not valid YAML: " + e.what());
  }
  common::check_yaml(root, source);
  if (!root.IsMap()) throw Error(std::string(source) + ": expected a mapping with key 'joints'");
  for (const auto& entry : root) {
    const auto key = entry.first.as<std::string>();
    if (key != "joints" && key != "robot") {
      throw Error(std::string(source) + ": unknown key '" + key + "' (expected 'robot', 'joints')");
    }
  }
  const YAML::Node table = root["joints"];
  if (!table || !table.IsMap()) throw Error(std::string(source) + ": missing mapping 'joints'");

  std::vector<bool> seen(joints.size(), false);
  for (const auto& entry : table) {
    const auto joint_name = entry.first.as<std::string>();
    const auto it = std::find_if(joints.begin(), joints.end(),
                                 [&](const Joint& j) { return j.name == joint_name; });
    if (it == joints.end()) {
      if (urdf.getJoint(joint_name)) continue;
      throw Error(std::string(source) + ": joint '" + joint_name + "' is not a joint of robot '" +
                  urdf.getName() + "'");
    }
    if (!entry.second.IsMap()) {
      throw Error(std::string(source) + ": joint '" + joint_name +
                  "': expected {acceleration: A, jerk: J}");
    }
    for (const auto& field : entry.second) {
      const auto field_name = field.first.as<std::string>();
      if (field_name != "acceleration" && field_name != "jerk") {
        throw Error(std::string(source) + ": joint '" + joint_name + "': unknown key '" +
                    field_name + "' (expected 'acceleration', 'jerk')");
      }
    }
    const auto read = [&](const char* field) {
      const YAML::Node node = entry.second[field];
      if (!node) {
        throw Error(std::string(source) + ": joint '" + joint_name + "': missing '" + field + "'");
      }
      double value = 0.0;
      try {
        value = node.as<double>();
      } catch (const YAML::Exception&) {
        throw Error(std::string(source) + ": joint '" + joint_name + "': '" + field +
                    "' is not a number");
      }
      const double most = std::string_view(field) == "acceleration" ? kMaxAcceleration : kMaxJerk;
      if (!std::isfinite(value) || value <= 0.0 || value > most) {
        throw Error(std::string(source) + ": joint '" + joint_name + "': '" + field +
                    "' must be in (0, " + shown(most) + "] (got " + shown(value) + ")");
      }
      return value;
    };
    it->limits.acceleration = read("acceleration");
    it->limits.jerk = read("jerk");
    seen[static_cast<std::size_t>(it - joints.begin())] = true;
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (!seen[i]) {
      throw Error(std::string(source) + ": no acceleration and jerk limits for joint '" +
                  joints[i].name + "'");
    }
  }
}

}  // namespace

// Builds a RobotModel from a parsed URDF: the link tree below the base, the actuated joints, the
// capsules and the pose expressions.
class ModelBuilder {
 public:
  static RobotModel build(const urdf::ModelInterface& urdf, std::string_view limits_yaml,
                          const LoadOptions& options, std::string_view source,
                          std::string_view limits_source) {
    RobotModel model;
    model.name_ = urdf.getName();
    const std::string base = options.base.empty() ? urdf.getRoot()->name : options.base;
    const urdf::LinkConstSharedPtr base_link = urdf.getLink(base);
    if (!base_link) throw Error(std::string(source) + ": base link '" + base + "' not found");

    std::vector<std::string> chain_joints;  // joints on the base-to-tip path, if a tip is given
    if (!options.tip.empty()) {
      urdf::LinkConstSharedPtr link = urdf.getLink(options.tip);
      if (!link) throw Error(std::string(source) + ": tip link '" + options.tip + "' not found");
      while (link && link->name != base) {
        if (!link->parent_joint) {
          throw Error(std::string(source) + ": tip link '" + options.tip +
                      "' is not below base link '" + base + "'");
        }
        chain_joints.push_back(link->parent_joint->name);
        link = link->getParent();
      }
    }

    add_links(model, *base_link, options.tip.empty(), chain_joints, source);

    apply_limits(model.joints_, urdf, limits_yaml, limits_source);

    // Pose expressions: T_link = T_parent · Origin · Motion(q), built once and shared, so that
    // every expression of the model reuses the same prefix nodes.
    for (const Joint& joint : model.joints_) {
      model.variables_.push_back(expr::variable(joint.name, expr::VariableKind::joint));
    }
    model.link_poses_.reserve(model.links_.size());
    std::vector<int> depth;  // links from the base; parents come before their children
    depth.reserve(model.links_.size());
    for (const auto& link : model.links_) {
      if (link.parent < 0) {
        model.link_poses_.push_back(expr::constant(Frame{}));
        depth.push_back(0);
        continue;
      }
      depth.push_back(depth[static_cast<std::size_t>(link.parent)] + 1);
      if (depth.back() > kMaxChainDepth) {
        throw Error(std::string(source) + ": link '" + link.name + "' is more than " +
                    std::to_string(kMaxChainDepth) +
                    " links from the base; baton supports chains up to that depth (their pose "
                    "expressions are compiled recursively)");
      }
      expr::FrameExpr pose =
          model.link_poses_[static_cast<std::size_t>(link.parent)] * expr::constant(link.origin);
      if (link.column >= 0) {
        const expr::ScalarExpr& q = model.variables_[static_cast<std::size_t>(link.column)];
        if (link.type == JointType::prismatic) {
          pose = pose * expr::translate(link.axis, q);
        } else {
          pose = pose * expr::frame(expr::rot_axis(link.axis, q));
        }
      }
      model.link_poses_.push_back(pose);
    }
    return model;
  }

 private:
  // The link tree below `base` in depth-first order (children by joint name), with an explicit
  // stack: a chain of any length builds without deep recursion.
  static void add_links(RobotModel& model, const urdf::Link& base, bool all_actuated,
                        const std::vector<std::string>& chain_joints, std::string_view source) {
    struct Pending {
      const urdf::Link* link;
      int parent;
      const urdf::Joint* joint;
    };
    std::vector<Pending> stack{{&base, -1, nullptr}};
    while (!stack.empty()) {
      const Pending next = stack.back();
      stack.pop_back();
      const int index =
          add_link(model, *next.link, next.parent, next.joint, all_actuated, chain_joints, source);
      std::vector<urdf::JointSharedPtr> children = next.link->child_joints;
      // Reverse name order on the stack: the first child by name is built next.
      std::sort(children.begin(), children.end(),
                [](const auto& a, const auto& b) { return a->name > b->name; });
      for (const auto& child_joint : children) {
        const auto child =
            std::find_if(next.link->child_links.begin(), next.link->child_links.end(),
                         [&](const auto& l) { return l->name == child_joint->child_link_name; });
        if (child == next.link->child_links.end()) continue;
        stack.push_back({child->get(), index, child_joint.get()});
      }
    }
  }

  // Appends one link (and its joint, if actuated, and its capsules); returns its index.
  static int add_link(RobotModel& model, const urdf::Link& link, int parent,
                      const urdf::Joint* joint, bool all_actuated,
                      const std::vector<std::string>& chain_joints, std::string_view source) {
    RobotModel::Link entry;
    entry.name = link.name;
    entry.parent = parent;
    if (joint) {
      entry.origin = to_frame(joint->parent_to_joint_origin_transform);
      if (!entry.origin.p.allFinite() || !entry.origin.R.allFinite()) {
        throw Error(std::string(source) + ": joint '" + joint->name + "': origin is not finite");
      }
      // The largest coordinate, not the norm: the norm of (0, 0, 1e300) overflows.
      const double offset = entry.origin.p.lpNorm<Eigen::Infinity>();
      if (offset > kMaxLength) {
        throw Error(std::string(source) + ": joint '" + joint->name + "': origin " + shown(offset) +
                    " m from its parent along an axis, beyond " + shown(kMaxLength) + " m");
      }
      const bool on_chain = all_actuated || std::find(chain_joints.begin(), chain_joints.end(),
                                                      joint->name) != chain_joints.end();
      switch (joint->type) {
        case urdf::Joint::REVOLUTE:
          entry.type = JointType::revolute;
          break;
        case urdf::Joint::CONTINUOUS:
          entry.type = JointType::continuous;
          break;
        case urdf::Joint::PRISMATIC:
          entry.type = JointType::prismatic;
          break;
        case urdf::Joint::FIXED:
          entry.type = JointType::fixed;
          break;
        default:
          throw Error(std::string(source) + ": joint '" + joint->name +
                      "': type not supported (revolute, continuous, prismatic, fixed)");
      }
      if (entry.type != JointType::fixed && on_chain) {
        entry.axis = Vector3(joint->axis.x, joint->axis.y, joint->axis.z);
        const double norm = entry.axis.norm();
        if (!finite(entry.axis) || norm < 1e-9) {
          throw Error(std::string(source) + ": joint '" + joint->name + "': axis is zero");
        }
        entry.axis /= norm;
        for (int k = 0; k < 3; ++k) {
          if (std::abs(entry.axis[k]) == 1.0) {
            entry.unit_axis = k;
            entry.axis_sign = entry.axis[k];
          }
        }
        entry.column = static_cast<int>(model.joints_.size());
        model.joints_.push_back(make_joint(*joint, entry, source));
      }
    }
    const int index = static_cast<int>(model.links_.size());
    model.links_.push_back(entry);

    for (const auto& collision : link.collision_array) {
      if (!collision || !collision->geometry) continue;
      const Frame origin = to_frame(collision->origin);
      Capsule capsule;
      capsule.link = link.name;
      if (collision->geometry->type == urdf::Geometry::CYLINDER) {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision->geometry);
        capsule.a = origin.p - 0.5 * cylinder.length * origin.R.col(2);
        capsule.b = origin.p + 0.5 * cylinder.length * origin.R.col(2);
        capsule.radius = cylinder.radius;
      } else if (collision->geometry->type == urdf::Geometry::SPHERE) {
        capsule.a = capsule.b = origin.p;
        capsule.radius = static_cast<const urdf::Sphere&>(*collision->geometry).radius;
      } else {
        continue;
      }
      if (!(capsule.radius > 0.0) || !finite(capsule.a) || !finite(capsule.b)) {
        throw Error(std::string(source) + ": link '" + link.name +
                    "': collision geometry has a non-positive or non-finite size");
      }
      if (capsule.radius > kMaxLength || capsule.a.lpNorm<Eigen::Infinity>() > kMaxLength ||
          capsule.b.lpNorm<Eigen::Infinity>() > kMaxLength) {
        throw Error(std::string(source) + ": link '" + link.name +
                    "': collision geometry reaches beyond " + shown(kMaxLength) +
                    " m from the link's frame");
      }
      model.capsules_.push_back(capsule);
    }

    return index;
  }

  static Joint make_joint(const urdf::Joint& joint, const RobotModel::Link& link,
                          std::string_view source) {
    Joint j;
    j.name = joint.name;
    j.type = link.type;
    j.parent_link = joint.parent_link_name;
    j.child_link = joint.child_link_name;
    j.origin = link.origin;
    j.axis = link.axis;
    j.index = link.column;
    const std::string where = std::string(source) + ": joint '" + joint.name + "': ";
    if (!joint.limits) throw Error(where + "no <limit> element");
    const double velocity = joint.limits->velocity;
    if (!std::isfinite(velocity) || velocity <= 0.0 || velocity > kMaxVelocity) {
      throw Error(where + "velocity limit must be in (0, " + shown(kMaxVelocity) +
                  "] (URDF <limit velocity=...>, got " + shown(velocity) + ")");
    }
    j.limits.velocity = velocity;
    if (j.type != JointType::continuous) {
      const double lower = joint.limits->lower;
      const double upper = joint.limits->upper;
      if (!std::isfinite(lower) || !std::isfinite(upper) || lower >= upper ||
          std::abs(lower) > kMaxPosition || std::abs(upper) > kMaxPosition) {
        throw Error(where + "position limits must be within ±" + shown(kMaxPosition) +
                    " with lower < upper (got " + shown(lower) + ", " + shown(upper) + ")");
      }
      j.limits.lower = lower;
      j.limits.upper = upper;
    }
    return j;
  }
};

RobotModel RobotModel::load(const std::filesystem::path& urdf_file,
                            const std::filesystem::path& limits_file, const LoadOptions& options) {
  const std::string xml = read_file(urdf_file, "URDF file");
  const std::string yaml = read_file(limits_file, "limits file");
  const auto urdf = parse_urdf(xml, urdf_file.string());
  RobotModel model =
      ModelBuilder::build(*urdf, yaml, options, urdf_file.string(), limits_file.string());
  if (!options.description.empty()) {
    model.description_ = RobotDescription::load(options.description, model);
  }
  return model;
}

RobotModel RobotModel::from_strings(std::string_view urdf_xml, std::string_view limits_yaml,
                                    const LoadOptions& options, std::string_view source,
                                    std::string_view description_yaml) {
  const auto urdf = parse_urdf(urdf_xml, source);
  RobotModel model =
      ModelBuilder::build(*urdf, limits_yaml, options, source, std::string(source) + " (limits)");
  if (!description_yaml.empty()) {
    model.description_ =
        RobotDescription::parse(description_yaml, model, std::string(source) + " (description)");
  }
  return model;
}

RobotModel RobotModel::panda(const std::filesystem::path& models_dir) {
  const std::filesystem::path dir = models_dir / "panda";
  LoadOptions options;
  options.description = dir / "panda_description.yaml";
  return load(dir / "panda.urdf", dir / "panda_limits.yaml", options);
}

const RobotDescription& RobotModel::description() const {
  if (!description_) {
    throw Error("robot '" + name_ +
                "' has no robot description (its flange, hand and tool links, collision pairs "
                "and ready configuration: LoadOptions::description, docs/model.md)");
  }
  return *description_;
}

void RobotModel::set_description(RobotDescription description) {
  description.validate(*this, "robot description");
  description_ = std::move(description);
}

const Joint& RobotModel::joint(std::string_view name) const {
  for (const Joint& j : joints_) {
    if (j.name == name) return j;
  }
  throw Error("robot '" + name_ + "' has no actuated joint '" + std::string(name) + "'");
}

bool RobotModel::has_link(std::string_view name) const {
  return std::any_of(links_.begin(), links_.end(), [&](const Link& l) { return l.name == name; });
}

std::vector<int> RobotModel::chain_to(std::string_view link) const {
  std::vector<int> chain;
  for (int i = link_index(link); i >= 0; i = links_[static_cast<std::size_t>(i)].parent) {
    chain.push_back(i);
  }
  std::reverse(chain.begin(), chain.end());
  return chain;
}

int RobotModel::link_index(std::string_view name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  throw Error("robot '" + name_ + "' has no link '" + std::string(name) + "' below base '" +
              base_link() + "'");
}

namespace {
template <typename Get>
Eigen::VectorXd collect(const std::vector<Joint>& joints, Get get) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(joints.size()));
  for (std::size_t i = 0; i < joints.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = get(joints[i].limits);
  return v;
}
}  // namespace

Eigen::VectorXd RobotModel::position_lower() const {
  return collect(joints_, [](const JointLimits& l) { return l.lower; });
}
Eigen::VectorXd RobotModel::position_upper() const {
  return collect(joints_, [](const JointLimits& l) { return l.upper; });
}
Eigen::VectorXd RobotModel::velocity_limits() const {
  return collect(joints_, [](const JointLimits& l) { return l.velocity; });
}
Eigen::VectorXd RobotModel::acceleration_limits() const {
  return collect(joints_, [](const JointLimits& l) { return l.acceleration; });
}
Eigen::VectorXd RobotModel::jerk_limits() const {
  return collect(joints_, [](const JointLimits& l) { return l.jerk; });
}

void RobotModel::forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                    std::span<Frame> poses) const noexcept {
  const std::size_t n = std::min(poses.size(), links_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const Link& link = links_[i];
    if (link.parent < 0) {
      poses[i] = Frame{};
      continue;
    }
    Frame pose = compose(poses[static_cast<std::size_t>(link.parent)], link.origin);
    if (link.column >= 0) {
      const double value = q[link.column];
      if (link.type == JointType::prismatic) {
        pose.p += pose.R * (link.axis * value);
      } else if (link.unit_axis >= 0) {
        // R·Rot(±e_k, q): the other two columns turn in their plane, column k stays.
        const int k = link.unit_axis;
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const double c = std::cos(value), s = link.axis_sign * std::sin(value);
        const Vector3 ca = pose.R.col(a), cb = pose.R.col(b);
        pose.R.col(a) = c * ca + s * cb;
        pose.R.col(b) = c * cb - s * ca;
      } else {
        pose.R = pose.R * Eigen::AngleAxisd(value, link.axis).toRotationMatrix();
      }
    }
    poses[i] = pose;
  }
}

Frame RobotModel::link_pose(std::string_view link,
                            const Eigen::Ref<const Eigen::VectorXd>& q) const {
  if (q.size() != num_joints()) {
    throw Error("link_pose: q has " + std::to_string(q.size()) + " entries, the model " +
                std::to_string(num_joints()) + " joints");
  }
  std::vector<Frame> poses(links_.size());
  forward_kinematics(q, poses);
  return poses[static_cast<std::size_t>(link_index(link))];
}

expr::FrameExpr RobotModel::pose(std::string_view link) const {
  return link_poses_[static_cast<std::size_t>(link_index(link))];
}

expr::FrameExpr RobotModel::pose(std::string_view link, const Frame& offset) const {
  return pose(link) * expr::constant(offset);
}

expr::FrameExpr RobotModel::relative_pose(std::string_view link, std::string_view reference) const {
  return expr::inverse(pose(reference)) * pose(link);
}

Eigen::VectorXd panda_ready_configuration() {
  constexpr double pi = std::numbers::pi;
  Eigen::VectorXd q(7);
  q << 0.0, -pi / 4, 0.0, -3 * pi / 4, 0.0, pi / 2, pi / 4;
  return q;
}

}  // namespace baton::model
