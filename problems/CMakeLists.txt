se3ba_module(NAME se3ba_problems EXPORT_NAME problems DEPS se3ba_ceres se3ba_io)
