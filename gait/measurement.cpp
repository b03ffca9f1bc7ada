#include "gait/measurement.h"

#include "plant/terrain.h"

namespace gaitlab {

void MeasureRobot(const Plant& plant, const Legs& legs, double contact_force, RobotMeasurement* m) {
  m->time = plant.Time();
  m->X_GB = plant.BasePose();
  m->V_GB = plant.BaseVelocity();
  m->rpy = plant.BaseRpy();
  plant.JointPositions(&m->q);
  plant.JointVelocities(&m->qd);
  m->ground_height = plant.Ground().Height(m->X_GB.p()[0], m->X_GB.p()[1], &m->ground_dhdx, &m->ground_dhdy);
  for (int i = 0; i < kNumLegs; ++i) {
    const ContactSample c = plant.FootContact(legs.Foot(i));
    m->contact[i] = c.in_contact && c.normal_force > contact_force;
  }
}

}  // namespace gaitlab
