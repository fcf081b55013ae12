// The MJCF text of the physics world (docs/physics.md, "The model"), generated at setup from the
// URDF (the body tree, joint origins, axes and limits, the links' inertial elements) and the robot
// model's collision capsules, plus the hand's fingers, the F/T sensor, the rod, the person and
// the table.

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "baton/error.hpp"
#include "baton/sim/mujoco_world.hpp"
#include "mujoco_names.hpp"

namespace baton::sim {

namespace {

std::string num(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.9g", std::abs(v) < 1e-15 ? 0.0 : v);
  return text;
}

std::string vec(const Vector3& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

std::string quat(const Eigen::Quaterniond& q) {
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string pose_attributes(const urdf::Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return "pos=\"" + vec({pose.position.x, pose.position.y, pose.position.z}) + "\" quat=\"" +
         quat(q.normalized()) + "\"";
}

struct Writer {
  const model::RobotModel& model;
  const Scenario& scenario;
  const PhysicsParams& params;
  std::string hand_link;  // the description's hand and tool
  std::string tool_link;
  Frame tool_in_hand;
  double finger_x = 0.0;  // the fingers' line in {tf} [m]
  std::ostringstream out;
};

void emit_fingers(Writer& w, const std::string& indent) {
  // In {tf}: the fingers slide along y_tf (the closing direction), their capsules parallel to
  // z_tf (the rod's axis in the closed hand), just in front of the axis of a rod lying against
  // the palm, so that their squeeze presses the rod into the palm (a wrap, not a pinch that
  // pushes it out).
  const double travel = FingerGeometry::travel;
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? travel : -travel;
    const char* name = side == 0 ? kFingerA : kFingerB;
    w.out << indent << "<body name=\"" << name << "\" pos=\"" << num(w.finger_x) << " " << num(y)
          << " 0\">\n";
    w.out << indent << "  <inertial pos=\"0 0 0\" mass=\"" << num(FingerGeometry::mass)
          << "\" diaginertia=\"1e-5 1e-5 1e-5\"/>\n";
    w.out << indent << "  <joint name=\"" << name << "\" type=\"slide\" axis=\"0 "
          << (side == 0 ? "-1" : "1") << " 0\" limited=\"true\" range=\"0 " << num(travel)
          << "\" damping=\"" << num(FingerGeometry::damping) << "\"/>\n";
    w.out << indent << "  <geom name=\"" << name << "\" type=\"capsule\" fromto=\"0 0 "
          << num(-FingerGeometry::half_length) << " 0 0 " << num(FingerGeometry::half_length)
          << "\" size=\"" << num(FingerGeometry::radius)
          << "\" contype=\"1\" conaffinity=\"11\" condim=\"4\" rgba=\"0.15 0.15 0.17 1\"/>\n";
    w.out << indent << "</body>\n";
  }
}

void emit_link(Writer& w, const urdf::LinkConstSharedPtr& link, const std::string& indent) {
  const std::string& name = link->name;
  const HandParams& hand = w.scenario.hand;
  if (name == w.hand_link) {
    // The simulated soft hand's mass (the scenario's, fingers included), at its centre of mass.
    const double palm_mass = std::max(0.05, hand.mass - 2.0 * FingerGeometry::mass);
    const Vector3 com = w.tool_in_hand.R * hand.com + w.tool_in_hand.p;
    w.out << indent << "<inertial pos=\"" << vec(com) << "\" mass=\"" << num(palm_mass)
          << "\" diaginertia=\"1e-3 1e-3 1e-3\"/>\n";
    w.out << indent << "<site name=\"" << kWristSite << "\" pos=\"0 0 0\"/>\n";
  } else if (link->inertial && link->inertial->mass > 0.0) {
    const urdf::Inertial& in = *link->inertial;
    // The tensor in the link frame (fullinertia takes no orientation).
    const Eigen::Quaterniond r(in.origin.rotation.w, in.origin.rotation.x, in.origin.rotation.y,
                               in.origin.rotation.z);
    Matrix3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Matrix3 R = r.normalized().toRotationMatrix();
    I = R * I * R.transpose();
    const Vector3 c(in.origin.position.x, in.origin.position.y, in.origin.position.z);
    w.out << indent << "<inertial pos=\"" << vec(c) << "\" mass=\"" << num(in.mass)
          << "\" fullinertia=\"" << num(I(0, 0)) << " " << num(I(1, 1)) << " " << num(I(2, 2))
          << " " << num(I(0, 1)) << " " << num(I(0, 2)) << " " << num(I(1, 2)) << "\"/>\n";
  }
  // Every capsule is a geom but the fingers' envelope: the physics world's fingers are their own
  // geoms (emit_fingers), inside it.
  const auto& caps = w.model.collision_capsules();
  const bool envelope = name == w.model.description().fingers;
  for (std::size_t i = 0; i < caps.size(); ++i) {
    if (envelope || caps[i].link != name) continue;
    const bool sphere = (caps[i].b - caps[i].a).norm() < 1e-9;
    w.out << indent << "<geom name=\"" << capsule_geom_name(i) << "\" ";
    if (sphere) {
      w.out << "type=\"sphere\" pos=\"" << vec(caps[i].a) << "\"";
    } else {
      w.out << "type=\"capsule\" fromto=\"" << vec(caps[i].a) << " " << vec(caps[i].b) << "\"";
    }
    // The Panda's white links, its dark joints' links (every other one) and hand.
    const bool dark = name == w.hand_link || w.model.link_index(name) % 2 == 1;
    w.out << " size=\"" << num(caps[i].radius) << "\" contype=\"1\" conaffinity=\"11\" rgba=\""
          << (dark ? "0.35 0.36 0.4 1" : "0.92 0.92 0.94 1") << "\"/>\n";
  }
  if (name == w.tool_link) emit_fingers(w, indent);
  std::vector<urdf::JointSharedPtr> children = link->child_joints;
  std::sort(children.begin(), children.end(),
            [](const auto& a, const auto& b) { return a->name < b->name; });
  for (const urdf::JointSharedPtr& j : children) {
    urdf::LinkConstSharedPtr c;
    for (const auto& l : link->child_links) {
      if (l->name == j->child_link_name) c = l;
    }
    if (!c) continue;
    w.out << indent << "<body name=\"" << c->name << "\" "
          << pose_attributes(j->parent_to_joint_origin_transform) << ">\n";
    const bool actuated = j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS;
    if (actuated) {
      const Vector3 axis(j->axis.x, j->axis.y, j->axis.z);
      w.out << indent << "  <joint name=\"" << j->name << "\" type=\"hinge\" axis=\"" << vec(axis)
            << "\"";
      if (j->type == urdf::Joint::REVOLUTE && j->limits) {
        w.out << " limited=\"true\" range=\"" << num(j->limits->lower) << " "
              << num(j->limits->upper) << "\"";
      }
      w.out << " damping=\"" << num(w.params.joint_damping) << "\" frictionloss=\""
            << num(w.params.joint_friction) << "\" armature=\"" << num(w.params.joint_armature)
            << "\"/>\n";
    } else if (j->type != urdf::Joint::FIXED) {
      throw Error("mujoco world: joint '" + j->name +
                  "': only revolute, continuous and fixed joints are supported");
    }
    emit_link(w, c, indent + "  ");
    w.out << indent << "</body>\n";
  }
}

}  // namespace

std::string mujoco_model_xml(const std::filesystem::path& urdf_file, const model::RobotModel& model,
                             const Scenario& scenario, const PhysicsParams& params) {
  std::ifstream in(urdf_file);
  if (!in) throw Error(urdf_file.string() + ": cannot read the URDF");
  std::stringstream text;
  text << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr u = urdf::parseURDF(text.str());
  if (!u || !u->getRoot()) throw Error(urdf_file.string() + ": not a valid URDF");
  if (u->getRoot()->name != model.base_link()) {
    throw Error(urdf_file.string() + ": its root link '" + u->getRoot()->name +
                "' is not the model's base '" + model.base_link() + "'");
  }
  // The hand and the tool, the table's links and the pairs that never collide: the robot
  // description (docs/model.md), checked against the model when it was loaded.
  const model::RobotDescription& description = model.description();
  Writer w{model, scenario, params, description.hand, description.tool, {}, 0.0, {}};
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(model.num_joints());
  w.tool_in_hand = compose(inverse(model.link_pose(description.hand, q0)),
                           model.link_pose(description.tool, q0));
  w.finger_x = finger_x(model, scenario.rod.radius);

  const RodParams& rod = scenario.rod;
  const double h = scenario.dt / params.substeps;
  std::ostringstream& o = w.out;
  o << "<mujoco model=\"baton_handover\">\n";
  o << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  o << "  <option timestep=\"" << num(h)
    << "\" gravity=\"0 0 -9.81\" integrator=\"Euler\" cone=\"elliptic\" impratio=\"5\"/>\n";
  o << "  <size nconmax=\"200\" njmax=\"1000\" nstack=\"2000000\"/>\n";
  o << "  <default><geom friction=\"" << num(params.friction)
    << " 0.005 0.0001\" solref=\"0.004 1\" solimp=\"0.95 0.99 0.001\"/></default>\n";
  // What rendering needs (mujoco_render.hpp): the offscreen buffer, shadows, a floor texture.
  o << "  <visual><global offwidth=\"1280\" offheight=\"960\"/><quality shadowsize=\"2048\"/>"
       "<headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.3 0.3 0.3\"/></visual>\n";
  o << "  <asset><texture name=\"floor\" type=\"2d\" builtin=\"checker\" rgb1=\"0.78 0.74 0.66\" "
       "rgb2=\"0.7 0.66 0.58\" width=\"64\" height=\"64\"/><material name=\"floor\" "
       "texture=\"floor\" texrepeat=\"12 12\"/></asset>\n";
  o << "  <worldbody>\n";
  o << "    <light name=\"sun\" directional=\"true\" castshadow=\"true\" pos=\"0.6 -1 3\" "
       "dir=\"-0.1 0.35 -1\" diffuse=\"0.6 0.6 0.6\"/>\n";
  o << "    <geom name=\"" << kTable << "\" type=\"plane\" pos=\"0 0 "
    << num(scenario.world.table_height)
    << "\" size=\"3 3 0.05\" contype=\"1\" conaffinity=\"1\" material=\"floor\"/>\n";
  o << "    <body name=\"" << model.base_link() << "\" pos=\"0 0 0\">\n";
  emit_link(w, u->getRoot(), "      ");
  o << "    </body>\n";
  // The rod: a free body whose frame is {obj}; a capsule from its bottom to its top end.
  const double bottom = -rod.grasp_height + rod.radius;
  const double top = rod.length - rod.grasp_height - rod.radius;
  const double L = rod.length, r = rod.radius, m = rod.mass;
  const double ia = m * (3.0 * r * r + L * L) / 12.0, iz = 0.5 * m * r * r;
  o << "    <body name=\"" << kRod << "\" pos=\"0 0 1\">\n";
  o << "      <freejoint name=\"" << kRod << "\"/>\n";
  o << "      <inertial pos=\"0 0 " << num(rod.com() - rod.grasp_height) << "\" mass=\"" << num(m)
    << "\" diaginertia=\"" << num(ia) << " " << num(ia) << " " << num(iz) << "\"/>\n";
  o << "      <geom name=\"" << kRod << "\" type=\"capsule\" fromto=\"0 0 " << num(bottom)
    << " 0 0 " << num(std::max(top, bottom + 1e-4)) << "\" size=\"" << num(r)
    << "\" contype=\"9\" conaffinity=\"1\" condim=\"4\" rgba=\"0.9 0.5 0.1 1\"/>\n";
  o << "    </body>\n";
  // Collision bits: the robot (and fingers) contype 1, conaffinity 1|2|8; the table 1, 1; the
  // rod contype 1|8 (the table and the robot), conaffinity 1 — the world turns its bit 1 off
  // while the person holds it below the table's plane (mujoco_world.cpp); the person 2, 0.
  // The person's body capsules: mocap bodies colliding with the robot only (contype 2).
  for (std::size_t b = 0; b < kBodyParts; ++b) {
    const std::string part = person_geom_name(b);
    o << "    <body name=\"" << part << "\" mocap=\"true\" pos=\"0 0 -5\">\n";
    // Skin for the hand and the head, a blue shirt for the rest.
    const auto bp = static_cast<BodyPart>(b);
    const bool skin = bp == BodyPart::hand || bp == BodyPart::head;
    o << "      <geom name=\"" << part
      << "\" type=\"capsule\" size=\"0.05 0.1\" contype=\"2\" conaffinity=\"0\" rgba=\""
      << (skin ? "0.93 0.74 0.6 1" : "0.25 0.45 0.75 1") << "\"/>\n";
    o << "    </body>\n";
  }
  o << "  </worldbody>\n";
  // Contacts: the base and the description's on_table links stand on the table; its
  // never_collide pairs (adjacent links, and pairs whose coarse capsules overlap where the real
  // links never touch) do not collide, and the fingers touch neither the hand nor the links that
  // never collide with it.
  o << "  <contact>\n";
  std::vector<std::string> on_world{model.base_link()};
  for (const std::string& link : description.on_table) {
    if (std::find(on_world.begin(), on_world.end(), link) == on_world.end()) {
      on_world.push_back(link);
    }
  }
  for (const std::string& link : on_world) {
    o << "    <exclude body1=\"world\" body2=\"" << link << "\"/>\n";
  }
  for (const auto& [a, b] : description.never_collide) {
    o << "    <exclude body1=\"" << a << "\" body2=\"" << b << "\"/>\n";
  }
  for (const char* f : {kFingerA, kFingerB}) {
    o << "    <exclude body1=\"" << f << "\" body2=\"" << description.hand << "\"/>\n";
    for (const auto& [a, b] : description.never_collide) {
      if (a == description.hand || b == description.hand) {
        o << "    <exclude body1=\"" << f << "\" body2=\"" << (a == description.hand ? b : a)
          << "\"/>\n";
      }
    }
  }
  o << "    <exclude body1=\"" << kFingerA << "\" body2=\"" << kFingerB << "\"/>\n";
  o << "  </contact>\n";
  // One actuator: the first finger follows the closure, the second is coupled to it. The gain
  // squeezes a rod of this radius with params.finger_force per finger (the actuator's force is
  // shared by both fingers through the coupling).
  const double stop = FingerGeometry::travel - rod.radius - FingerGeometry::radius;
  const double kp = 2.0 * params.finger_force / std::max(1e-3, FingerGeometry::travel - stop);
  o << "  <equality><joint joint1=\"" << kFingerB << "\" joint2=\"" << kFingerA
    << "\" polycoef=\"0 1 0 0 0\"/></equality>\n";
  o << "  <actuator><position name=\"" << kHandActuator << "\" joint=\"" << kFingerA << "\" kp=\""
    << num(kp) << "\" ctrllimited=\"true\" ctrlrange=\"0 " << num(FingerGeometry::travel)
    << "\"/></actuator>\n";
  o << "  <sensor><force name=\"wrist_force\" site=\"" << kWristSite
    << "\"/><torque name=\"wrist_torque\" site=\"" << kWristSite << "\"/></sensor>\n";
  o << "</mujoco>\n";
  return o.str();
}

}  // namespace baton::sim
