se3ba_tests(LABEL ceres LIBS se3ba::ceres)
