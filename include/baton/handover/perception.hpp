#pragma once
// What the handover skill perceives, apart from what it decides (skill.hpp) and how it moves
// (phases.hpp): filters of the wrench and the tracker, the load the robot carries and whether the
// person still holds the object (release detection and mass estimation), and a dropped object.
// Everything here is per cycle, allocation-free and noexcept; it reads only the skill's sensors
// (tracker, wrench, joints through the tool pose), never a simulator's truth.

#include <array>
#include <cstddef>

#include "baton/expr/types.hpp"

namespace baton::handover {

/// First-order low-pass y ← y + (1 − e^{−2π f_c dt}) (x − y), exact for the actual step dt.
/// The first sample primes it (y = x).
class LowPass {
 public:
  /// A filter of cut-off frequency `cutoff` [Hz], unprimed.
  explicit LowPass(double cutoff = 5.0) noexcept : cutoff_(cutoff) {}
  /// Unprimed: the next sample primes it.
  void reset() noexcept { primed_ = false; }
  /// Primed at x.
  void reset(const expr::Vector3& x) noexcept {
    value_ = x;
    primed_ = true;
  }
  /// Feeds x after a step of dt [s] (dt ≤ 0 or a non-finite x keeps the estimate).
  const expr::Vector3& update(const expr::Vector3& x, double dt) noexcept;
  /// The filtered value (in x's unit and frame).
  const expr::Vector3& value() const noexcept { return value_; }
  /// Whether a sample has primed it.
  bool primed() const noexcept { return primed_; }
  /// The cut-off frequency [Hz].
  double cutoff() const noexcept { return cutoff_; }

 private:
  double cutoff_;  // [Hz]
  expr::Vector3 value_ = expr::Vector3::Zero();
  bool primed_ = false;
};

/// The tool's linear acceleration from its position, by the second backward difference of the
/// last three samples (in {w} [m/s²]); zero until three samples have arrived. With it the skill
/// removes the inertial force m·a of what the wrist carries from the measured wrench: the sensor
/// feels the hand's (and a held object's) inertia when the tool accelerates, about 1 N for the
/// 0.5 kg hand at the reach's 2 m/s², which is the contact threshold.
class ToolAcceleration {
 public:
  /// Forgets the samples (zero until three new ones).
  void reset() noexcept { count_ = 0; }
  /// Feeds the tool position p [m] at time t [s]; a non-finite p or a step ≤ 0 keeps the
  /// estimate.
  const expr::Vector3& update(double t, const expr::Vector3& p) noexcept;
  /// The acceleration estimate, {w} [m/s²].
  const expr::Vector3& value() const noexcept { return value_; }

 private:
  std::array<expr::Vector3, 2> p_{};  // the two previous positions, newest first [m]
  std::array<double, 2> t_{};         // their times [s]
  int count_ = 0;
  expr::Vector3 value_ = expr::Vector3::Zero();
};

/// A condition that counts only once it has held without a break for a confirm time.
class Sustained {
 public:
  /// Feeds the condition at time t [s]; true once it has held for `confirm` [s].
  bool update(bool condition, double t, double confirm) noexcept {
    if (!condition) {
      since_ = -1.0;
      return false;
    }
    if (since_ < 0.0) since_ = t;
    return t - since_ >= confirm - 1e-12;
  }
  /// Forgets the condition's history.
  void reset() noexcept { since_ = -1.0; }

