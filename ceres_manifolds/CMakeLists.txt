se3ba_module(NAME se3ba_ceres EXPORT_NAME ceres DEPS se3ba_core Ceres::ceres)
