// A Simbody plant built from a RobotModel: the multibody system on compliant ground, stepped
// at the control period with joint torques held between ticks, plus the dynamics queries a
// controller needs.
//
// One Plant per rollout: it owns its Simbody system, state and integrator, so plants run in
// parallel with no shared mutable state. The RobotModel is shared (const).
//
// Choosing the integrator (sim.integrator): the default is gaitlab's own fixed-step
// semi-explicit Euler at sim.step = 1 ms, one step per 1 ms control tick, with the foot contact
// forces integrated linearly implicitly (sim.implicit_contact, the default). With every force
// explicit (sim.implicit_contact = false, the default until the shipped tables were re-learned
// on the implicit step) it needs 0.5 ms, two dynamics evaluations per tick: at 1 ms the explicit
// contact damping of a light shank (~0.2 kg at its foot) leaves the stable range at touch-down
// and the run diverges.
//
// The implicit contact integrates the foot contact damping linearly implicitly, at about one
// evaluation per tick:
//
//   u+ = u + h udot(q, u) + h M^-1 J' dF,   dF = -D (v+ - v), clamped to the force law
//   (h the step's kick, plant.cpp StepOwn),
//
// J stacking the station Jacobians of the contact points in contact, v = J u their velocities,
// D the damping (ContactSample::normal_damping / tangential_damping, with the tangential force
// carried along by F_n): the contact force is the one at the end-of-step velocity, its springs
// (Hertz, anchor) at the step's start as in semi-explicit Euler. On the feet,
// (I + h W D) dv = h J udot with W = J M^-1 J' their apparent inverse inertia: a contact mode's
// damping is stable at any h w d, and its spring while h^2 k / m < 4 + 2 h c / m (the derived
// step checks it, gait/robot_defaults.h; HyQ's, ANYmal B's and Solo12's feet are far inside at
// 1 ms). sim.implicit_stiffness also takes the springs at the end-of-step position,
// dF = -K h v+ - D (v+ - v) with K the Hertz slope 1.5 F_n / d and the anchor spring k_t, i.e.
// D' = D + h K and a right-hand side - h W K h v: stable at any step, but backward Euler on the
// springs, which damps each contact oscillation by a factor 1 / (1 + h^2 k / m) in energy per
// step (an undamped ball barely bounces). That was the default until 2026-12-24: its light feet
// slid too little at 1 ms (ANYmal B's trot-pattern stance slip 13.5 mm against rk3's 15.3,
// bounces merged), and without the extra numerical damping they match (README, "Contact
// accuracy at 1 ms").
// W, J and M^-1 J' come from Simbody's operators (multiplyByStationJacobianTranspose,
// multiplyByMInv, 3 per foot in contact) and are reused for sim.inertia_refresh seconds, or
// recomputed at once when a foot touches down. Its price, measured before it became the
// default: in HyQ's closed loop the 1 ms step is rougher than rk3 (5 seeds at 1 m/s: max roll
// 0.069 ± 0.007 rad against 0.038 ± 0.001, CoT spread ×4), with the damping alone implicit as
// much as with the stiffness too. A foot on the friction cone has no tangential slope in D (the
// force is mu F_n whatever the slip); where the solve reverses such a foot's slip within the
// step (a light foot whose cone force stops it: ANYmal B's shank, h mu F_n / m = 0.65 m/s at
// 1 ms, chattered at ±0.7 m/s until its knee diverged at 0.261 s), it is solved again
// linearised with the anchor's spring-damper and put back on the cone by the force law.
// A tick that holds a touch-down (a foot reaching the ground within it, or in its first
// sim.touchdown_time of contact) is split into sim.touchdown_substeps steps: a 1 ms step
// resolves the ~6 ms Hertz impact of a swinging foot coarsely (the foot skids on a jumpy normal
// force). In a trot that is 5-15% of the ticks (`gaitlab bench` prints evaluations per tick).
// The window (10 ms) outlasts a bouncing foot's contact: the change back to 1 ms steps, where
// it falls inside a contact oscillation, moves its energy by O((h w)^2) (the leapfrog's
// modified energy depends on h; the mean kick of StepOwn takes out the O(h) part), always at
// the same phase of each bounce: an undamped 1 kg ball dropped 5 cm gained 13% of its energy
// over nine bounces with a 5 ms window, and keeps its apex within 0.4% with 10 ms.
// sim.sliding_substeps does the same for a tick that starts with a foot's anchor sliding (off by
// default: where feet reach the cone often, as HyQ's in the closed loop at 1 m/s, it costs about
// half the speed; README, "Contact accuracy at 1 ms").
//
// Use "rkm" (Runge-Kutta-Merson, error-controlled, sim.accuracy) for reference solutions;
// "cpodes" restarts at every torque change and is slow under 1 kHz control. The Simbody
// integrators are stepped through SimTK::Integrator, in sim.anchor_updates intervals per tick
// with the friction anchors updated before each: the force law holds an anchor fixed over an
// interval, so at one update per tick a light foot's slip crosses the anchor's transition speed
// between two updates and it keeps sliding (ANYmal B's trot pattern on rk3: 55.5 mm mean stance
// slip at 1 update, 20.3 at 20, where the fixed-step plant at 0.1 ms steps gives the same; see
// kReferenceAnchorUpdates). The fixed-step plant updates them every step.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "Simbody.h"
#include "plant/contact.h"
#include "plant/params.h"
#include "plant/robot_model.h"