 private:
  double since_ = -1.0;
};

/// Release detection (when may the robot retract with the object) and the object's mass.
struct ReleaseParameters {
  /// The comparison window: the load change and the tool's motion over this long [s].
  double window = 0.3;
  /// The tool must have moved at least this far (vertically) over the window, so that a person
  /// still holding on shows as a force that changes with the motion [m].
  double min_motion = 0.0015;
  /// ... and the vertical load may change by at most this stiffness times that motion: a hand
  /// holding an object is a spring of 200–800 N/m or stiffer (docs/handover.md) [N/m].
  double max_stiffness = 100.0;
  /// ... and the vertical motion must exceed min_motion plus what the tool's turn θ over the
  /// window explains at this lever (pivot_lever · θ): a person's grip lets the object pivot
  /// about it (11–20 cm below the grasp), and a tool swinging on that pivot moves without
  /// changing the load [m]. 0 (the default): off — in the world the moment admittance turns the
  /// hand after the person lets go, and at 0.05 m the check delayed the release past the passing
  /// timeout in more trials than it kept from pulling (docs/handover.md).
  double pivot_lever = 0.0;
  /// The horizontal load must stay below this: nobody pulls or pushes the object sideways [N].
  double max_side_force = 2.0;
  /// The robot carries an object of plausible mass (load_z / g within these) [kg].
  double min_mass = 0.05;
  double max_mass = 3.0;  ///< [kg]: see min_mass
  /// The person letting go: over the window the vertical load changed by at least
  /// `let_go_load` while the grip segment moved the other way (the load up, the hand sagging, or
  /// the load down, the hand rising: the person's force changed and the admittance yields to it;
  /// the robot's own motion against a person's spring moves the load and the hand the same way)
  /// by at least `let_go_sag` (a hand that cannot move, at a limit, yields nothing: in
  /// `workspace-0912` a held rod's load rose 0.7 N with the hand still), and from then on the load
  /// stayed within `let_go_steady` of what it was at the change's end for `let_go_settle`: a free
  /// object's load does not change as the hand moves. A person's drift (≤ 5 mm at periods ≥ 5 s)
  /// changes their load by less than 0.4 N over a window and goes on changing it [N], [m], [N],
  /// [s]. 0 `let_go_load`: off.
  double let_go_load = 0.6;
  double let_go_sag = 0.001;   ///< [m]: see let_go_load
  double let_go_steady = 0.4;  ///< [N]: see let_go_load
  double let_go_settle = 0.4;  ///< [s]: see let_go_load
  /// All of the above held without a break this long [s]: longer than a person's drift can
  /// keep their load steady while the lift moves the hand (0.05 s let 14 of 1000 `workspace`
  /// retractions start against a person still holding on).
  double confirm_time = 0.15;
  /// A hand that has not moved (less than min_motion over the window) for `probe_time` tells
  /// nothing about who holds the object: the passing target is lowered by `probe_lift` and
  /// raised back over `probe_duration` (sin² profile; skill.cpp, the lift). A free object
  /// follows it with an unchanged load (transferred); a person's spring holds the hand back and
  /// the load changes with it (held), moving their hand by less than probe_lift [s], [m], [s].
  /// The lift never expects more than `probe_load` [N].
  double probe_time = 0.3;
  double probe_lift = 0.01;     ///< [m]: see probe_time
  double probe_duration = 1.2;  ///< [s]: see probe_time
  double probe_load = 12.0;     ///< [N]: see probe_time
  /// The release check: once the load looks transferred (let_go() or the sustained rule), the
  /// robot expects the weight it carries then (no contact), stops lifting (F_des off, the
  /// target where the hand closed) and pushes down with `check_push`. A free object sinks with
  /// its load unchanged (the admittance yields at k_f C_f check_push / 2, 26 mm/s); a person who
  /// still holds it is a spring of 200–800 N/m under it whose load changes with the sink. As
  /// soon as the tool has sunk `check_sink` below where it was, the object is free if the
  /// vertical load changed by at most max_stiffness times the sink; otherwise, or without that
  /// sink within `check_timeout`, it is held: the lift goes on from the weight it carries and
  /// the monitor starts again. A support that yields (docs/sim.md) gives up the weight as the
  /// robot lifts, never as it pushes down [N], [m], [s]. 6 N, not 3: the leg takes half as
  /// long (the release phase 0.68 → 0.61 s median in `workspace`) and sinks a held hand no
  /// farther (check_sink), with the same outcomes (docs/handover.md, "The check pushes down
  /// harder").
  double check_push = 6.0;
  double check_sink = 0.003;   ///< [m]: see check_push
  double check_timeout = 1.0;  ///< [s]: see check_push
  /// A check passed on the way down is repeated on the way back up to where it started, pushing
  /// up with `check_rise_push` (the passing target there): a support that yields while the rod
  /// is above where the person's arm holds it sheds weight as fast as a spring pushed down takes
  /// it up, and the load stays put (`workspace-0479` with the shaped approach: 4.8 N still held,
  /// retracted), but a rod raised unloads a spring and a yielding support alike. The leg moves a
  /// held hand back by at most `check_sink`, so it may push harder than the way down [N].
  double check_rise_push = 6.0;
  /// The lift (skill.cpp): until the load has transferred, the weight the robot expects grows
  /// at `lift_rate` while the hand's distance from where it closed, predicted `lift_lead` ahead
  /// at its current rate of rise, is below `lift_rise`. A person holding on is a spring of
  /// 200–800 N/m: 1.8 cm up, the robot carries 3.6–14 N of the load. The world counts a rod
  /// moved 2 cm while the person holds it as pulled from them, and the rod overshoots the limit
  /// by about 1 mm (the prediction's lag, the hand's turn): at 1.9 cm 32 of 60 people who hold
  /// on are pulled, at 1.85 cm none (docs/handover.md, "The lift") [kg/s], [s], [m]. With the
  /// anticipated grasp 1.6 cm: closing during the approach, the hand no longer pushes the rod as
  /// it closes (the closing's spread, counted in the rise, ≈ 0), so the lift itself rose the
  /// whole 1.8 cm, and the person's own drift (4 mm in `workspace-0027`) made it 2 cm: pulled
  /// from the person (docs/handover.md, "Measured: the handover time per phase").
  double lift_rate = 0.3;
  double lift_lead = 0.7;    ///< [s]: see lift_rate
  double lift_rise = 0.018;  ///< [m]: see lift_rate
  /// The lift's rise counts from where the tracked object was from the final approach on (the
  /// grasp centre within `closing_watch_distance` of it) until the hand closed, not only from
  /// where the hand closed: the palm's push before the contact and the closing, which pulls the
  /// rod into the palm, move the person's hand too (3–7 mm in `workspace`, 1–4 mm of closing in
  /// the physics world). That shift (the farthest the tracked object was from where it is when
  /// the hand reports closed) counts up to `closing_spread_cap`; beyond it a noisy tracker would
  /// stop the lift altogether [m], [m].
  double closing_watch_distance = 0.04;
  double closing_spread_cap = 0.005;  ///< [m]: see closing_watch_distance
  /// While the lift is under way the passing admittance yields to this share of the measured
  /// moment (1: the whole, eq. 12 as in the rest of passing): the person's arm pulls their grip,
  /// 9–19 cm below the grasp, and a hand that turned with that moment would swing the person's
  /// hand farther than it lifts the object [-].
  double lift_turn = 0.2;
  /// Until the tool is this far from where the retraction started, the contact force (the load
  /// less the estimated weight) is watched; above `resist_force` the person still holds: stop and
  /// hold again [m]. A hand of 200 N/m or stiffer pulls with 10 N before the end of the watch.
  double watch_distance = 0.05;
  double resist_force = 3.0;  ///< [N]
  /// ... sustained this long [s]: a rod end lifted off the table it rested on loads the hand in
  /// a transient (MuJoCo `workspace-0006`: 3.1–4.3 N over 3 N for 25 ms as the support went),
  /// which the person who holds on does not — their pull grows with the tool's travel.
  double resist_time = 0.05;
};

/// Whether the load has transferred to the robot, from the load it carries (the filtered wrench
/// less the free hand's tared wrench, in {w} [N]) and its tool pose (in {w}): the robot
/// carries a plausible weight (vertical load), nobody pushes sideways, and the vertical load does
/// not change as the tool moves (no spring attached: the person no longer resists), all sustained.
/// The rule is the skill's own: it does not read nor mirror the person's (a person in the world
/// decides on their own load share, their own confirm time and reaction delay).
class LoadMonitor {
 public:
  static constexpr std::size_t kSlots = 64;  ///< samples of the window (one each window/64)

