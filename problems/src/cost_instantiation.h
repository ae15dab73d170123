// ReprojectionCostOf<P, C, M, B>::Evaluate and its explicit instantiation for one camera model
// (private to problems/src): costs_*.cc each instantiate some camera models, so the costs compile
// in parallel and GCC inlines each translation unit's few pose × camera compositions.
#pragma once

#include "reprojection.h"
#include "se3ba/problems/costs.h"

namespace se3ba {

template <Parameterization P, Convention C, class M, CameraBlock B>
bool ReprojectionCostOf<P, C, M, B>::Evaluate(double const* const* parameters, double* residuals,
                                              double** jacobians) const {
  using Pose = typename reprojection::PoseModelOf<P, C>::type;
  if constexpr (P == Parameterization::kSE3Chart) {
    Pose pose;
    pose.anchor = &this->anchor();
    pose.cached = this->cached();
    return reprojection::evaluate_reprojection<Pose, M, B>(this->observed_, parameters, residuals,
                                                           jacobians, pose);
  } else {
    return reprojection::evaluate_reprojection<Pose, M, B>(this->observed_, parameters, residuals,
                                                           jacobians);
  }
}

}  // namespace se3ba

#define SE3BA_INSTANTIATE_COST_PCB(P, C, M, B) \
  template class ReprojectionCostOf<Parameterization::P, Convention::C, M, CameraBlock::B>;
#define SE3BA_INSTANTIATE_COST_P(P, M)                     \
  SE3BA_INSTANTIATE_COST_PCB(P, kWorldToCamera, M, kSplit) \
  SE3BA_INSTANTIATE_COST_PCB(P, kWorldToCamera, M, kJoint) \
  SE3BA_INSTANTIATE_COST_PCB(P, kCameraPose, M, kSplit)    \
  SE3BA_INSTANTIATE_COST_PCB(P, kCameraPose, M, kJoint)
// Every analytic parameterization with camera model M.
#define SE3BA_INSTANTIATE_COSTS(M)           \
  SE3BA_INSTANTIATE_COST_P(kSE3, M)          \
  SE3BA_INSTANTIATE_COST_P(kSE3Quat, M)      \
  SE3BA_INSTANTIATE_COST_P(kSE3Decoupled, M) \
  SE3BA_INSTANTIATE_COST_P(kSE3Chart, M)     \
  SE3BA_INSTANTIATE_COST_P(kQuat, M)         \
  SE3BA_INSTANTIATE_COST_P(kQuatManifold, M) \
  SE3BA_INSTANTIATE_COST_P(kYPR, M)
