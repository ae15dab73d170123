// The rig costs with COLMAP's OPENCV_FISHEYE and FULL_OPENCV camera models.
#include "rig_cost.h"

namespace se3ba {
SE3BA_INSTANTIATE_RIG_COSTS(OpenCVFisheyeCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(FullOpenCVCameraModel)
}  // namespace se3ba
