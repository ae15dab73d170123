find_package(BZip2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
se3ba_module(NAME se3ba_problems EXPORT_NAME problems DEPS se3ba_ceres PRIVATE_DEPS BZip2::BZip2)
