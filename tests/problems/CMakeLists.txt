se3ba_tests(LABEL problems LIBS se3ba::problems)