namespace gaitlab {

enum class StepStatus { kOk, kDiverged, kIntegratorFailed };
const char* StepStatusName(StepStatus s);

struct StepResult {
  StepStatus status = StepStatus::kOk;
  std::string message;  ///< why, when status != kOk
  bool ok() const { return status == StepStatus::kOk; }
};

/// Trunk roll, pitch, yaw (rad): R_GB = Rz(yaw) Ry(pitch) Rx(roll).
struct Rpy {
  double roll = 0, pitch = 0, yaw = 0;
};

class Plant;
/// The fall test of trot runs and plant benchmarks: the trunk below half its standing height
/// (`standing_height`, m, base origin above the ground under it) or rolled or pitched beyond 1 rad.
bool HasFallen(const Plant& plant, double standing_height);
/// The elements of a SimTK Vector that owns them, or of a State's q or u (contiguous), or null
/// for an empty one: per-tick loops read and write through these because SimTK's operator[] is
/// an out-of-line, index-checked call in Debian's build.
inline const double* VectorData(const SimTK::Vector& v) { return v.size() > 0 ? &v[0] : nullptr; }
inline double* VectorData(SimTK::Vector& v) { return v.size() > 0 ? &v[0] : nullptr; }

class Plant {
 public:
  /// Joint-space force parameters per joint (q and u index, limits in rad or m, damping).
  struct JointForceSpec {
    int q, u;
    double lower, upper, damping;
  };

  Plant(std::shared_ptr<const RobotModel> model, const PlantParams& params);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  const RobotModel& Model() const { return *model_; }
  const PlantParams& Params() const { return params_; }
  int NumJoints() const { return static_cast<int>(joint_bodies_.size()); }
  int NumFeet() const { return contact_->NumSpheres(); }
  int NumMobilities() const { return state_.getNU(); }
  const std::string& JointName(int j) const;
  int JointIndex(const std::string& name) const;  ///< throws naming the joint if unknown
  const BodySpec& JointSpec(int j) const { return model_->bodies[joint_bodies_[j]]; }
  /// Index in the mobility vector u of joint j.
  int JointU(int j) const { return joint_u_[j]; }

  // ---- setting the state (contact history is cleared; ResetTime() sets the time to 0) ----
  void SetBasePose(const SimTK::Transform& X_GB);
  void SetBaseVelocity(const SimTK::SpatialVec& V_GB);  ///< (angular, linear) in G
  void SetJointPositions(const SimTK::Vector& q);
  void SetJointVelocities(const SimTK::Vector& qd);
  /// Lowers/raises a floating base so that the lowest contact sphere has `clearance` (m, may be
  /// negative = penetration) above the ground.
  void PlaceOnGround(double clearance);
  void ResetTime();
  /// Starts sphere `foot` in sticking contact carrying the ground force F_G (N, in G) at its
  /// current penetration: its friction anchor is placed where the elastic spring pulls with
  /// the tangential part of F_G (capped at mu_s F_n). Call after the last pose change.
  void PreloadContact(int foot, const SimTK::Vec3& F_G);

