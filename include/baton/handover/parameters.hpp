#pragma once
// Parameters of the handover skill, with the paper's values as defaults (Table 1, §3.2–3.4, §4),
// loadable from YAML (docs/handover.md lists every key). Loading throws baton::Error naming the
// file and the key for an unknown key or an out-of-range value.

#include <Eigen/Core>
#include <filesystem>
#include <string_view>

#include "baton/expr/types.hpp"
#include "baton/handover/avoidance.hpp"
#include "baton/handover/grasp_choice.hpp"
#include "baton/handover/perception.hpp"
#include "baton/handover/phases.hpp"

namespace baton::handover {

/// The intent region: the part of a sphere of `radius` around `center` in front of it (x ≥ 0 of
/// the workspace frame, {w} turned by `yaw` about z) and at least `min_height` above the base (z
/// of {w}). The defaults contain the handover envelope of docs/conventions.md §6 (within 0.8 m of
/// the shoulder, the joint-2 axis 0.333 m above the base, 0.15–0.95 m above the base, within ±75°
/// of +x_w) with a margin of 5 cm all round: the sphere is centred on the shoulder (the envelope's
/// own centre) with radius 0.85 m and the floor is 0.10 m. The margin covers the tracker's
/// calibration error and noise and the person's drift, so that an offer on the envelope's edge is
/// entered at once and left only 8 cm (margin + hysteresis) beyond it; a rod lying on the table
/// (its axis a few cm above it) or held behind the robot is not an offer.
struct Workspace {
  expr::Vector3 center = {0.0, 0.0, 0.333};  ///< [m] in {w}: the Panda's shoulder
  double yaw = 0.0;                          ///< rotation of the workspace frame about z [rad]
  double radius = 0.85;                      ///< [m]: the envelope's 0.8 m + 5 cm
  double min_height = 0.10;                  ///< [m] z in {w}: the envelope's 0.15 m − 5 cm
  double hysteresis = 0.03;                  ///< leaving needs this far outside [m]

  /// Whether p (in {w}) is inside the region grown by `margin` [m] (negative: shrunk).
  bool contains(const expr::Vector3& p, double margin = 0.0) const noexcept;
};

/// The reach's speed shaped by the tool's proximity to the offered object, which the person's
/// hand holds (not in the paper): the set point's progress along the reaching
/// trajectory is slowed so that it never moves faster than limit(d), d the distance of the set
/// point (or the tool, the nearer) to the tracked object. Fast far from the person, slow near
/// their hand, slower at contact (collaborative-robot practice: ≤ 0.25 m/s near a person's hand).
struct ApproachParameters {
  /// Off by default (docs/handover.md, "Measured: the handover time per phase": with it,
  /// grasp.anticipate and release.lift_rise 0.016, `workspace` gains 33 successes with the same
  /// one pulled from the person, but `random` has 5 pulled instead of 1 — heavy rods lifted by
  /// the load ramp, a palm pushing the rod as the hand closes); false: the trajectory's own
  /// timing, with the standoff's approach time.
  bool shaped = false;
  double far_speed = 0.95;      ///< anywhere [m/s]
  double near_speed = 0.20;     ///< within near_distance of the object [m/s]
  double contact_speed = 0.10;  ///< at the object [m/s]
  /// [m]. 0.18 m, not 0.15: the person's hand lies 9–19 cm below the grasp, and with the
  /// avoidance rows' feed-forward the tool came within 10 cm of the hand at 0.253 m/s on a 0.3 s
  /// offer (test Trial.TheSpeedLimitsNearThePersonsHandHoldOnAFastOffer; 0.235 m/s at 0.18 m).
  double near_distance = 0.18;
  double contact_distance = 0.03;  ///< from contact_speed at 0 to near_speed here [m]
  double rise = 4.0;  ///< the limit's growth beyond near_distance [(m/s)/m], up to far_speed
  /// [m]: the limit is also hand_speed while any of the robot's capsules or the fingers is within
  /// this distance of the tracked person's hand, and grows at `rise` beyond it (limit_near_hand()).
  /// The distance to the object alone let the arm pass the person's hand at up to 0.82 m/s with
  /// the tool 0.2–0.4 m from the rod (`workspace` successes above 0.25 m/s within 10 cm of the
  /// hand: 154 → 100 with this limit; docs/handover.md, "The speed near the person's hand").
  double hand_distance = 0.12;
  double hand_speed = 0.20;  ///< the limit within hand_distance of the person's hand [m/s]
  /// The near-hand limit also holds back the trajectory's own timing (shaped false, which keeps
  /// its standoff and duration). Off by default (docs/handover.md, "The near-hand limit on the
  /// default timing"): with it `workspace` successes above 0.25 m/s within 10 cm of the hand go
  /// 525 → 84 and the person withdraws from a fast hand once instead of 8 times, but the tool
  /// meets the rod near the limit's speed, and the default giver presses the rod with 11.6 N in
  /// the physics world (7.7 N without; the test
  /// Physics.TheDefaultGiverTrialPressesTheRodWithLessThan10N); through a robot stall over UDP
  /// (UdpLockstepStall.ACycleOnAPredictionDuringTheCatchUp…) the transitions come 0.6 s from the
  /// in-process run's.
  bool hand_limit = false;
  /// The shaped reach's nominal timing, before the limit slows it: duration = max(min_duration,
  /// path length / mean_speed) (a minimum-jerk peak of 1.875 × mean_speed) [m/s], [s].
  double mean_speed = 0.55;
  double min_duration = 0.6;  ///< [s]: see mean_speed

