#include "plant/plant.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace gaitlab {

using SimTK::Matrix;
using SimTK::Rotation;
using SimTK::SpatialVec;
using SimTK::Stage;
using SimTK::Transform;
using SimTK::Vec3;
using SimTK::Vector;

const char* StepStatusName(StepStatus s) {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kDiverged: return "diverged";
    case StepStatus::kIntegratorFailed: return "integrator_failed";
  }
  return "?";
}

namespace {

// All joint-space forces in one element (fewer force elements = cheaper realizations):
// the commanded torques, held in a discrete state variable and changed once per control tick;
// compliant limit stops, tau = -(k x + c xdot_in) beyond the limit (x = penetration,
// a linear damper inside the stop, never pulling back into the wall); and URDF joint damping.
class JointForces : public SimTK::Force::Custom::Implementation {
 public:
  using Joint = Plant::JointForceSpec;  // u filled once the topology is realized
  JointForces(const SimTK::GeneralForceSubsystem& forces, const std::vector<Joint>* joints, const LimitParams& limits,
              SimTK::DiscreteVariableIndex* index)
      : forces_(forces), joints_(*joints), k_(limits.stop_stiffness), d_(limits.stop_damping), index_(index) {}
  void realizeTopology(SimTK::State& state) const override {
    *index_ = forces_.allocateDiscreteVariable(state, Stage::Dynamics,
                                               new SimTK::Value<Vector>(Vector(int(joints_.size()), 0.0)));
  }
  void calcForce(const SimTK::State& state, SimTK::Vector_<SpatialVec>&, SimTK::Vector_<Vec3>&,
                 Vector& mobilityForces) const override {
    const double* tau = VectorData(SimTK::Value<Vector>::downcast(forces_.getDiscreteVariable(state, *index_)).get());
    const double* q = VectorData(state.getQ());
    const double* u = VectorData(state.getU());
    double* mobility = VectorData(mobilityForces);
    for (size_t j = 0; j < joints_.size(); ++j) {
      const Joint& J = joints_[j];
      const double qj = q[J.q], uj = u[J.u];
      double f = tau[j] - J.damping * uj;
      if (k_ > 0) {
        if (qj < J.lower) f += std::max(0.0, k_ * (J.lower - qj) - d_ * uj);
        else if (qj > J.upper) f -= std::max(0.0, k_ * (qj - J.upper) + d_ * uj);
      }
      mobility[J.u] += f;
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State& state) const override {
    double pe = 0;
    const Vector& q = state.getQ();
    for (const Joint& J : joints_) {
      const double qj = q[J.q];
      const double x = qj < J.lower ? J.lower - qj : (qj > J.upper ? qj - J.upper : 0.0);
      pe += 0.5 * k_ * x * x;
    }
    return pe;
  }

 private:
  const SimTK::GeneralForceSubsystem& forces_;
  const std::vector<Joint>& joints_;  // owned by the Plant
  double k_, d_;
  SimTK::DiscreteVariableIndex* index_;
};

SimTK::Inertia InertiaAboutOrigin(const BodySpec& b) {
  const Vec3& c = b.com_B;
  SimTK::Mat33 I = b.inertia_com_B - b.mass * SimTK::crossMat(c) * SimTK::crossMat(c);
  I = 0.5 * (I + ~I);
  return SimTK::Inertia(SimTK::SymMat33(I(0, 0), I(1, 0), I(1, 1), I(2, 0), I(2, 1), I(2, 2)));
}

std::unique_ptr<SimTK::Integrator> MakeIntegrator(const SimTK::MultibodySystem& system, const SimParams& sim) {
  const IntegratorInfo* info = FindIntegrator(sim.integrator);
  Require(info != nullptr, "sim.integrator '" + sim.integrator + "' is unknown");
  std::unique_ptr<SimTK::Integrator> integ;
  switch (info->kind) {
    case IntegratorKind::kSemiExplicitEuler:  // gaitlab's own (StepOwn); Simbody's is the same scheme
    case IntegratorKind::kSimbodySemiExplicitEuler:
      integ = std::make_unique<SimTK::SemiExplicitEulerIntegrator>(system, sim.step);
      break;
    case IntegratorKind::kSemiExplicitEuler2: integ = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system); break;
    case IntegratorKind::kExplicitEuler: integ = std::make_unique<SimTK::ExplicitEulerIntegrator>(system); break;
    case IntegratorKind::kRk2: integ = std::make_unique<SimTK::RungeKutta2Integrator>(system); break;
    case IntegratorKind::kRk3: integ = std::make_unique<SimTK::RungeKutta3Integrator>(system); break;
    case IntegratorKind::kRkm: integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system); break;
    case IntegratorKind::kRkf: integ = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(system); break;
    case IntegratorKind::kVerlet: integ = std::make_unique<SimTK::VerletIntegrator>(system); break;
    case IntegratorKind::kCpodes: integ = std::make_unique<SimTK::CPodesIntegrator>(system); break;
  }
  if (sim.IsFixedStep()) {
    integ->setFixedStepSize(sim.step);
  } else {
    integ->setAccuracy(sim.accuracy);
    integ->setMaximumStepSize(sim.step);
  }
  integ->setAllowInterpolation(false);
  return integ;
}

}  // namespace