  /// A monitor with the default parameters.
  LoadMonitor() = default;
  /// A monitor with `parameters` and the gravity g [m/s²].
  LoadMonitor(const ReleaseParameters& parameters, double gravity) noexcept
      : p_(parameters), gravity_(gravity) {}

  /// Starts watching at time t (the hand has closed on the object), the person's hand taken to
  /// move with the tool.
  void start(double t) noexcept { start(t, {expr::Vector3::Zero(), expr::Vector3::Zero()}); }
  /// Starts watching at time t; `grips`: where the person's hand may hold the object, the ends of
  /// a segment in {tf} [m]. The motion that tells a held object from a free one is the person's
  /// hand's: the least vertical motion of a point of that segment (none if its ends moved in
  /// opposite directions: the tool turned about a point of it, where a person's grip holds the
  /// load without changing it).
  void start(double t, const std::array<expr::Vector3, 2>& grips) noexcept;
  /// Feeds one cycle; returns whether the load has transferred (sustained).
  bool update(double t, const expr::Vector3& load, const expr::Frame& tool) noexcept;
  /// Whether the load has transferred (the last update's result).
  bool transferred() const noexcept { return transferred_; }
  /// The tool has not moved (less than min_motion) and the load has not changed (less than
  /// max_stiffness · min_motion) over the window: nothing tells a held object from a free one.
  bool steady() const noexcept { return steady_; }
  /// The tool has not moved (less than min_motion over the window), whatever the load did.
  bool still() const noexcept { return still_; }
  /// The tool moved and the load changed with it like a spring: something holds the object.
  bool held() const noexcept { return held_; }
  /// The person let go: a load change against the hand's motion, then a steady load (see
  /// ReleaseParameters::let_go_load).
  bool let_go() const noexcept { return let_go_; }
  /// The object's mass carried now, load_z / g [kg] (the estimate once transferred()).
  double mass() const noexcept { return mass_; }
  /// ΔF_z / Δz over the window [N/m]; 0 while the tool moved less than min_motion.
  double stiffness() const noexcept { return stiffness_; }

