# se3ba::io: scene types and their files (BAL, PLY, atomic output, bzip2). Eigen and libbz2 only.
find_package(BZip2 REQUIRED)
se3ba_module(NAME se3ba_io EXPORT_NAME io DEPS se3ba_core PRIVATE_DEPS BZip2::BZip2)