// The implicit contact's reused quantities, for the feet in contact at the last refresh (slot):
// J (3m x nu, rows of the contact points' station Jacobians), G = M^-1 J' (nu x 3m) and
// W = J G (3m x 3m). Fixed-capacity matrices: no allocation per step.
struct Plant::Implicit {
  static constexpr int kMaxRows = 3 * 8;
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxRows>;
  using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
  std::vector<int> slot;      ///< per foot: its block in W, or -1
  Eigen::MatrixXd J;          ///< 3m x nu
  Eigen::MatrixXd G;          ///< nu x 3m
  Small W;
  double time = -SimTK::Infinity;
  long refreshes = 0;
  // Per-step scratch.
  std::vector<ContactSample> samples;
  std::vector<int> active;
  Small A;
  SmallVec rhs, dv;
  SimTK::Vector f, col;
};

Plant::~Plant() = default;

Plant::Plant(std::shared_ptr<const RobotModel> model, const PlantParams& params)
    : model_(std::move(model)), params_(params), matter_(system_), forces_(system_) {
  RequireValid(params_.contact);
  RequireValid(params_.ground);
  RequireValid(params_.limits);
  RequireValid(params_.sim);
  Require(model_ && !model_->bodies.empty(), "plant: empty robot model");

  gravity_ = SimTK::Force::Gravity(forces_, matter_, -SimTK::ZAxis, params_.sim.gravity);

  mobods_.resize(model_->bodies.size());
  for (size_t i = 0; i < model_->bodies.size(); ++i) {
    const BodySpec& b = model_->bodies[i];
    SimTK::Body::Rigid body(SimTK::MassProperties(b.mass, b.com_B, InertiaAboutOrigin(b)));
    const SimTK::MobilizedBody& parent =
        b.parent < 0 ? static_cast<const SimTK::MobilizedBody&>(matter_.Ground()) : matter_.getMobilizedBody(mobods_[b.parent]);
    SimTK::MobilizedBody& parent_mut = const_cast<SimTK::MobilizedBody&>(parent);
    switch (b.type) {
      case JointType::kFree:
        mobods_[i] = SimTK::MobilizedBody::Free(parent_mut, Transform(), body, Transform()).getMobilizedBodyIndex();
        break;
      case JointType::kWeld:
        mobods_[i] = SimTK::MobilizedBody::Weld(parent_mut, b.X_PJ, body, Transform()).getMobilizedBodyIndex();
        break;
      case JointType::kRevolute:
      case JointType::kContinuous: {  // Pin turns about the z axis of its frames
        const Rotation R_JF(b.axis_J, SimTK::ZAxis);
        mobods_[i] = SimTK::MobilizedBody::Pin(parent_mut, b.X_PJ * Transform(R_JF), body, Transform(R_JF))
                         .getMobilizedBodyIndex();
        break;
      }
      case JointType::kPrismatic: {  // Slider translates along the x axis of its frames
        const Rotation R_JF(b.axis_J, SimTK::XAxis);
        mobods_[i] = SimTK::MobilizedBody::Slider(parent_mut, b.X_PJ * Transform(R_JF), body, Transform(R_JF))
                         .getMobilizedBodyIndex();
        break;
      }
    }
  }

  joint_bodies_ = model_->JointBodies();
  for (int bi : joint_bodies_) {
    const BodySpec& b = model_->bodies[bi];
    joint_forces_.push_back({-1, -1, b.lower, b.upper, b.damping});
    effort_.push_back(params_.limits.saturate_effort ? b.effort * params_.limits.effort_fraction : SimTK::Infinity);
  }

  std::vector<ContactSphere> spheres;
  for (const FootSpec& f : model_->feet) spheres.push_back({mobods_[f.body], f.p_BS, f.radius});
  // The elastic-anchor model always exists: it answers the contact queries. When one of
  // Simbody's own contact models is chosen (for comparison), it applies no force itself.
  ContactParams query_params = params_.contact;
  contact_ = new FootContactForce(matter_, forces_, spheres, query_params, MakeTerrain(params_.ground));
  contact_->SetApplyForces(params_.contact.model == "elastic_anchor");

  SimTK::Force::Custom(forces_, contact_);
  AddSimbodyContact(spheres);
  SimTK::Force::Custom(forces_, new JointForces(forces_, &joint_forces_, params_.limits, &tau_index_));
  external_ = SimTK::Force::DiscreteForces(forces_, matter_);
  state_ = system_.realizeTopology();
  system_.realizeModel(state_);
  for (size_t j = 0; j < joint_bodies_.size(); ++j) {
    const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(mobods_[joint_bodies_[j]]);
    joint_u_.push_back(int(mb.getFirstUIndex(state_)));
    joint_forces_[j].u = joint_u_.back();
    joint_forces_[j].q = int(mb.getFirstQIndex(state_));
  }
  applied_tau_ = Vector(NumJoints(), 0.0);
  if (model_->bodies[0].type == JointType::kFree && !matter_.getUseEulerAngles(state_))
    base_quaternion_ = int(matter_.getMobilizedBody(mobods_[0]).getFirstQIndex(state_));
  if (FindIntegrator(params_.sim.integrator)->kind != IntegratorKind::kSemiExplicitEuler)
    integ_ = MakeIntegrator(system_, params_.sim);
  else if (params_.sim.implicit_contact && params_.contact.model == "elastic_anchor") {
    Require(NumFeet() <= 8, model_->source + ": the implicit contact damping handles at most 8 feet");
    implicit_ = std::make_unique<Implicit>();
    implicit_->slot.assign(NumFeet(), -1);
    implicit_->samples.resize(NumFeet());
  }
  touch_time_.assign(NumFeet(), SimTK::NaN);
  foot_samples_.resize(NumFeet());
  foot_sampled_.assign(NumFeet(), 0);
  StateChanged();
}

