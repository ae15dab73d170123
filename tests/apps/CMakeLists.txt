se3ba_tests(LABEL apps LIBS se3ba::problems)
