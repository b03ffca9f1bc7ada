# gait: WCPG, inverse kinematics, impedance + inverse dynamics, trunk stabilisation,
# phase estimation and the trot controller.
gaitlab_module(gait gaitlab_plant)