  /// The speed limit at distance d [m] from the tracked object [m/s].
  double limit(double d) const noexcept;
  /// The speed limit with the robot's nearest capsule at clearance d [m] from the tracked
  /// person's hand (+inf: not known) [m/s].
  double limit_near_hand(double d) const noexcept;
};

/// When the one-actuator hand closes on an offered object. The paper closes it on
/// contact, and it then takes the hand's whole closing time. Anticipating, the hand pre-shapes
/// as a person's does in a reach to grasp: it closes during the approach to its entry closure —
/// the fingers' gap still the rod's diameter plus entry_clearance a side, wider by the rod's
/// offset across the palm (entry_closure()) — timed to get there as the palm arrives (the tool
/// within capture_distance of the object: the reach's set point as the proximity limit drives
/// it, with the tool's lag behind it), holds its closure (HandCommand::hold) while it would get
/// there early (the tool held back) and never closes further before the palm reaches the rod
/// (the tracked object within the contact distance of the grasp centre, or the contact force):
/// fingers closed farther would meet the rod in front of their line and push it out of the hand
/// (both worlds' fingers do; docs/handover.md, "The anticipated grasp"). Closing and stopping,
/// never opening to wait, is what a Panda's gripper can do (Gripper::stop() of a running grasp).
/// The closure is estimated from the commands at 1/closing_time per second. A hand that closes
/// before the contact force rose with the tracked object farther than capture_distance from the
/// grasp centre has missed it: it opens and reaches again (reason missed_grasp).
struct GraspParameters {
  /// Pre-shaping (the default since 2026-12-17: docs/handover.md, "The anticipated grasp");
  /// false: close on contact (the paper).
  bool anticipate = true;
  double closing_time = 1.0;  ///< the hand's open → closed time [s]
  /// The pre-shaping never reverses within this long of its last change, and times its arrival
  /// at the entry closure with this much to spare [s].
  double after_contact = 0.1;
  double capture_distance = 0.02;  ///< [m] (the soft hand captures a rod within 2 cm)
  /// The grasp-zone distances while reaching (capture_distance, and the contact_distance and
  /// press rules of Parameters) are taken to the tracked rod's axis: from the grasp centre to
  /// the axis, with the offset along the axis from the tracked grasp point counted only beyond
  /// this [m]. The palm takes a rod anywhere along its length within it (the world's capture is
  /// decided on the axis); a point distance made a palm pressing a rod 1 cm off its axis, but
  /// 1.4 cm below the grasp point, count as 2.2 cm away: the hand never closed, and the reach
  /// pushed the person's hand 2.5 cm (`workspace-0262`, `-0658`, with the anticipated grasp).
  /// 0: the point distance (the default until 2026-12-17, with the hand closing on contact,
  /// where 0.03 had measured `random` 826 successes and 2 pulled against 824 and 1).
  double axial_tolerance = 0.03;
  /// The hand's fingers as the worlds have them (sim FingerGeometry): each travels finger_travel
  /// across the palm from open to closed on nothing, with radius finger_radius, and reaches
  /// finger_half_length along the rod's axis each side of the grasp centre (its core) [m].
  double finger_travel = 0.07;
  double finger_radius = 0.01;       ///< [m]: see finger_travel
  double finger_half_length = 0.03;  ///< [m]: see finger_travel
  /// The fingers' line in front of the grasp centre along the approach (x of {tf}) [m]. The
  /// worlds': the palm's front (8.4 mm behind {tf} on the Panda) plus the rod's radius plus 5 mm,
  /// 9–22 mm for the campaigns' rods (1.2–2.5 cm).
  double finger_ahead = 0.015;
  double entry_clearance = 0.005;  ///< kept between each finger and the rod before the palm [m]
  /// The pre-shape holds its closure while the entry closure lies within this of it: up to this
  /// far beyond the entry closure before it opens back to it (the rod moving across the palm),
  /// and this far short of it before it closes on (the entry closure growing as the palm centres
  /// on the rod), so that a held hand does not stop and start every after_contact as the entry
  /// closure wavers with the tracker and the approach (0 … 1 closure; 0.05: 3.5 mm of each
  /// finger's travel, of the 5 mm entry clearance).
  double hold_band = 0.05;