// Simbody's Hertz models take a "plane-strain modulus" E per material; two equal materials
// combine to an effective E* = E / 2^(3/2), so E = 2^(3/2) E* reproduces gaitlab's force law.
void Plant::AddSimbodyContact(const std::vector<ContactSphere>& spheres) {
  const ContactParams& c = params_.contact;
  if (c.model == "elastic_anchor") return;
  Require(contact_->Ground().IsPlane(), "contact.model = " + c.model + " needs ground.type = plane (a height field needs "
                                        "contact.model = elastic_anchor)");
  const double E = std::pow(2.0, 1.5) * c.stiffness;
  const SimTK::Rotation R_slope(params_.ground.slope, SimTK::YAxis);  // normal (-sin, 0, cos)
  if (c.model == "smooth_sphere") {
    // As Simbody's HalfSpace, the force's half space is x > 0 of its frame: turn x downwards.
    const SimTK::Transform X_GH(R_slope * SimTK::Rotation(SimTK::Pi / 2, SimTK::YAxis), Vec3(0, 0, params_.ground.height));
    for (const ContactSphere& sp : spheres) {
      SimTK::SmoothSphereHalfSpaceForce f(forces_);
      f.setParameters(E, c.dissipation, c.static_friction, c.dynamic_friction, 0.0, c.transition_velocity, 1e-5, 300, 50);
      f.setContactSphereBody(matter_.getMobilizedBody(sp.body));
      f.setContactSphereLocationInBody(sp.p_BS);
      f.setContactSphereRadius(sp.radius);
      f.setContactHalfSpaceBody(matter_.Ground());
      f.setContactHalfSpaceFrame(X_GH);
    }
    return;
  }
  // hunt_crossley: CompliantContactSubsystem with a HuntCrossleyForce.
  tracker_ = std::make_unique<SimTK::ContactTrackerSubsystem>(system_);
  compliant_ = std::make_unique<SimTK::CompliantContactSubsystem>(system_, *tracker_);
  compliant_->setTransitionVelocity(c.transition_velocity);
  const SimTK::ContactMaterial material(E, c.dissipation, c.static_friction, c.dynamic_friction, 0.0);
  // Simbody's HalfSpace occupies x > 0 of its frame: rotate so that it is the region below z = height.
  matter_.Ground().updBody().addContactSurface(
      SimTK::Transform(R_slope * SimTK::Rotation(SimTK::Pi / 2, SimTK::YAxis), Vec3(0, 0, params_.ground.height)),
      SimTK::ContactSurface(SimTK::ContactGeometry::HalfSpace(), material));
  for (const ContactSphere& sp : spheres)
    const_cast<SimTK::MobilizedBody&>(matter_.getMobilizedBody(sp.body))
        .updBody()
        .addContactSurface(SimTK::Transform(sp.p_BS), SimTK::ContactSurface(SimTK::ContactGeometry::Sphere(sp.radius), material));
}

const std::string& Plant::JointName(int j) const { return model_->bodies[joint_bodies_[j]].joint; }

int Plant::JointIndex(const std::string& name) const {
  for (int j = 0; j < NumJoints(); ++j)
    if (JointName(j) == name) return j;
  throw Error(model_->source + ": unknown joint '" + name + "'");
}

void Plant::ForgetQueries() const {
  if (feet_sampled_ > 0) std::fill(foot_sampled_.begin(), foot_sampled_.end(), 0);
  feet_sampled_ = 0;
  rpy_known_ = false;
}

void Plant::StateChanged() {
  ForgetQueries();
  if (integ_ && integ_ready_) {
    steps_before_ += integ_->getNumStepsTaken();
    evals_before_ += integ_->getNumRealizations();
    state_ = integ_->getState();
  }
  integ_ready_ = false;
  contact_->ResetAnchors(state_);
  if (implicit_) implicit_->time = -SimTK::Infinity;
  last_step_ = 0;
  std::fill(touch_time_.begin(), touch_time_.end(), SimTK::NaN);
}

void Plant::ResetTime() {
  StateChanged();
  state_.setTime(0);
}

void Plant::PreloadContact(int foot, const Vec3& F_G) {
  Require(!integ_ready_, "PreloadContact must follow a state change, before stepping");
  system_.realize(state_, Stage::Velocity);
  const ContactSample c = contact_->Sample(state_, foot);
  if (!c.in_contact) return;
  const SimTK::UnitVec3& n = c.normal_G;
  const double fn = ~F_G * n;
  if (fn <= 0) return;
  Vec3 ft = F_G - fn * n;
  const double cap = params_.contact.static_friction * fn;
  if (ft.norm() > cap) ft *= cap / ft.norm();
  ContactAnchor a;
  a.active = true;
  a.sliding = false;
  const Vec3 p_surface = c.p_GC - contact_->HeightAbove(c.p_GC) * n;
  a.p_GA = p_surface + ft * (params_.contact.stick_length / fn);  // F_t = -k_t (C - A), k_t = F_n / l
  contact_->SetAnchor(state_, foot, a);
  ForgetQueries();
}

void Plant::SetBasePose(const Transform& X_GB) {
  StateChanged();
  matter_.getMobilizedBody(mobods_[0]).setQToFitTransform(state_, X_GB);
}

void Plant::SetBaseVelocity(const SpatialVec& V_GB) {
  StateChanged();
  matter_.getMobilizedBody(mobods_[0]).setUToFitVelocity(state_, V_GB);
}