 private:
  struct Sample {
    double t = 0.0, force = 0.0;
    expr::Vector3 p = expr::Vector3::Zero();
    expr::Matrix3 R = expr::Matrix3::Identity();
  };
  ReleaseParameters p_;
  double gravity_ = 9.81;
  std::array<expr::Vector3, 2> grips_{expr::Vector3::Zero(), expr::Vector3::Zero()};
  std::array<Sample, kSlots> ring_{};
  std::size_t count_ = 0, head_ = 0;
  double next_sample_ = 0.0;
  double mass_ = 0.0, stiffness_ = 0.0;
  // The last cycle that saw a let-go (a load change against the motion) and the load then [s], [N].
  double let_go_at_ = -1.0, let_go_force_ = 0.0;
  bool transferred_ = false, steady_ = false, held_ = false, still_ = false, let_go_ = false;
  Sustained sustained_;
};

/// A dropped object from the tracker: its (filtered) height fell by more than `fall` within
/// `window`, mostly vertically (a person lowering or withdrawing the object moves it sideways
/// too). Free fall covers 0.1 m in 0.14 s.
struct DropParameters {
  double fall = 0.10;          ///< [m]
  double window = 0.3;         ///< [s]
  double filter_cutoff = 5.0;  ///< tracker low-pass [Hz]
  /// The horizontal displacement over the fall is at most this share of the fall.
  double max_side_share = 0.5;
};

/// Detects a dropped object from the tracker (DropParameters). Per-cycle calls: no allocation.
class DropDetector {
 public:
  static constexpr std::size_t kSlots = 32;  ///< samples of the window

  /// A detector with the default parameters.
  DropDetector() = default;
  /// A detector with `parameters`.
  explicit DropDetector(const DropParameters& parameters) noexcept
      : p_(parameters), filter_(parameters.filter_cutoff) {}
  /// Forgets the samples and the drop.
  void reset() noexcept;
  /// Feeds a tracker sample (`valid` false: none this cycle); returns whether the object fell.
  bool update(double t, const expr::Vector3& position, bool valid) noexcept;
  /// Whether the object fell (the last update's result).
  bool dropped() const noexcept { return dropped_; }

 private:
  struct Sample {
    double t = 0.0;
    expr::Vector3 p = expr::Vector3::Zero();
  };
  DropParameters p_;
  LowPass filter_;
  std::array<Sample, kSlots> ring_{};
  std::size_t count_ = 0, head_ = 0;
  double t_last_ = 0.0, next_sample_ = 0.0;
  bool dropped_ = false;
};

/// The object transfer point prediction's parameters (YAML section `prediction`).
struct TransferPredictionParameters {
  /// Off: the reach aims at the tracked object as it is (the paper).
  bool enabled = true;
  double position_cutoff = 10.0;  ///< low-pass of the tracked position [Hz]
  double velocity_cutoff = 5.0;   ///< low-pass of its rate [Hz]
  double onset_speed = 0.05;      ///< a motion starts above this speed [m/s]
  double min_peak_speed = 0.2;    ///< a reach's peak speed is at least this [m/s]
  double min_distance = 0.05;     ///< ... and it has come this far by its peak [m]
  double peak_drop = 0.9;         ///< the peak is past once the speed is below this share of it
  /// The prediction ends when the grip strays from the line it is drawn along (from the start
  /// through the grip a rate lag earlier) by more than `tolerance` · (half the predicted path),
  /// or passes its end by more than `tolerance` of its length.
  double tolerance = 0.35;
  double max_lead = 0.3;  ///< the aim at most this far ahead of the tracked object [m]
  /// The aim's lead over the tracked object: weight · (predicted − tracked), the weight the
  /// object's speed as a share of `full_weight_share` of the peak speed (≤ 1), low-passed at
  /// `lead_cutoff` [Hz].
  double full_weight_share = 0.5;
  double lead_cutoff = 5.0;  ///< [Hz]: see full_weight_share
};

/// Where a person's reach brings the object (the object transfer point; not in the paper): the
/// person's hand as a minimum-jerk motion (Flash & Hogan 1985) from where it started to where it
/// stops, its position along a line and its turn about a fixed axis, whose speed is
/// 16 τ²(1 − τ)² of its peak at the share τ of the motion's time. The hand is the person's grip
/// on the rod (tracked, or the rod's held end), the object's grasp point fixed to it. From the
/// grip low-passed and its rate: the motion starts when the speed exceeds `onset_speed` (grip
/// g_0, object rotation R_0, time t_0); once the speed has fallen to `peak_drop` of its peak (at
/// least `min_peak_speed`, the grip `min_distance` from g_0 at the peak), every cycle the speed's
/// share r of the peak gives τ (the root past the peak), the path's share s(τ) the share of the
/// way and of the turn come, and the prediction is the grip at g_0 + (g − g_0)/s(τ), the object
/// turned by 1/s(τ) of its turn from R_0, the grasp point where it is now relative to the grip,
/// the stop at t_0 + (t − t_0)/τ (g, R and t the grip's, taken 1/(2π velocity_cutoff) earlier
/// than the speed, the rate filter's lag). Near the end s(τ) → 1 and the prediction converges onto
/// the grip, and a person who stops short brings it back with them. It ends when the grip turns
/// off that line within the lag (a sharp turn, by `tolerance`) or comes to rest; the aim is then
/// the tracked object again. Per-cycle calls: no
/// allocation.
class TransferPointPredictor {
 public:
  static constexpr std::size_t kSlots = 32;   ///< the filtered grips kept, every kSlotTime
  static constexpr double kSlotTime = 0.004;  ///< [s]

