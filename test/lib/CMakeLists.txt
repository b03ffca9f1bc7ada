gaitlab_tests(gaitlab_lib)
