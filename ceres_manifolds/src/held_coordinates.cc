#include "se3ba/ceres/held_coordinates.h"

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <utility>

namespace se3ba {

HeldCoordinatesManifold::HeldCoordinatesManifold(std::unique_ptr<ceres::Manifold> base,
                                                 std::vector<int> held)
    : base_(std::move(base)) {
  for (int k = 0; k < base_->TangentSize(); ++k) {
    if (std::find(held.begin(), held.end(), k) == held.end()) free_.push_back(k);
  }
  assert(!free_.empty());
}

bool HeldCoordinatesManifold::Plus(const double* x, const double* delta,
                                   double* x_plus_delta) const {
  Eigen::VectorXd full = Eigen::VectorXd::Zero(base_->TangentSize());
  for (std::size_t k = 0; k < free_.size(); ++k) full[free_[k]] = delta[k];
  return base_->Plus(x, full.data(), x_plus_delta);
}

bool HeldCoordinatesManifold::PlusJacobian(const double* x, double* jacobian) const {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor full(base_->AmbientSize(), base_->TangentSize());
  if (!base_->PlusJacobian(x, full.data())) return false;
  Eigen::Map<RowMajor> J(jacobian, base_->AmbientSize(), TangentSize());
  for (int k = 0; k < TangentSize(); ++k) J.col(k) = full.col(free_[k]);
  return true;
}

bool HeldCoordinatesManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::VectorXd full(base_->TangentSize());
  if (!base_->Minus(y, x, full.data())) return false;
  for (int k = 0; k < TangentSize(); ++k) y_minus_x[k] = full[free_[k]];
  return true;
}

bool HeldCoordinatesManifold::MinusJacobian(const double* x, double* jacobian) const {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor full(base_->TangentSize(), base_->AmbientSize());
  if (!base_->MinusJacobian(x, full.data())) return false;
  Eigen::Map<RowMajor> J(jacobian, TangentSize(), base_->AmbientSize());
  for (int k = 0; k < TangentSize(); ++k) J.row(k) = full.row(free_[k]);
  return true;
}

std::unique_ptr<ceres::Manifold> make_held_coordinates_manifold(
    std::unique_ptr<ceres::Manifold> base, int ambient_size, const std::vector<int>& held) {
  if (held.empty()) return base;
  if (base == nullptr) return std::make_unique<ceres::SubsetManifold>(ambient_size, held);
  return std::make_unique<HeldCoordinatesManifold>(std::move(base), held);
}

}  // namespace se3ba
