gaitlab_tests(gaitlab_gait)
