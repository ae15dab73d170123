# apps tests (label apps): each *_test.cc here is a gtest executable apps_<stem>, linked with the
# apps' own library, and told where the built tools are. The tools are built first.
# real_data_test.cc runs on ../shared/data/bal (skips when absent) under the label apps_real,
# registered as one ctest test with a timeout.
se3ba_tests(LABEL apps LIBS se3ba_apps TIMEOUT 120
  DEFINITIONS
    SE3BA_BA_SOLVE="$<TARGET_FILE:ba_solve>"
    SE3BA_BA_COMPARE="$<TARGET_FILE:ba_compare>"
    SE3BA_BAL_TOOL="$<TARGET_FILE:bal_tool>"
  DEPENDS ba_solve ba_compare bal_tool
  UNDISCOVERED real_data_test)
add_test(NAME apps_real_data COMMAND apps_real_data_test)
set_tests_properties(apps_real_data PROPERTIES LABELS apps_real TIMEOUT 600)
