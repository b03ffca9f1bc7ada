# learn: PI2, costs, rollouts, Ceres speed generalisation, gait tables.
gaitlab_module(learn gaitlab_gait Ceres::ceres Threads::Threads)
add_subdirectory(cli)