  /// A predictor with the default parameters.
  TransferPointPredictor() = default;
  /// A predictor with `parameters`.
  explicit TransferPointPredictor(const TransferPredictionParameters& parameters) noexcept
      : p_(parameters),
        grip_(parameters.position_cutoff),
        object_(parameters.position_cutoff),
        velocity_(parameters.velocity_cutoff),
        lead_(parameters.lead_cutoff) {}
  /// Forgets the motion and the samples.
  void reset() noexcept;
  /// Feeds a tracker sample at t [s] (`valid` false: none this cycle): the object's pose
  /// (its grasp frame) and the person's grip on it, {w} [m]. Returns the lead (below).
  const expr::Vector3& update(double t, const expr::Frame& object, const expr::Vector3& grip,
                              bool valid) noexcept;
  /// Whether a prediction holds.
  bool valid() const noexcept { return phase_ == Phase::predicted; }
  /// The predicted grasp point, {w} [m] (meaningful while valid()).
  const expr::Vector3& point() const noexcept { return predicted_; }
  /// When the motion is predicted to stop [s] (while valid()).
  double arrival() const noexcept { return arrival_; }
  /// The aim's lead over the tracked object (its position low-passed at position_cutoff), {w}
  /// [m]: zero without a prediction.
  const expr::Vector3& lead() const noexcept { return lead_.value(); }

 private:
  enum class Phase { rest, moving, predicted, ended };
  struct Sample {
    double t = 0.0;
    expr::Vector3 grip = expr::Vector3::Zero();
    expr::Matrix3 R = expr::Matrix3::Identity();
  };
  // The newest slot not after `at` (the oldest if all are).
  const Sample& sample_at(double at) const noexcept;

  TransferPredictionParameters p_;
  LowPass grip_, object_, velocity_, lead_;
  std::array<Sample, kSlots> ring_{};
  std::size_t count_ = 0, head_ = 0;
  double t_last_ = 0.0, next_slot_ = 0.0;
  bool primed_ = false;
  Phase phase_ = Phase::rest;
  Sample start_, peak_;
  expr::Vector3 grip_end_ = expr::Vector3::Zero();
  expr::Matrix3 R_end_ = expr::Matrix3::Identity();
  expr::Vector3 predicted_ = expr::Vector3::Zero();
  double peak_speed_ = 0.0, arrival_ = 0.0;
};

/// Whether the free hand's wrench may be tared (the sensor's bias, skill.cpp): the tool point
/// `tool` farther than `grasp_distance` from the tracked grasp point `grasp` and farther than
/// `axis_distance` from the rod's axis (unit `axis`, in {w}) between `below` below and `above`
/// above the grasp — a hand pressing the rod beside the grasp is not tared on [m].
bool away_from_rod(const expr::Vector3& tool, const expr::Vector3& grasp, const expr::Vector3& axis,
                   double grasp_distance, double axis_distance, double below,
                   double above) noexcept;

}  // namespace baton::handover