  /// External force (N, in G) applied at the base origin until changed (e.g. a push).
  void SetBaseExternalForce(const SimTK::Vec3& F_G);

  // ---- stepping ----
  /// Advances one control period with `tau` (Nm per joint) held, saturated at effort limits.
  StepResult Step(const SimTK::Vector& tau);
  /// Advances `duration` seconds of control ticks with the same torques.
  StepResult Run(const SimTK::Vector& tau, double duration);
  double Time() const { return State().getTime(); }
  const SimTK::State& State() const;
  /// Integrator steps taken and dynamics evaluations (realizations) since construction.
  long NumSteps() const;
  long NumEvaluations() const;
  /// Recomputations of the feet's apparent inertia by the implicit contact (sim.implicit_contact).
  long NumInertiaRefreshes() const;

  // ---- queries (current state) ----
  SimTK::Transform BasePose() const;
  /// X_GB of body `body_index` (RobotModel::bodies order; 0 = the base).
  SimTK::Transform BodyPose(int body_index) const;
  SimTK::SpatialVec BaseVelocity() const;  ///< (angular, linear) in G
  Rpy BaseRpy() const;
  SimTK::Vector JointPositions() const;
  SimTK::Vector JointVelocities() const;
  /// The same into *q (*qd), resized to NumJoints() if it is not: no allocation per call on a
  /// vector that is reused (the control loop's reads).
  void JointPositions(SimTK::Vector* q) const;
  void JointVelocities(SimTK::Vector* qd) const;
  const SimTK::Vector& AppliedTorques() const { return applied_tau_; }
  /// Joints whose commanded torque the effort limit clipped on the last Step (0 with
  /// limits.saturate_effort off).
  int SaturatedJoints() const { return saturated_joints_; }
  /// Joints now beyond their URDF limits, i.e. inside their compliant stop (reads q only).
  int JointsInStop() const;
  SimTK::Vec3 FootPosition(int foot) const;  ///< sphere centre, in G
  SimTK::Vec3 FootVelocity(int foot) const;
  /// 3 x nu station Jacobian of foot (sphere centre) in G.
  SimTK::Matrix FootJacobian(int foot) const;
  ContactSample FootContact(int foot) const;
  SimTK::Matrix MassMatrix() const;
  /// Coriolis, centrifugal and gravity generalized forces h(q,u): M udot + h = tau.
  SimTK::Vector BiasForces() const;
  /// Generalized forces tau (nu) that produce udot, given forces on the feet (N, in G, applied
  /// at the sphere centres) and gravity; no contact model, stops or damping.
  SimTK::Vector InverseDynamics(const SimTK::Vector& udot,
                                const std::vector<SimTK::Vec3>& foot_forces = {}) const;
  /// The same into *tau (no allocation once *tau has nu entries).
  void InverseDynamics(const SimTK::Vector& udot, const std::vector<SimTK::Vec3>& foot_forces,
                       SimTK::Vector* tau) const;
  /// The generalized forces J' f (nu) of forces on the feet (N, in G, one per foot, applied at
  /// the sphere centres): one Simbody multiplyBySystemJacobianTranspose.
  SimTK::Vector FootForcesToGeneralized(const std::vector<SimTK::Vec3>& foot_forces) const;
  void FootForcesToGeneralized(const std::vector<SimTK::Vec3>& foot_forces, SimTK::Vector* tau) const;
  /// udot from generalized forces tau (nu), gravity and the given foot forces only.
  SimTK::Vector ForwardDynamics(const SimTK::Vector& tau,
                                const std::vector<SimTK::Vec3>& foot_forces = {}) const;
  /// Sum over joints of |tau_i qdot_i| with the applied torques (W).
  double MechanicalPower() const;
  double TotalEnergy() const;  ///< kinetic + gravity + contact potential (J)
  double TotalMass() const;
  double Weight() const { return TotalMass() * params_.sim.gravity; }
  SimTK::Vec3 CenterOfMass() const;
  /// Signed height of p above the ground along the local normal (plant/terrain.h, Terrain::Below).
  double HeightAboveGround(const SimTK::Vec3& p_G) const { return contact_->HeightAbove(p_G); }
  /// The ground's normal under p (a constant on the plane).
  SimTK::UnitVec3 GroundNormal(const SimTK::Vec3& p_G) const { return contact_->NormalBelow(p_G); }
  const Terrain& Ground() const { return contact_->Ground(); }