void Plant::SetJointPositions(const Vector& q) {
  Require(q.size() == NumJoints(),
          [&] { return "SetJointPositions: expected " + std::to_string(NumJoints()) + " values"; });
  StateChanged();
  for (int j = 0; j < NumJoints(); ++j) matter_.getMobilizedBody(mobods_[joint_bodies_[j]]).setOneQ(state_, 0, q[j]);
}

void Plant::SetJointVelocities(const Vector& qd) {
  Require(qd.size() == NumJoints(),
          [&] { return "SetJointVelocities: expected " + std::to_string(NumJoints()) + " values"; });
  StateChanged();
  for (int j = 0; j < NumJoints(); ++j) matter_.getMobilizedBody(mobods_[joint_bodies_[j]]).setOneU(state_, 0, qd[j]);
}

void Plant::PlaceOnGround(double clearance) {
  StateChanged();
  Require(model_->bodies[0].type == JointType::kFree, "PlaceOnGround needs a floating base");
  Require(NumFeet() > 0, model_->source + ": no contact spheres to place on the ground");
  system_.realize(state_, Stage::Position);
  double lowest = SimTK::Infinity;
  for (int i = 0; i < NumFeet(); ++i) {
    const ContactSphere& s = contact_->Sphere(i);
    const Vec3 p = matter_.getMobilizedBody(s.body).findStationLocationInGround(state_, s.p_BS);
    lowest = std::min(lowest, contact_->HeightAbove(p) - s.radius);
  }
  const SimTK::MobilizedBody& base = matter_.getMobilizedBody(mobods_[0]);
  Transform X = base.getBodyTransform(state_);
  // Along the normal under the base (the plane's normal; on a height field the local one).
  X.updP() += (clearance - lowest) * contact_->NormalBelow(X.p());
  base.setQToFitTransform(state_, X);
}

void Plant::SetBaseExternalForce(const Vec3& F_G) {
  SimTK::State& s = integ_ && integ_ready_ ? integ_->updAdvancedState() : state_;
  external_.setOneBodyForce(s, matter_.getMobilizedBody(mobods_[0]), SpatialVec(Vec3(0), F_G));
  if (integ_ && integ_ready_) integ_->reinitialize(Stage::Dynamics, false);
}

StepResult Plant::Step(const Vector& tau) {
  Require(tau.size() == NumJoints(), [&] { return "Step: expected " + std::to_string(NumJoints()) + " torques"; });
  const int nj = NumJoints();
  const double* t = VectorData(tau);
  for (int j = 0; j < nj; ++j) {
    if (!std::isfinite(t[j]))
      return {StepStatus::kDiverged, "non-finite torque commanded on joint '" + JointName(j) + "'"};
  }
  saturated_joints_ = 0;
  double* applied = VectorData(applied_tau_);
  for (int j = 0; j < nj; ++j) {
    applied[j] = std::clamp(t[j], -effort_[j], effort_[j]);
    saturated_joints_ += applied[j] != t[j];
  }
  if (!integ_) return StepOwn();
  ForgetQueries();  // the step changes the state (and the anchors first)
  try {
    // The tick in sim.anchor_updates intervals, the anchors updated before each: the force law
    // holds an anchor fixed over an interval, so a sliding foot drags it only at their ends.
    const double t0 = integ_ready_ ? integ_->getTime() : state_.getTime();
    const int intervals = params_.sim.anchor_updates;
    SimTK::State& start = integ_ready_ ? integ_->updAdvancedState() : state_;
    SimTK::Value<Vector>::updDowncast(forces_.updDiscreteVariable(start, tau_index_)).upd() = applied_tau_;
    for (int k = 1; k <= intervals; ++k) {
      SimTK::State& s = integ_ready_ ? integ_->updAdvancedState() : state_;
      system_.realize(s, Stage::Velocity);
      contact_->UpdateAnchors(s);
      if (integ_ready_) {
        integ_->reinitialize(Stage::Dynamics, false);
      } else {
        integ_->initialize(state_);
        integ_ready_ = true;
      }
      const double t_end = k == intervals ? t0 + params_.sim.control_period
                                          : t0 + params_.sim.control_period * k / intervals;
      while (integ_->getTime() < t_end - 1e-12) {
        integ_->stepTo(t_end);
        if (integ_->isSimulationOver())
          return {StepStatus::kIntegratorFailed,
                  std::string("integrator stopped: ") +
                      SimTK::Integrator::getTerminationReasonString(integ_->getTerminationReason())};
      }
    }
  } catch (const std::exception& e) {
    return {StepStatus::kIntegratorFailed, std::string("integrator failed at t = ") +
                                               std::to_string(integ_->getTime()) + " s: " + e.what()};
  }
  return CheckFinite(integ_->getState());
}