  /// The closure (0 open … 1 closed) at which a finger is entry_clearance from a rod of radius
  /// `rod_radius` [m] whose axis lies `offset` [m] off the palm's centre across it (along the
  /// closing direction, y of {tf}); 0 for a rod the open hand cannot take with that clearance.
  double entry_closure(double rod_radius, double offset) const noexcept;
};

/// The handover skill's parameters (docs/handover.md lists every YAML key); the defaults are the
/// paper's where it gives them.
struct Parameters {
  ReachingParameters reaching;      ///< eq. 5–8; Table 1 gains
  ApproachParameters approach;      ///< the reach's speed near the person
  GraspParameters grasp;            ///< when the hand closes
  PassingParameters passing;        ///< eq. 9–12; Table 1 gains, C_f⁻¹, C_m⁻¹, F_des
  RetractingParameters retracting;  ///< §3.4; gain 3
  Workspace workspace;              ///< where an object counts as offered
  /// Collision avoidance: velocity-damper rows on capsule distances to the person and between the
  /// robot's own links (avoidance.hpp, docs/handover.md "Collision avoidance").
  AvoidanceParameters avoidance;
  /// The grasp chosen per offer by a cost among the rod's symmetric family and the two hand
  /// orientations (grasp_choice.hpp, docs/handover.md "Approach").
  GraspChoiceParameters grasp_choice;

  /// Mean tool speed of a reaching trajectory [m/s] and its shortest duration [s] (presenting,
  /// and reaching for the object when the approach is not shaped).
  double reach_speed = 0.4;
  double reach_min_duration = 1.0;  ///< [s]: see reach_speed
  /// Mean tool speed of the final straight approach over the pre-grasp standoff, when the
  /// approach is not shaped (approach.shaped = false) [m/s].
  double reach_approach_speed = 0.2;
  /// The reach ends this far past the rod's axis along the approach direction (x of {tf}) [m], so
  /// the palm presses on the offered rod and the contact threshold is crossed at once.
  double reach_contact_depth = 0.01;
  /// A reach that has stalled — its trajectory at its end, no contact felt (contact_threshold),
  /// for `time` — searches: held back by a robot–person distance row at its distance kept (the
  /// grasp too close to the person's hand), the grasp point slides along the rod's axis away from
  /// the held end (+z of {obj}) at `slide_speed`, up to `slide_length`; at its goal without
  /// touching (the tracker's calibration error puts the rod up to 2 cm beyond it), the goal goes
  /// deeper along the approach at `speed`, up to `depth` beyond contact_depth. A reach that
  /// pushed the rod beside the palm and backed away starts again with the grasp slid the whole
  /// `slide_length` (`random-0276`: pushed four times at the same grasp until the trial's end).
  struct ReachSearch {
    double time = 0.3;          ///< [s]
    double speed = 0.02;        ///< [m/s]
    double depth = 0.03;        ///< [m]
    double slide_speed = 0.03;  ///< [m/s]
    /// [m]: the shortest rod's free end above its grasp is 5.2 cm. 5 cm, not 3: at 3 cm the
    /// fingers still touched the person's forearm behind the rod in MuJoCo `paper28-04`, `-09`
    /// (docs/handover.md, "The grasp slides up the rod").
    double slide_length = 0.05;
  };
  ReachSearch reach_search;    ///< a stalled reach's search (YAML reaching.search_*, slide_*)
  double retract_speed = 0.6;  ///< mean speed of the fastest joint when retracting [rad/s]
  /// ... and of the last joint (the hand's turn about its approach axis): the retraction that
  /// ends with the rod upright may turn it by up to 4.5 rad, 7.4 s at retract_speed, past the end
  /// of a trial (docs/handover.md, "The retraction keeps the rod upright") [rad/s].
  double retract_wrist_speed = 1.2;
  /// The retraction with the object ends with the rod upright (its held end down), of the retract
  /// configuration and it with the last joint turned by π; off, or when the rod is presented to a
  /// person next, the shorter turn of the last joint (docs/handover.md, "The retraction keeps the
  /// rod upright").
  bool retract_upright = true;
  double retract_min_duration = 1.5;  ///< [s]
  double object_lost_timeout = 0.5;   ///< tracker silent this long while reaching → idle [s]
  /// Closing in, the robot's own arm and hand hide the object from the tracker: within
  /// object_lost_near_distance of where it was last seen, the reach goes on towards that pose
  /// for object_lost_near_timeout before it gives up (a person who holds still is reached; one
  /// who took the object away leaves nothing to touch) [m].
  double object_lost_near_distance = 0.25;
  double object_lost_near_timeout = 2.0;  ///< see object_lost_near_distance [s]
  /// ... only if the object was moving slower than this when last seen (its tracked position,
  /// low-passed, differenced and low-passed at 5 Hz): a rod lost while the person still brings
  /// it is not where it was seen, and the blind reach met their hand (the test
  /// Trial.LostObjectIsATimeout: lost at 0.9 m/s, 13 cm short of the offer) [m/s].
  double object_lost_near_speed = 0.1;

