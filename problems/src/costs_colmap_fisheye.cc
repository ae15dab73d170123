// The analytic costs with COLMAP's OPENCV_FISHEYE and FULL_OPENCV camera models.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(OpenCVFisheyeCameraModel)
SE3BA_INSTANTIATE_COSTS(FullOpenCVCameraModel)
}  // namespace se3ba
