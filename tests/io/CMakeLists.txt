se3ba_tests(LABEL io LIBS se3ba::problems)
