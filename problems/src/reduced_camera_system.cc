#include "se3ba/problems/reduced_camera_system.h"

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace se3ba {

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
  // Each point's cameras (CSR), then S's lower triangle camera by camera.
  std::vector<int> point_start(num_points + 1, 0);
  for (const BalObservation& o : observations) ++point_start[o.point + 1];
  for (int j = 0; j < num_points; ++j) point_start[j + 1] += point_start[j];
  std::vector<int> point_cameras(observations.size());
  std::vector<int> fill(point_start.begin(), point_start.end() - 1);
  for (const BalObservation& o : observations) point_cameras[fill[o.point]++] = o.camera;
  std::vector<int> camera_start(num_cameras + 1, 0);
  for (const BalObservation& o : observations) ++camera_start[o.camera + 1];
  for (int i = 0; i < num_cameras; ++i) camera_start[i + 1] += camera_start[i];
  std::vector<int> camera_points(observations.size());
  fill.assign(camera_start.begin(), camera_start.end() - 1);
  for (const BalObservation& o : observations) camera_points[fill[o.camera]++] = o.point;

  ReducedCameraSystemShape shape;
  shape.num_cameras = num_cameras;
  for (int j = 0; j < num_points; ++j) shape.num_points += point_start[j + 1] > point_start[j];

  // S as a graph Laplacian plus the identity: SPD, with S's block pattern.
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<int> seen_by(num_cameras, -1);
  std::vector<int> degree(num_cameras, 0);
  for (int a = 0; a < num_cameras; ++a) {
    seen_by[a] = a;
    for (int k = camera_start[a]; k < camera_start[a + 1]; ++k) {
      const int point = camera_points[k];
      for (int m = point_start[point]; m < point_start[point + 1]; ++m) {
        const int b = point_cameras[m];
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
