// The shape of a bundle adjustment problem's reduced camera system S (the Schur complement of the
// points [Triggs00], docs/api.md) and of its Cholesky factor, from which camera pairs see a
// common point. It is computed before the solve and chooses Ceres' sparse linear algebra library
// for sparse_schur (choose_sparse_library_for_schur).
#pragma once

#include <ceres/types.h>

#include <cstdint>
#include <vector>

#include "se3ba/io/scene.h"

namespace se3ba {

struct ReducedCameraSystemShape {
  int num_cameras = 0;
  int num_points = 0;  // points seen by at least one camera
  // Camera blocks of S's lower triangle (diagonal included): pairs that see a common point.
  std::int64_t s_blocks = 0;
  // Camera blocks of its Cholesky factor L under an approximate minimum degree ordering (Eigen's
  // AMDOrdering, as Ceres orders S for eigen_sparse), and Σ_j c_j² over L's block column counts
  // c_j: the factorization's work in 6×6-block units.
  std::int64_t l_blocks = 0;
  double l_block_flops = 0;
};

// The shape of S for `num_cameras` cameras and these observations (camera and point indices; a
// point seen twice by one camera counts once). Cost Σ over points of (track length)².
ReducedCameraSystemShape reduced_camera_system_shape(
    int num_cameras, const std::vector<BalObservation>& observations);

// The library for sparse_schur. Ceres 2.1 orders SuiteSparse's problem with CAMD over points and
// cameras together, which scatters the order in which it evaluates the residuals (points in fill
// order, not in memory order); with eigen_sparse it keeps the points' order and orders only S.
// SuiteSparse's supernodal factorization is faster when L is dense, Eigen's simplicial one costs
// about the same when L is sparse, so: EIGEN_SPARSE when the factorization's work per point is
// small (l_block_flops ≤ kEigenSparseMaxBlockFlopsPerPoint · num_points), else SUITE_SPARSE.
// Figures: bench/RESULTS.md.
constexpr double kEigenSparseMaxBlockFlopsPerPoint = 1.0;
ceres::SparseLinearAlgebraLibraryType choose_sparse_library_for_schur(
    const ReducedCameraSystemShape& shape);

}  // namespace se3ba