// Fixed-step semi-explicit (symplectic) Euler, the scheme of Simbody's
// SemiExplicitEulerIntegrator, written out so that a control tick costs exactly one
// realization per sub-step (no integrator re-initialisation when the torques change) and the
// friction anchors are updated at every sub-step:
//   u+ = u + k udot(q, u),   q+ = q + h N(q) u+,   quaternions renormalised,
// with the kick k = h, or (h_prev + h) / 2 in the first step after one of another size h_prev
// (a touch-down or sliding tick's sub-steps and the tick after them). The scheme is the leapfrog
// kick-drift with u held at half a step behind q (u stands for u(t - h/2)); a step-size change
// moves that offset, and the mean kick keeps it (variable-step Stormer-Verlet). A kick of h
// instead changes the energy by (h - h_prev) / 2 x the contact power at the change: an undamped
// ball dropped on the 1 ms plant bounced 5.6% higher every time (its impact at the 0.5 ms
// touch-down sub-steps, its rebound at 1 ms).
// The model must stay free of constraints (URDF trees have none).
StepResult Plant::StepOwn() {
  SimTK::State& s = state_;
  SimTK::Value<Vector>::updDowncast(forces_.updDiscreteVariable(s, tau_index_)).upd() = applied_tau_;
  int n = std::max(1, int(std::llround(params_.sim.control_period / params_.sim.step)));
  try {
    if (implicit_) {
      // The finer of the two splits that apply. TouchingDown also keeps each foot's touch time,
      // so it is asked every tick.
      int split = 1;
      if (params_.sim.touchdown_substeps > 1 && TouchingDown()) split = params_.sim.touchdown_substeps;
      if (params_.sim.sliding_substeps > split && contact_->AnySliding(s)) split = params_.sim.sliding_substeps;
      n *= split;
    }
    const double h = params_.sim.control_period / n;
    for (int i = 0; i < n; ++i) {
      system_.realize(s, Stage::Velocity);
      // The first sub-step starts from the state the controller read: its FootContact samples
      // (when it read every foot) are the ones the anchor update needs.
      contact_->UpdateAnchors(s, i == 0 && feet_sampled_ == NumFeet() ? &foot_samples_ : nullptr);
      ForgetQueries();
      // udot from the forces of the Dynamics stage. The model has no constraints, so this is
      // what realize(Acceleration) computes, at about 60% of its cost (measured).
      contact_->ClearLastSamples();
      system_.realize(s, Stage::Dynamics);
      matter_.calcAccelerationIgnoringConstraints(s, system_.getMobilityForces(s, Stage::Dynamics),
                                                  system_.getRigidBodyForces(s, Stage::Dynamics), udot_, A_GB_);
      // The kick: this step's h, or after a step of another size their mean (below).
      const double kick = last_step_ > 0 ? 0.5 * (last_step_ + h) : h;
      if (implicit_) ImplicitContact(s, kick, h);
      s.updU() += kick * udot_;
      matter_.multiplyByN(s, false, s.getU(), qdot_);
      s.updQ() += h * qdot_;
      s.updTime() += h;
      last_step_ = h;
      if (base_quaternion_ >= 0) {
        // The free base's quaternion back onto the unit sphere (what normalizeQuaternions does
        // for this model, without its extra Position realization: measured 44k instructions).
        double* q = &s.updQ()[base_quaternion_];
        const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int c = 0; c < 4; ++c) q[c] /= norm;
      }
    }
  } catch (const std::exception& e) {
    return {StepStatus::kIntegratorFailed,
            std::string("step failed at t = ") + std::to_string(s.getTime()) + " s: " + e.what()};
  }
  own_steps_ += n;
  return CheckFinite(s);
}

// Whether this tick holds a touch-down: a foot that will reach the ground within the tick at its
// current normal speed, or one that touched it less than sim.touchdown_time ago.
bool Plant::TouchingDown() {
  SimTK::State& s = state_;
  system_.realize(s, Stage::Velocity);
  bool out = false;
  for (int f = 0; f < NumFeet(); ++f) {
    const ContactSphere& sp = contact_->Sphere(f);
    const SimTK::MobilizedBody& b = matter_.getMobilizedBody(sp.body);
    const Vec3 p_GS = b.findStationLocationInGround(s, sp.p_BS);
    double height;
    SimTK::UnitVec3 n;
    contact_->Ground().Below(p_GS, &height, &n);
    const double clearance = height - sp.radius;
    if (clearance <= 0) {
      if (std::isnan(touch_time_[f])) touch_time_[f] = s.getTime();
      out = out || s.getTime() - touch_time_[f] < params_.sim.touchdown_time;
    } else {
      touch_time_[f] = SimTK::NaN;
      const double approach = -(~n * b.findStationVelocityInGround(s, sp.p_BS));
      out = out || clearance < approach * params_.sim.control_period;
    }
  }
  return out;
}

