#include "se3ba/problems/chart.h"

#include <cstddef>
#include <utility>

#include "se3ba/core/lie.h"

namespace se3ba {

ChartPoint chart_point(const ChartAnchor& anchor, const double* xi) {
  ChartPoint c;
  c.xi = Eigen::Map<const Vec6>(xi);
  const Vec3 rho = c.xi.head<3>();
  const Vec3 omega = c.xi.tail<3>();
  const Mat3 E = so3_exp(omega);  // (9.15)
  c.R = E * anchor.pose.leftCols<3>();
  c.rho_plus_pivot = rho + anchor.pivot;
  c.t = E * (anchor.pose.col(3) - anchor.pivot) + c.rho_plus_pivot;
  c.J_l = so3_left_jacobian(omega);
  return c;
}

PoseMat chart_to_pose(const ChartAnchor& anchor, const Vec6& xi) {
  const ChartPoint c = chart_point(anchor, xi.data());
  PoseMat D;
  D << c.R, c.t;
  return D;
}

Vec6 pose_to_chart(const ChartAnchor& anchor, const PoseMat& D) {
  const Mat3 R = D.leftCols<3>();
  const Mat3 R_a = anchor.pose.leftCols<3>();
  const Vec3 omega = so3_log(Mat3(R * R_a.transpose()));  // (9.16)-(9.17)
  Vec6 xi;
  xi << D.col(3) - anchor.pivot - so3_exp(omega) * (anchor.pose.col(3) - anchor.pivot), omega;
  return xi;
}

ChartCache::ChartCache(std::vector<ChartAnchor> anchors, const double* blocks, int stride)
    : anchors_(std::move(anchors)), points_(anchors_.size()), blocks_(blocks), stride_(stride) {
  for (int i = 0; i < num_cameras(); ++i)
    points_[i] = chart_point(anchors_[i], blocks_ + i * stride_);
}

// Every camera is checked, whatever new_evaluation_point says: a stale point only costs speed
// (the cost recomputes it), but checking 6 numbers per camera is cheaper than trusting the flag.
void ChartCache::PrepareForEvaluation(bool /*evaluate_jacobians*/, bool /*new_evaluation_point*/) {
  for (int i = 0; i < num_cameras(); ++i) {
    const double* xi = blocks_ + static_cast<ptrdiff_t>(i) * stride_;
    if (!points_[i].at(xi)) points_[i] = chart_point(anchors_[i], xi);
  }
}

}  // namespace se3ba