  double contact_threshold = 1.0;       ///< filtered contact force that starts passing [N] (§4.2)
  double release_threshold = 2.0;       ///< hand closed and force below → retract [N] (§4.2)
  double give_release_threshold = 5.0;  ///< the person's pull that makes the robot open [N]
  double filter_cutoff = 5.0;           ///< wrench low-pass cut-off [Hz] (§4.1)
  double passing_timeout = 8.0;  ///< passing without release this long → open and retract [s]
  /// After the hand has closed, F_des (the lift) is ramped in over this long [s].
  double load_time = 0.5;
  /// When the robot may retract with the object (the load has transferred), the mass estimate,
  /// and the watch over the retraction's start (perception.hpp, docs/handover.md).
  ReleaseParameters release;
  DropParameters drop;  ///< a dropped object
  /// Where the person's reach brings the object: the reach aims ahead of the tracked object
  /// while the person still brings it (perception.hpp, docs/handover.md "The transfer point").
  TransferPredictionParameters prediction;
  /// The hand's mass [kg]: its inertial force m·a is removed from the wrench (its weight is
  /// tared).
  double hand_mass = 0.5;
  /// The hand's centre of mass in {tf} [m]: with hand_mass, the hand's weight and its moment at
  /// any orientation, so that the sensor's bias can be tared in the sensor's frame (it turns
  /// with the flange) instead of in {w}.
  expr::Vector3 hand_com = {-0.05, 0.0, 0.0};
  /// The object's mass [kg]: only a prior, removed once the robot holds the object until the
  /// load has transferred; from then on the estimate (LoadMonitor::mass()) is used.
  double object_mass = 0.2;
  double gravity = 9.81;  ///< [m/s²]