// The linearly implicit contact (plant.h notes): adds M^-1 J' dF to udot_, so that u + kick udot_
// is the step with the contact damping at the end-of-step velocity (with sim.implicit_stiffness
// the springs too, at the end-of-step position x + h v+).
void Plant::ImplicitContact(const SimTK::State& s, double kick, double h) {
  Implicit& im = *implicit_;
  const int nf = NumFeet();
  im.active.clear();
  bool refresh = s.getTime() - im.time >= params_.sim.inertia_refresh - 1e-12;
  // The contact element's samples of this state's Dynamics stage, where it computed them.
  const std::vector<ContactSample>* computed = contact_->LastSamples();
  for (int i = 0; i < nf; ++i) {
    im.samples[i] = computed ? (*computed)[i] : contact_->Sample(s, i);
    const ContactSample& c = im.samples[i];
    if (!c.in_contact) {
      im.slot[i] = -1;  // a foot that left contact refreshes W when it touches down again
      continue;
    }
    im.active.push_back(i);
    refresh = refresh || im.slot[i] < 0;
  }
  if (im.active.empty()) return;
  const int nu = s.getNU();
  if (refresh) {
    // W for the feet in contact now: 3 rows of J per foot (J' e_k), G = M^-1 J'.
    std::fill(im.slot.begin(), im.slot.end(), -1);
    const int m = int(im.active.size());
    im.J.resize(3 * m, nu);
    im.G.resize(nu, 3 * m);
    for (int k = 0; k < m; ++k) {
      const int foot = im.active[k];
      im.slot[foot] = k;
      const ContactSample& c = im.samples[foot];
      for (int a = 0; a < 3; ++a) {
        Vec3 e(0);
        e[a] = 1;
        matter_.multiplyByStationJacobianTranspose(s, contact_->Sphere(foot).body, c.p_BC, e, im.f);
        matter_.multiplyByMInv(s, im.f, im.col);
        const double* f = &im.f[0];
        const double* col = &im.col[0];
        for (int r = 0; r < nu; ++r) {
          im.J(3 * k + a, r) = f[r];
          im.G(r, 3 * k + a) = col[r];
        }
      }
    }
    im.W = im.J * im.G;
    im.time = s.getTime();
    ++im.refreshes;
  }
  // (I + h W D) dv = h J udot - h W KV over the active feet, then dF = -KV - D dv within the
  // force law.
  const int m = int(im.active.size());
  Eigen::Map<Eigen::VectorXd> udot(&udot_[0], nu);  // a SimTK Vector of its own is contiguous
  im.A.resize(3 * m, 3 * m);
  im.rhs.resize(3 * m);
  SimTK::Mat33 D[Implicit::kMaxRows / 3];
  Vec3 KV[Implicit::kMaxRows / 3];
  bool stick[Implicit::kMaxRows / 3] = {};
  // Assembles (I + h W D) dv = rhs and solves it; `stick` marks cone feet linearised with the
  // anchor's spring-damper (below).
  auto solve = [&] {
    for (int k = 0; k < m; ++k) {
      const int foot = im.active[k];
      const ContactSample& c = im.samples[foot];
      const SimTK::UnitVec3& n = c.normal_G;
      SimTK::Mat33 tt;  // I - n n', the tangent plane's projector
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) tt(r, q) = (r == q ? 1.0 : 0.0) - n[r] * n[q];
      // The tangential force scales with F_n (k_t = F_n / stick_length, the cap mu F_n), so the
      // normal damping acts on the whole force: dF/dv = -(c_n / F_n) F n' - c_t (I - n n').
      double c_t = c.tangential_damping, k_t = c.tangential_stiffness;
      if (stick[k]) {
        k_t = c.normal_force / params_.contact.stick_length;
        c_t = k_t * params_.contact.tangential_time;
      }
      D[k] = (c.normal_damping / c.normal_force) * c.force_G * ~SimTK::Vec3(n) + c_t * tt;
      // J udot with the reused J rows (the station moves little between refreshes).
      const int sk = im.slot[foot];
      for (int a = 0; a < 3; ++a) im.rhs(3 * k + a) = kick * im.J.row(3 * sk + a).dot(udot);
      // With sim.implicit_stiffness the stiffness too, at the end-of-step position x + h v+ (by
      // default the springs stay explicit, as semi-explicit Euler treats them: plant.h). The
      // anchor spring is stretched by h v_t+ more (dF = -k_t h (I - n n') v+) and the Hertz force
      // grows with the penetration,
      // dF_n/dd = 1.5 F_n / d, carrying the tangential force with it (dF = -(1.5 / d) F n' h v+).
      // The Hertz slope is taken at no less than 2% of the radius: at the first touch d -> 0 and
      // the tangent would overshoot. So dF = -KV - D dv with KV = K h v, D += h K.
      if (!params_.sim.implicit_stiffness) {
        KV[k] = Vec3(0);  // the springs explicit: their forces at the step's start are in udot
        continue;
      }
      const double kn = 1.5 / std::max(c.penetration, 0.02 * contact_->Sphere(foot).radius);
      const SimTK::Mat33 K = kn * c.force_G * ~SimTK::Vec3(n) + k_t * tt;
      D[k] += h * K;
      KV[k] = h * (K * c.velocity_G);
    }
    for (int k = 0; k < m; ++k) {
      const int sk = im.slot[im.active[k]];
      for (int l = 0; l < m; ++l) {
        const int sl = im.slot[im.active[l]];
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            double w_d = 0;  // (W D)_{ab} of block (k, l)
            for (int c = 0; c < 3; ++c) w_d += im.W(3 * sk + a, 3 * sl + c) * D[l](c, b);
            im.A(3 * k + a, 3 * l + b) = (k == l && a == b ? 1.0 : 0.0) + kick * w_d;
          }
        if (params_.sim.implicit_stiffness)  // KV is zero with the springs explicit
          for (int a = 0; a < 3; ++a)
            for (int c = 0; c < 3; ++c) im.rhs(3 * k + a) -= kick * im.W(3 * sk + a, 3 * sl + c) * KV[l][c];
      }
    }
    im.dv = im.A.partialPivLu().solve(im.rhs);
  };
  solve();
  // A foot on the friction cone has no tangential slope (the force is mu F_n whatever the slip),
  // so a light foot whose slip the cone force stops within the step overshoots through zero
  // slip (ANYmal B's shank at 1 ms: h mu F_n / m_foot = 0.65 m/s) and chatters, never slowing
  // below the transition velocity at which its anchor sticks again. Where the solve reverses a
  // cone foot's slip, that foot is solved again linearised with the anchor's spring-damper (its
  // force uncapped), and the force law below puts the result back on the cone.
  bool again = false;
  for (int k = 0; k < m; ++k) {
    const ContactSample& c = im.samples[im.active[k]];
    if (!c.capped) continue;
    const Vec3 dv(im.dv(3 * k), im.dv(3 * k + 1), im.dv(3 * k + 2));
    const Vec3 v1 = c.velocity_G + dv;
    const Vec3 slip1 = v1 - (~c.normal_G * v1) * c.normal_G;
    if (~slip1 * c.slip_velocity_G < 0) stick[k] = again = true;
  }
  if (again) solve();
  for (int k = 0; k < m; ++k) {
    const int foot = im.active[k];
    const ContactSample& c = im.samples[foot];
    const SimTK::UnitVec3& n = c.normal_G;
    const Vec3 dv(im.dv(3 * k), im.dv(3 * k + 1), im.dv(3 * k + 2));
    const Vec3 dF = -(D[k] * dv) - KV[k];
    // Within the force law: no pull, and the tangential force inside the friction cone.
    const double fn0 = c.normal_force;
    const double dfn = std::max(~n * dF, -fn0);
    const Vec3 ft0 = c.force_G - fn0 * n;
    Vec3 ft1 = ft0 + (dF - (~n * dF) * n);
    const double cap = (c.sliding ? params_.contact.dynamic_friction : params_.contact.static_friction) * (fn0 + dfn);
    const double mag = ft1.norm();
    if (mag > cap) ft1 *= cap / mag;
    const Vec3 df = dfn * n + (ft1 - ft0);
    udot += im.G.middleCols<3>(3 * im.slot[foot]) * Eigen::Vector3d(df[0], df[1], df[2]);
  }
}

