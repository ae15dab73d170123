se3ba_tests(LABEL core LIBS se3ba::core)
