// Plant parameters and scenario inputs that once ran silently wrong or failed naming nothing:
// each is now rejected with one line naming the field.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "plant/params.h"
#include "plant/plant.h"
#include "plant/scenarios.h"
#include "test/expect_error.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

using test_util::ExpectErrorNaming;
using test_util::Hyq;

std::string Why(const SimParams& s) {
  std::string why;
  EXPECT_FALSE(s.IsValid(&why));
  return why;
}

// 0.5 ms / 1e-300 sub-steps overflowed int and ran as if sim.step were the control period.
TEST(SimParams, StepFarBelowTheControlPeriodIsRejected) {
  SimParams s;
  s.step = 1e-300;
  EXPECT_NE(Why(s).find("sim.step"), std::string::npos);
  s.step = s.control_period * 1e-6;  // the smallest accepted: 1e6 sub-steps per tick
  EXPECT_TRUE(s.IsValid(nullptr));
}

TEST(SimParams, ControlPeriodTooSmallToCountTicksIsRejected) {
  SimParams s;
  s.control_period = 1e-300;
  s.step = 1e-300;
  EXPECT_NE(Why(s).find("sim.control_period"), std::string::npos);
}

TEST(SimParams, EveryIntegratorInTheTableIsAcceptedAndOthersAreNot) {
  for (const IntegratorInfo& i : Integrators()) {
    SimParams s;
    s.integrator = i.name;
    EXPECT_TRUE(s.IsValid(nullptr)) << i.name;
    EXPECT_EQ(s.IsFixedStep(), i.fixed_step) << i.name;
    EXPECT_NE(IntegratorNames().find(i.name), std::string::npos);
  }
  SimParams s;
  s.integrator = "rk4";
  EXPECT_NE(Why(s).find("sim.integrator"), std::string::npos);
}

TEST(TickCount, RoundsAndRejectsCountsBeyondInt) {
  EXPECT_EQ(TickCount(0.3, 1e-3, "x"), 300);
  EXPECT_EQ(TickCount(0.3, 2e-3, "x"), 150);
  ExpectErrorNaming([] { TickCount(1e9, 1e-3, "duration"); }, {"duration"}, true);
  ExpectErrorNaming([] { TickCount(std::nan(""), 1e-3, "duration"); }, {"duration"}, true);
  ExpectErrorNaming([] { TickCount(-1, 1e-3, "duration"); }, {"duration"}, true);
}

TEST(ContactParams, StiffnessBeyondPhysicalRangeIsRejectedBeforeSimbodySeesIt) {
  PlantParams p;
  p.contact.stiffness = 1e308;
  ExpectErrorNaming([&] { Plant plant(Hyq(), p); }, {"contact.stiffness"}, true);
  p.contact.stiffness = 1e11;  // steel on steel
  EXPECT_TRUE(p.contact.IsValid(nullptr));
}

TEST(RunDrop, NonFiniteOrNonPositiveHeightIsRejected) {
  for (double h : {std::nan(""), std::numeric_limits<double>::infinity(), 0.0, -0.1})
    ExpectErrorNaming([&] { RunDrop(Hyq(), PlantParams{}, h, 0.01); }, {"drop height"}, true);
}

}  // namespace
}  // namespace gaitlab
