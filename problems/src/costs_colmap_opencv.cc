// The analytic costs with COLMAP's OPENCV camera model.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(OpenCVCameraModel)
}  // namespace se3ba