  /// Direct access for advanced use (e.g. state mutation in tests).
  const SimTK::MultibodySystem& System() const { return system_; }
  const SimTK::SimbodyMatterSubsystem& Matter() const { return matter_; }
  const SimTK::MobilizedBody& Body(int body_index) const { return matter_.getMobilizedBody(mobods_[body_index]); }

 private:
  void Realize(SimTK::Stage stage) const { system_.realize(state_, stage); }
  void StateChanged();
  StepResult StepOwn();
  /// The implicit contact's change of udot_ in state s for a step h (notes at the top).
  void ImplicitContact(const SimTK::State& s, double kick, double h);
  bool TouchingDown();
  void AddSimbodyContact(const std::vector<ContactSphere>& spheres);
  StepResult CheckFinite(const SimTK::State& s) const;
  /// Gravity's body forces plus the given foot forces, in body_forces_ (valid until the next call).
  const SimTK::Vector_<SimTK::SpatialVec>& GravityAndFootForces(const std::vector<SimTK::Vec3>& foot_forces) const;
  void AddFootForces(const std::vector<SimTK::Vec3>& foot_forces, SimTK::Vector_<SimTK::SpatialVec>* F) const;

  std::shared_ptr<const RobotModel> model_;
  PlantParams params_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::Force::Gravity gravity_;
  std::vector<SimTK::MobilizedBodyIndex> mobods_;  ///< per RobotModel body
  std::vector<int> joint_bodies_;                   ///< RobotModel body index per joint
  std::vector<int> joint_u_;
  std::vector<double> effort_;
  std::vector<JointForceSpec> joint_forces_;  ///< read by the joint force element
  FootContactForce* contact_ = nullptr;  ///< owned by the force subsystem
  SimTK::DiscreteVariableIndex tau_index_;
  SimTK::Force::DiscreteForces external_;
  SimTK::Vector applied_tau_;
  int saturated_joints_ = 0;
  mutable SimTK::State state_;
  std::unique_ptr<SimTK::ContactTrackerSubsystem> tracker_;      ///< only for contact.model = hunt_crossley
  std::unique_ptr<SimTK::CompliantContactSubsystem> compliant_;
  std::unique_ptr<SimTK::Integrator> integ_;
  bool integ_ready_ = false;
  long own_steps_ = 0;
  double last_step_ = 0;  ///< s, StepOwn's last step (0: none since the state was set)
  SimTK::Vector qdot_, udot_;
  SimTK::Vector_<SimTK::SpatialVec> A_GB_;
  // Scratch of the const dynamics queries, reused so that the controller's per-tick queries do
  // not allocate (a Plant is used by one thread at a time, as its Simbody state's cache is).
  mutable SimTK::Vector_<SimTK::SpatialVec> body_forces_;
  mutable SimTK::Vector zero_mobility_forces_;
  // Queries of this state that the control loop repeats, kept until the state or the anchors
  // change (ForgetQueries): the feet's contact samples (FootContact, reused by the next step's
  // anchor update) and the trunk's angles.
  void ForgetQueries() const;
  mutable std::vector<ContactSample> foot_samples_;
  mutable std::vector<char> foot_sampled_;
  mutable int feet_sampled_ = 0;
  mutable Rpy rpy_;
  mutable bool rpy_known_ = false;
  long steps_before_ = 0, evals_before_ = 0;
  struct Implicit;  ///< the implicit contact's reused apparent inertia (plant.cpp)
  std::unique_ptr<Implicit> implicit_;
  int base_quaternion_ = -1;  ///< q index of the free base's quaternion (-1: none)
  std::vector<double> touch_time_;  ///< per foot: when its contact began (NaN in the air)
};

}  // namespace gaitlab