StepResult Plant::CheckFinite(const SimTK::State& s) const {
  const int nq = s.getNQ(), nu = s.getNU();
  const double* q = VectorData(s.getQ());
  const double* u = VectorData(s.getU());
  for (int i = 0; i < nq; ++i)
    if (!std::isfinite(q[i])) return {StepStatus::kDiverged, "non-finite position at t = " + std::to_string(s.getTime()) + " s"};
  for (int i = 0; i < nu; ++i)
    if (!std::isfinite(u[i]) || std::abs(u[i]) > 1e3)
      return {StepStatus::kDiverged, "velocity " + std::to_string(u[i]) + " in mobility " + std::to_string(i) +
                                         " at t = " + std::to_string(s.getTime()) + " s"};
  return {};
}

StepResult Plant::Run(const Vector& tau, double duration) {
  const int ticks = TickCount(duration, params_.sim.control_period, "Plant::Run duration");
  for (int k = 0; k < ticks; ++k) {
    StepResult r = Step(tau);
    if (!r.ok()) return r;
  }
  return {};
}

int Plant::JointsInStop() const {
  const double* q = VectorData(State().getQ());
  int n = 0;
  for (const JointForceSpec& J : joint_forces_) n += q[J.q] < J.lower || q[J.q] > J.upper;
  return n;
}

bool HasFallen(const Plant& plant, double standing_height) {
  const Rpy rpy = plant.BaseRpy();
  const SimTK::Vec3 p = plant.BasePose().p();
  double dhdx, dhdy;
  const double ground = plant.Ground().Height(p[0], p[1], &dhdx, &dhdy);
  return p[2] - ground < 0.5 * standing_height || std::abs(rpy.roll) > 1 || std::abs(rpy.pitch) > 1;
}

long Plant::NumSteps() const {
  if (!integ_) return own_steps_;
  return steps_before_ + (integ_ready_ ? integ_->getNumStepsTaken() : 0);
}
long Plant::NumInertiaRefreshes() const { return implicit_ ? implicit_->refreshes : 0; }
long Plant::NumEvaluations() const {
  if (!integ_) return own_steps_;  // one realization to Acceleration per step
  return evals_before_ + (integ_ready_ ? integ_->getNumRealizations() : 0);
}

const SimTK::State& Plant::State() const { return integ_ready_ ? integ_->getState() : state_; }

// ---- queries ----
Transform Plant::BasePose() const {
  system_.realize(State(), Stage::Position);
  return Body(0).getBodyTransform(State());
}

Transform Plant::BodyPose(int body_index) const {
  system_.realize(State(), Stage::Position);
  return Body(body_index).getBodyTransform(State());
}

SpatialVec Plant::BaseVelocity() const {
  system_.realize(State(), Stage::Velocity);
  return Body(0).getBodyVelocity(State());
}

Rpy Plant::BaseRpy() const {
  if (rpy_known_) return rpy_;
  const Vec3 zyx = BasePose().R().convertThreeAxesRotationToThreeAngles(SimTK::BodyRotationSequence, SimTK::ZAxis,
                                                                          SimTK::YAxis, SimTK::XAxis);
  rpy_ = {zyx[2], zyx[1], zyx[0]};
  rpy_known_ = true;
  return rpy_;
}

Vector Plant::JointPositions() const {
  Vector q(NumJoints());
  JointPositions(&q);
  return q;
}

Vector Plant::JointVelocities() const {
  Vector u(NumJoints());
  JointVelocities(&u);
  return u;
}

void Plant::JointPositions(Vector* q) const {
  if (q->size() != NumJoints()) q->resize(NumJoints());
  const double* q_all = VectorData(State().getQ());
  double* out = VectorData(*q);
  for (int j = 0; j < NumJoints(); ++j) out[j] = q_all[joint_forces_[j].q];
}

void Plant::JointVelocities(Vector* qd) const {
  if (qd->size() != NumJoints()) qd->resize(NumJoints());
  const double* u_all = VectorData(State().getU());
  double* out = VectorData(*qd);
  for (int j = 0; j < NumJoints(); ++j) out[j] = u_all[joint_u_[j]];
}

Vec3 Plant::FootPosition(int foot) const {
  system_.realize(State(), Stage::Position);
  const ContactSphere& s = contact_->Sphere(foot);
  return matter_.getMobilizedBody(s.body).findStationLocationInGround(State(), s.p_BS);
}