  /// Contact while reaching counts only with the tracked object (its position low-passed at
  /// 10 Hz) within this distance of the tool's grasp centre [m]: a force felt farther away is not
  /// the rod in the palm (the hand's inertia, the bias turning with the flange, a bump). Within
  /// the fingers' line: at 1.5 cm (until 2026-12-17) the wrench's error (≈ 1 N as the approach
  /// slows) read as contact with a thin rod 1.5 cm in front of the palm, beyond the fingers'
  /// line, and the closing fingers pushed it out of the hand (12 of 15 `not grasped` in
  /// `workspace`; docs/handover.md, "The anticipated grasp").
  double contact_distance = 0.008;
  /// A contact force above this while reaching, sustained for `push_time`, with the tracked
  /// object not within contact_distance of the grasp centre, is the hand pushing the rod (and
  /// the person's hand) where it cannot grasp it — the rod against the palm's edge, the reach
  /// pinned by the avoidance rows: the reach stops and starts over from rest (reason `pushed`)
  /// before the push reaches the world's 20 N limit [N], [s].
  double push_force = 8.0;
  double push_time = 0.05;  ///< [s]: see push_force
  /// The same with a finger within 1 cm of the tracked rod (the largest rod's capsule, the hand's
  /// closure as commanded) and the rod beyond the palm's capture distance: a finger pushing the
  /// rod beside the palm [N]. push_force let a finger push the rod, and the person's arm into the
  /// hand, from 1 to 11 N in 0.2 s (`random-0518`: `collision: robot_person`). While a finger is
  /// that near, the sensor's bias is not tared either (it took a finger's 14 N push for the bias in
  /// `random-0774`).
  double finger_push_force = 3.0;
  /// A contact force above contact_threshold while reaching, sustained for `press_time`, with
  /// the tracked object within the hand's capture radius (grasp.capture_distance) though not
  /// within contact_distance, is the palm pressing the rod at the edge of its grasp zone: the
  /// hand closes (passing starts, reason `contact`) instead of pressing the person's hand away
  /// (in the physics world 1.4 s at 3–7 N moved a person's hand 4 cm) [s].
  double press_time = 0.2;
  /// A contact force above contact_threshold while reaching, sustained for `press_beside_time`,
  /// with the tracked object beyond the capture radius, is the palm pressing the rod beside its
  /// centre, and the person's hand with it, below push_force: the reach backs off as for a push
  /// (reason `pushed`). In the physics world with the Franka driver's 20 N grasp force the palm of
  /// `workspace-0077` pressed a rod 2.3–4 cm beside its centre at 1–4 N for 0.75 s, moving the
  /// person's hand 2.1 cm before it closed (`pulled from the person`) [s]. 0.3 s, not 0.2: at
  /// 0.2 s `workspace-0011`'s reach backed off, re-reached and closed on a rod 2.5 cm from the
  /// grasp centre as tracked, which the missed-grasp check opened on, pulling.
  double press_beside_time = 0.3;
  /// The hand closed in passing(receive) with the tracked object (2 Hz low-passed) farther than
  /// this from the grasp centre for `withdraw_time` has missed it (the soft hand captures a rod
  /// within 2 cm): it opens and reaches again [m]. 2.5 cm, not 3: rods pushed out by the closing
  /// fingers (`workspace-0004`: 3.2–3.5 cm from the grasp centre) were tracked between 2.5 and
  /// 3 cm away and kept the hand closed on nothing until the passing timeout (-0004, -0882,
  /// -0968).
  double grasp_check_distance = 0.025;

  /// The free hand's wrench (its weight and the sensor's bias) is tared while the tool is farther
  /// than this from the tracked object (idle, and reaching until the final approach) [m].
  double tare_distance = 0.08;
  /// ... and farther than this from the tracked rod's axis, from avoidance.grip_far below to
  /// avoidance.rod_top above the grasp: a hand pressing the rod beside the grasp is not tared
  /// on [m].
  double tare_axis_distance = 0.05;

  /// Intent (the object offered, or withdrawn) is decided on the tracked position low-passed at
  /// this cut-off [Hz], and needs the object inside the workspace for `intent_enter_time` or
  /// outside it (by the hysteresis) for `intent_leave_time` without a break [s].
  double intent_filter_cutoff = 2.0;
  double intent_enter_time = 0.05;  ///< inside this long to count as offered [s]
  double intent_leave_time = 0.2;   ///< outside this long to count as withdrawn [s]
  /// An object inside the workspace is an offer only once it has come in from outside (by the
  /// hysteresis) or has moved at least `intent_motion` from where it was first seen still
  /// (its filtered position `intent_settle_time` after the tracker first saw it, or after the
  /// skill returned to idle): a rod a person merely holds at their side within the robot's reach
  /// is not reached for [m], [s].
  double intent_motion = 0.10;
  double intent_settle_time = 0.3;  ///< [s]: see intent_motion
  /// The reach aims at the tracked position low-passed at this cut-off [Hz].
  double tracker_filter_cutoff = 10.0;
  /// In passing, the object this far from the hand for `withdraw_time`: taken away, open, idle;
  /// the person's tracked hand this far from their grip: let go, the release check [m], [s].
  double withdraw_distance = 0.08;
  double withdraw_time = 0.1;  ///< [s]: see withdraw_distance

  bool robot_to_human = true;  ///< present the object and hand it back after retracting

  /// Joint configuration the robot retracts to with the object, and rests at [rad].
  Eigen::VectorXd retract_configuration;
  Eigen::VectorXd rest_configuration;  ///< where the robot rests (idle) [rad]
  /// Pose at which the robot presents the object to the person ({obj} of the held rod, in {w}).
  expr::Frame present_pose;

  /// The defaults (the paper's values; configurations and presenting pose for the Panda).
  Parameters();

  /// Throws baton::Error naming the parameter if a value is out of range (`source` names the file).
  void validate(std::string_view source = "parameters") const;
};

/// Reads a YAML parameter file over the defaults; keys not given keep their defaults.
Parameters load_parameters(const std::filesystem::path& file);
/// The same from a YAML text; `source` names it in errors.
Parameters parse_parameters(std::string_view yaml, std::string_view source = "<string>");

}  // namespace baton::handover
