// A manifold with some of another manifold's tangent coordinates held at zero (a gauge: e.g. the
// translation's x of one camera pose, as COLMAP's bundle adjuster fixes it).
//
//   Plus(x, δ) = base.Plus(x, E·δ),  PlusJacobian(x) = base.PlusJacobian(x)·E,
//   Minus(y, x) = Eᵀ·base.Minus(y, x),  E = the identity with the held columns removed.
//
// For a Euclidean base this is ceres::SubsetManifold, which make_held_coordinates_manifold
// returns then.
#pragma once

#include <ceres/manifold.h>

#include <memory>
#include <vector>

namespace se3ba {

class HeldCoordinatesManifold final : public ceres::Manifold {
 public:
  // `held`: distinct tangent indices of `base`, fewer than its tangent size.
  HeldCoordinatesManifold(std::unique_ptr<ceres::Manifold> base, std::vector<int> held);

  int AmbientSize() const override { return base_->AmbientSize(); }
  int TangentSize() const override { return static_cast<int>(free_.size()); }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;

 private:
  std::unique_ptr<ceres::Manifold> base_;
  std::vector<int> free_;  // base tangent index of each of our tangent coordinates
};

// HeldCoordinatesManifold(base, held), or ceres::SubsetManifold(ambient_size, held) when `base`
// is null (Euclidean), or `base` itself when nothing is held.
std::unique_ptr<ceres::Manifold> make_held_coordinates_manifold(
    std::unique_ptr<ceres::Manifold> base, int ambient_size, const std::vector<int>& held);

}  // namespace se3ba
