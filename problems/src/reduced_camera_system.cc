#include "se3ba/problems/reduced_camera_system.h"

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace se3ba {
namespace {

// The observations grouped by key(o) in [0, num_keys): group k is items[start[k], start[k + 1]),
// value(o) of its observations in their order.
struct Grouping {
  std::vector<int> start, items;
};

template <typename Key, typename Value>
Grouping group_observations(int num_keys, const std::vector<BalObservation>& observations, Key key,
                            Value value) {
  Grouping g;
  g.start.assign(static_cast<std::size_t>(num_keys) + 1, 0);
  for (const BalObservation& o : observations) ++g.start[key(o) + 1];
  for (int k = 0; k < num_keys; ++k) g.start[k + 1] += g.start[k];
  g.items.resize(observations.size());
  std::vector<int> next(g.start.begin(), g.start.end() - 1);
  for (const BalObservation& o : observations) g.items[next[key(o)]++] = value(o);
  return g;
}

}  // namespace

ReducedCameraSystemShape reduced_camera_system_shape(
    int num_cameras, const std::vector<BalObservation>& observations) {
  if (num_cameras < 0) throw std::invalid_argument("reduced_camera_system_shape: num_cameras < 0");
  int num_points = 0;
  for (const BalObservation& o : observations) {
    if (o.camera < 0 || o.camera >= num_cameras || o.point < 0) {
      throw std::invalid_argument("reduced_camera_system_shape: observation of camera " +
                                  std::to_string(o.camera) + ", point " + std::to_string(o.point) +
                                  " is out of range");
    }
    num_points = std::max(num_points, o.point + 1);
  }
  // Each point's cameras and each camera's points (CSR), then S's lower triangle camera by camera.
  const Grouping point_cameras = group_observations(
      num_points, observations, [](const BalObservation& o) { return o.point; },
      [](const BalObservation& o) { return o.camera; });
  const Grouping camera_points = group_observations(
      num_cameras, observations, [](const BalObservation& o) { return o.camera; },
      [](const BalObservation& o) { return o.point; });

  ReducedCameraSystemShape shape;
  shape.num_cameras = num_cameras;
  for (int j = 0; j < num_points; ++j) {
    shape.num_points += point_cameras.start[j + 1] > point_cameras.start[j];
  }

  // S as a graph Laplacian plus the identity: SPD, with S's block pattern.
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<int> seen_by(num_cameras, -1);
  std::vector<int> degree(num_cameras, 0);
  for (int a = 0; a < num_cameras; ++a) {
    seen_by[a] = a;
    for (int k = camera_points.start[a]; k < camera_points.start[a + 1]; ++k) {
      const int point = camera_points.items[k];
      for (int m = point_cameras.start[point]; m < point_cameras.start[point + 1]; ++m) {
        const int b = point_cameras.items[m];
        if (b > a && seen_by[b] != a) {
          seen_by[b] = a;
          entries.emplace_back(b, a, -1.0);
          ++degree[a], ++degree[b];
        }
      }
    }
  }
  shape.s_blocks = static_cast<std::int64_t>(entries.size()) + num_cameras;
  for (int a = 0; a < num_cameras; ++a) entries.emplace_back(a, a, degree[a] + 1.0);
  if (num_cameras == 0) return shape;

  Eigen::SparseMatrix<double> S(num_cameras, num_cameras);
  S.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt(S);
  if (llt.info() != Eigen::Success) {
    throw std::runtime_error("reduced_camera_system_shape: factorization failed");
  }
  const Eigen::SparseMatrix<double> L = llt.matrixL();
  for (int j = 0; j < L.outerSize(); ++j) {
    const double c = static_cast<double>(L.outerIndexPtr()[j + 1] - L.outerIndexPtr()[j]);
    shape.l_blocks += static_cast<std::int64_t>(c);
    shape.l_block_flops += c * c;
  }
  return shape;
}

ceres::SparseLinearAlgebraLibraryType choose_sparse_library_for_schur(
    const ReducedCameraSystemShape& shape) {
  return shape.l_block_flops <= kEigenSparseMaxBlockFlopsPerPoint * shape.num_points
             ? ceres::EIGEN_SPARSE
             : ceres::SUITE_SPARSE;
}

}  // namespace se3ba
