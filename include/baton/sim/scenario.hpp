#pragma once
// A simulated trial's parameters: the person, the rod, the hand, the contact, the sensors, the seed
// and the time limit. Loaded from YAML (docs/sim.md lists every key); defaults are
// docs/conventions.md §5.1. SI units throughout: [m], [rad], [s], [N], [N·m], [kg].

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "baton/expr/types.hpp"

namespace baton::sim {

/// What the simulated person does in a stage.
enum class HumanRole {
  giver,    ///< offers the rod to the robot (human-to-robot)
  receiver  ///< takes the rod the robot presents (robot-to-human)
};

class MotionRecording;

/// The rod (a cylinder). Its frame {obj} is on the axis at the robot's grasp height, z = the axis
/// (pointing from the bottom end to the top, where the tracker sits).
struct RodParams {
  double radius = 0.02;        ///< [m]
  double length = 0.25;        ///< [m]
  double mass = 0.2;           ///< [kg]
  double grasp_height = 0.16;  ///< {obj} origin above the bottom end [m]
  double grip_height = 0.045;  ///< the person's hand centre above the bottom end [m]
  /// Centre of mass above the bottom end [m]; < 0: at {obj} (grasp_height).
  double com_height = -1.0;
  /// The centre of mass above the bottom end [m].
  double com() const noexcept { return com_height < 0.0 ? grasp_height : com_height; }
};

/// Which world a trial runs in (docs/physics.md): the kinematic one or the MuJoCo physics one.
enum class WorldKind { kinematic, mujoco };
/// "kinematic" or "mujoco".
std::string_view to_string(WorldKind kind) noexcept;
/// "kinematic" or "mujoco"; nullopt for anything else.
std::optional<WorldKind> world_kind_from_string(std::string_view name) noexcept;

/// The world around the robot: a table plane the robot's base stands on. In a scenario file
/// `world: {kind: mujoco, table_height: 0}`, or `world: mujoco` for the kind alone.
struct WorldParams {
  WorldKind kind = WorldKind::kinematic;  ///< the world a program builds for it (`--world` rules)
  double table_height = 0.0;  ///< the table's top in {w} [m]; robot links below it collide
};

/// The hand the person offers or takes the rod with.
enum class Handedness {
  right,  ///< the right hand
  left    ///< the left hand
};

/// The one-actuator soft hand.
struct HandParams {
  double closing_time = 1.0;      ///< open → closed [s]
  double opening_time = 1.0;      ///< closed → open [s]
  double release_progress = 0.8;  ///< while opening, the rod is let go below this closure (0..1]
  double mass = 0.5;              ///< [kg]
  expr::Vector3 com = expr::Vector3(-0.05, 0.0, 0.0);  ///< hand's centre of mass in {tf} [m]
  double capture_radius = 0.02;  ///< rod axis within this distance of the {tf} origin [m]
  double capture_angle = 25.0 * std::numbers::pi / 180.0;  ///< rod axis vs z_tf [rad]
};

/// Palm–rod compliant contact.
struct ContactParams {
  double stiffness = 5000.0;       ///< [N/m] on penetration into the palm
  double palm_half_width = 0.045;  ///< |y_tf| extent of the palm region [m]
  double palm_half_length = 0.06;  ///< |z_tf| extent of the palm region [m]
  double palm_depth = 0.05;        ///< rod axis up to this far behind the palm face counts [m]
};

/// A scheduled tracker dropout.
struct Dropout {
  double start = 0.0;     ///< [s]
  double duration = 0.0;  ///< [s]
};

/// The object tracker (a motion-capture system seeing the rod's top end): rate, latency, noise,
/// dropouts, occlusion and calibration error.
struct TrackerParams {
  double rate = 250.0;             ///< [Hz]
  double latency = 0.022;          ///< [s]
  double position_noise = 1.5e-4;  ///< σ per axis [m]
  double angle_noise = 1.745e-4;   ///< σ per axis of a rotation vector [rad] (0.01°)
  double dropout_rate = 0.02;      ///< random dropouts per second
  double dropout_duration = 0.3;   ///< [s]
  double jump_position = 0.003;    ///< σ per axis of the offset jump at re-acquisition [m]
  double jump_angle = 0.0087;      ///< σ per axis of the rotation jump at re-acquisition [rad]
  std::vector<Dropout> dropouts;   ///< scheduled dropouts (in addition to the random ones)
  /// Latency jitter: each sample is delivered latency ± up to this [s] (uniform, whole steps).
  double latency_jitter = 0.003;
  /// Where the tracker (a base station) sees from, {w} [m]: 2 m in front of the robot at a
  /// standing person's head height (1.7 m above the floor, the base on a 0.7 m table).
  expr::Vector3 position = expr::Vector3(2.0, 0.0, 1.0);
  /// The rod is lost while a robot link's capsule crosses the line of sight from `position` to
  /// the rod's tracked (top) end.
  bool occlusion = true;
  /// Calibration error of the tracker-to-robot transform: measured poses are turned by the
  /// rotation vector `calibration_rotation` [rad] about `calibration_centre` ({w}, the centre of
  /// the points a calibration registers) and shifted by `calibration_position` [m], {w}.
  expr::Vector3 calibration_position = expr::Vector3::Zero();       ///< shift, {w} [m]
  expr::Vector3 calibration_rotation = expr::Vector3::Zero();       ///< rotation vector, {w} [rad]
  expr::Vector3 calibration_centre = expr::Vector3(0.5, 0.0, 0.4);  ///< its centre, {w} [m]
};

/// The frame the wrench bias is fixed in: the sensor's (it turns with the flange, as on a robot)
/// or {w} (the earlier friendly world's model, kept to reproduce earlier results).
enum class BiasFrame {
  sensor,  ///< fixed in the sensor frame (turns with the flange)
  world    ///< fixed in {w}
};

/// The wrist's force/torque sensor: bias, drift, noise, a model error of the robot's dynamics,
/// and the inertial load of the hand and the held rod.
struct WrenchParams {
  double bias_force = 2.0;            ///< magnitude of the initial force bias [N] (random dir.)
  double bias_moment = 0.5;           ///< magnitude of the initial moment bias [N·m]
  double drift_force = 0.5;           ///< stationary σ of the bias drift per axis [N]
  double drift_moment = 0.1;          ///< stationary σ of the moment drift per axis [N·m]
  double drift_time_constant = 30.0;  ///< correlation time of the drift [s]
  double force_noise = 0.5;           ///< white noise σ per axis [N]
  double moment_noise = 0.05;         ///< white noise σ per axis [N·m]
  /// Model error of the robot's dynamics when moving, as force in {w}: this effective mass times
  /// the hand's acceleration [kg] ...
  double model_error_mass = 0.0;
  /// ... plus this damping times the hand's velocity [N·s/m] (unmodelled friction).
  double model_error_damping = 0.0;
  BiasFrame bias_frame = BiasFrame::sensor;  ///< the frame the bias is fixed in
  /// The hand's and the held rod's inertial force and moment in the wrench (true and measured);
  /// false: their weight only (the earlier friendly world's quasi-static model).
  bool inertia = true;
};

/// The simulated person (giver or receiver).
struct HumanParams {
  /// giver: the person starts holding the rod; receiver: the rod starts in the robot's closed
  /// hand with {obj} = {tf}.
  HumanRole role = HumanRole::giver;
  double start_time = 0.5;  ///< the reach starts (giver) / may start (receiver) [s]
  /// Where the person's hand (as the rod's {obj} for the giver) starts and withdraws to, {w}.
  expr::Vector3 start_position = expr::Vector3(0.95, 0.05, 0.15);
  /// The giver's offer: {obj} position in {w} and orientation.
  expr::Vector3 offer_position = expr::Vector3(0.55, 0.0, 0.40);
  expr::Matrix3 offer_orientation = expr::Matrix3::Identity();  ///< {obj} at the offer, in {w}
  double reach_duration = 0.8;                                  ///< minimum-jerk [s]
  double withdraw_duration = 0.8;                               ///< [s]
  double stiffness = 400.0;            ///< arm stiffness holding the rod [N/m]
  double reaction_delay = 0.15;        ///< [s]
  double release_load_fraction = 0.3;  ///< releases when carrying below this share of m g
  double release_confirm_time = 0.05;  ///< ... sustained this long (then the reaction delay) [s]
  bool hold_forever = false;           ///< never releases (the giver keeps holding)
  /// Giver: while the robot's hand holds the rod, the share of the weight the person supports
  /// falls towards the share they feel carrying, with this time constant: a giver who feels the
  /// robot take some of the weight lets it have it (docs/sim.md, "A giver whose support yields").
  /// Yielding is not letting go: the grip stays closed (a person who never lets go may still
  /// yield the weight). 0: the support stays the whole weight until the grip opens [s].
  double support_yield_time = 0.0;
  /// The grip opens over this time once the person lets go, carrying a decreasing share of the
  /// load and the arm spring (0: at once) [s].
  double release_duration = 0.0;
  /// Lets go at this time whatever the robot does (< 0: never) [s].
  double let_go_time = -1.0;
  /// Keeps holding at least this long after the load first dropped to the release share [s].
  double hold_time = 0.0;
  /// Pauses the reach at this time (< 0: never) for hesitation_duration [s].
  double hesitation_time = -1.0;
  double hesitation_duration = 0.0;  ///< [s]
  /// Withdraws with the rod (before the robot holds it) when the robot's hand comes within this
  /// distance of the person's hand [m] (0: never) ...
  double withdraw_if_closer_than = 0.0;
  double withdraw_if_faster_than = 0.0;  ///< ... at more than this tool speed [m/s]
  /// Where the person stands: the point under the hips, {w} x and y [m]. Without it, on the ray
  /// from the base's axis through the offer, stand_distance beyond the offer.
  bool has_stand_position = false;
  expr::Vector3 stand_position = expr::Vector3::Zero();  ///< z unused
  double stand_distance = 0.45;                          ///< [m]
  Handedness handedness = Handedness::right;             ///< the hand holding the rod
  double tremor_frequency = 8.0;                         ///< [Hz]
  double tremor_amplitude = 5e-5;                        ///< [m]
  double drift_amplitude = 0.002;                        ///< slow drift while holding [m]
  double drift_period = 10.0;                            ///< [s]
  double intent_break_time = -1.0;  ///< withdraw (with the rod) at this time; < 0: never [s]
  double reoffer_time = -1.0;       ///< reach again at this time; < 0: never [s]
  expr::Vector3 reoffer_position = expr::Vector3(0.55, 0.0, 0.40);  ///< {obj} position, {w} [m]
  expr::Matrix3 reoffer_orientation = expr::Matrix3::Identity();    ///< {obj} in {w}
  /// Body (capsules at the proportions of a 1.75 m adult; docs/sim.md): the elbow from the
  /// shoulder and the hand with a two-link arm, elbow down.
  double forearm_length = 0.33;     ///< elbow to the grip point [m]
  double upper_arm_length = 0.325;  ///< shoulder to elbow [m]
  double hand_radius = 0.04;        ///< radius of the hand capsule [m]
  // Receiver.
  double grasp_time = 0.2;        ///< from the hand at the rod to holding it [s]
  double grasp_tolerance = 0.02;  ///< the hand is "there" within this distance [m]
  double pull_rate = 30.0;        ///< pull force increase [N/s]
  double pull_max = 40.0;         ///< [N]
  double still_speed = 0.05;      ///< the rod counts as presented below this speed [m/s]
  double still_time = 0.3;        ///< ... for this long [s]
  /// Giver: a recorded object motion (replay.hpp) that replaces the reach. The person waits at its
  /// first pose, replays it from `start_time` until it ends, then holds at its last pose and
  /// releases as usual. Shared and read-only; null: the minimum-jerk reach to the offer pose.
  std::shared_ptr<const MotionRecording> replay;
};

/// One stage of a trial: the world, the rod, the soft hand, the contact, the person and the
/// sensors (YAML keys: docs/sim.md).
struct Scenario {
  std::string name = "default";  ///< the scenario's name
  std::uint64_t seed = 1;        ///< seeds every random stream of the stage
  double duration = 20.0;        ///< time limit [s]
  double dt = 0.001;             ///< step [s]
  /// Robot's initial joint positions (dim = the model's joints; empty: the Panda's ready pose).
  Eigen::VectorXd q0;
  WorldParams world;      ///< the table
  RodParams rod;          ///< the object handed over
  HandParams hand;        ///< the robot's soft hand
  ContactParams contact;  ///< palm–rod contact
  HumanParams human;      ///< the person
  TrackerParams tracker;  ///< the object tracker
  WrenchParams wrench;    ///< the wrist's force/torque sensor
};

/// Loads a scenario file; every key is optional (defaults above). Throws baton::Error naming the
/// file and the key for unknown keys, wrong types and out-of-range values.
Scenario load_scenario(const std::filesystem::path& file);
/// The same from a YAML text; `source` names it in error messages.
Scenario scenario_from_string(std::string_view yaml, std::string_view source = "<string>");
/// Throws baton::Error (naming `source` and the key) if a value is out of range.
void validate(const Scenario& scenario, std::string_view source = "<scenario>");

}  // namespace baton::sim
