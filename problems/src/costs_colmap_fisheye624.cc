// The analytic costs with COLMAP's RAD_TAN_THIN_PRISM_FISHEYE camera model.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(RadTanThinPrismFisheyeCameraModel)
}  // namespace se3ba