Vec3 Plant::FootVelocity(int foot) const {
  system_.realize(State(), Stage::Velocity);
  const ContactSphere& s = contact_->Sphere(foot);
  return matter_.getMobilizedBody(s.body).findStationVelocityInGround(State(), s.p_BS);
}

Matrix Plant::FootJacobian(int foot) const {
  system_.realize(State(), Stage::Position);
  const ContactSphere& s = contact_->Sphere(foot);
  Matrix J;
  matter_.calcStationJacobian(State(), s.body, s.p_BS, J);
  return J;
}

ContactSample Plant::FootContact(int foot) const {
  Require(foot >= 0 && foot < NumFeet(), [&] { return "FootContact: no foot " + std::to_string(foot); });
  if (!foot_sampled_[foot]) {
    system_.realize(State(), Stage::Velocity);
    foot_samples_[foot] = contact_->Sample(State(), foot);
    foot_sampled_[foot] = 1;
    ++feet_sampled_;
  }
  return foot_samples_[foot];
}

Matrix Plant::MassMatrix() const {
  system_.realize(State(), Stage::Position);
  Matrix M;
  matter_.calcM(State(), M);
  return M;
}

namespace {
// The foot-force lists of the dynamics queries: one entry per foot (or none, where allowed).
void RequireOneForcePerFoot(const std::vector<Vec3>& foot_forces, int feet, bool allow_empty) {
  Require((allow_empty && foot_forces.empty()) || int(foot_forces.size()) == feet,
          [&] { return "foot force list must have one entry per foot (" + std::to_string(feet) + ")"; });
}
}  // namespace

const SimTK::Vector_<SpatialVec>& Plant::GravityAndFootForces(const std::vector<Vec3>& foot_forces) const {
  RequireOneForcePerFoot(foot_forces, NumFeet(), true);
  // Simbody's gravity element keeps its body forces cached per configuration.
  system_.realize(State(), Stage::Position);
  body_forces_ = gravity_.getBodyForces(State());
  if (!foot_forces.empty()) AddFootForces(foot_forces, &body_forces_);
  return body_forces_;
}

void Plant::AddFootForces(const std::vector<Vec3>& foot_forces, SimTK::Vector_<SpatialVec>* F) const {
  const SimTK::State& s = State();
  for (size_t f = 0; f < foot_forces.size(); ++f) {
    if (foot_forces[f] == Vec3(0)) continue;
    const ContactSphere& cs = contact_->Sphere(int(f));
    const Vec3 r = matter_.getMobilizedBody(cs.body).getBodyRotation(s) * cs.p_BS;
    (*F)[cs.body] += SpatialVec(r % foot_forces[f], foot_forces[f]);
  }
}

Vector Plant::FootForcesToGeneralized(const std::vector<Vec3>& foot_forces) const {
  Vector tau;
  FootForcesToGeneralized(foot_forces, &tau);
  return tau;
}

void Plant::FootForcesToGeneralized(const std::vector<Vec3>& foot_forces, Vector* tau) const {
  RequireOneForcePerFoot(foot_forces, NumFeet(), false);
  system_.realize(State(), Stage::Position);
  if (body_forces_.size() != matter_.getNumBodies()) body_forces_.resize(matter_.getNumBodies());
  body_forces_ = SpatialVec(Vec3(0), Vec3(0));
  AddFootForces(foot_forces, &body_forces_);
  matter_.multiplyBySystemJacobianTranspose(State(), body_forces_, *tau);
}

Vector Plant::BiasForces() const { return InverseDynamics(Vector(NumMobilities(), 0.0)); }

Vector Plant::InverseDynamics(const Vector& udot, const std::vector<Vec3>& foot_forces) const {
  Vector tau;
  InverseDynamics(udot, foot_forces, &tau);
  return tau;
}

void Plant::InverseDynamics(const Vector& udot, const std::vector<Vec3>& foot_forces, Vector* tau) const {
  Require(udot.size() == NumMobilities(),
          [&] { return "InverseDynamics: udot must have " + std::to_string(NumMobilities()) + " entries"; });
  system_.realize(State(), Stage::Velocity);
  if (zero_mobility_forces_.size() != NumMobilities()) zero_mobility_forces_ = Vector(NumMobilities(), 0.0);
  matter_.calcResidualForceIgnoringConstraints(State(), zero_mobility_forces_, GravityAndFootForces(foot_forces), udot,
                                               *tau);
}

Vector Plant::ForwardDynamics(const Vector& tau, const std::vector<Vec3>& foot_forces) const {
  Require(tau.size() == NumMobilities(),
          [&] { return "ForwardDynamics: tau must have " + std::to_string(NumMobilities()) + " entries"; });
  system_.realize(State(), Stage::Dynamics);  // calcAcceleration needs the articulated inertias
  Vector udot;
  SimTK::Vector_<SpatialVec> A_GB;
  matter_.calcAccelerationIgnoringConstraints(State(), tau, GravityAndFootForces(foot_forces), udot, A_GB);
  return udot;
}

double Plant::MechanicalPower() const {
  const Vector qd = JointVelocities();
  double p = 0;
  for (int j = 0; j < NumJoints(); ++j) p += std::abs(applied_tau_[j] * qd[j]);
  return p;
}

double Plant::TotalEnergy() const {
  system_.realize(State(), Stage::Dynamics);
  return system_.calcEnergy(State());
}

double Plant::TotalMass() const { return model_->TotalMass(); }

Vec3 Plant::CenterOfMass() const {
  system_.realize(State(), Stage::Position);
  return matter_.calcSystemMassCenterLocationInGround(State());
}

}  // namespace gaitlab
