// The reduced camera system's shape (S's and its Cholesky factor's camera blocks) on graphs whose
// fill is known for every elimination order, and the sparse library chosen from it.
#include "se3ba/problems/reduced_camera_system.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace se3ba {
namespace {

BalObservation observation(int camera, int point) {
  BalObservation o;
  o.camera = camera;
  o.point = point;
  return o;
}

// `points_per_pair` points seen by cameras i and i + 1: S is a path, which a minimum degree
// order factors without fill.
std::vector<BalObservation> path(int num_cameras, int points_per_pair = 1) {
  std::vector<BalObservation> observations;
  for (int i = 0; i + 1 < num_cameras; ++i) {
    for (int k = 0; k < points_per_pair; ++k) {
      observations.push_back(observation(i, i * points_per_pair + k));
      observations.push_back(observation(i + 1, i * points_per_pair + k));
    }
  }
  return observations;
}

TEST(ReducedCameraSystemTest, APathHasNoFill) {
  const ReducedCameraSystemShape shape = reduced_camera_system_shape(50, path(50, 10));
  EXPECT_EQ(shape.num_cameras, 50);
  EXPECT_EQ(shape.num_points, 490);
  EXPECT_EQ(shape.s_blocks, 50 + 49);
  EXPECT_EQ(shape.l_blocks, 50 + 49);
  // Every column but the last has the diagonal and one block below it.
  EXPECT_DOUBLE_EQ(shape.l_block_flops, 49 * 4.0 + 1.0);
  // 0.4 block flops per point: a sequence, sparse_schur with eigen_sparse.
  EXPECT_EQ(choose_sparse_library_for_schur(shape), ceres::EIGEN_SPARSE);
  // The same cameras with one point per pair: the factorization is the larger share.
  EXPECT_EQ(choose_sparse_library_for_schur(reduced_camera_system_shape(50, path(50))),
            ceres::SUITE_SPARSE);
}

TEST(ReducedCameraSystemTest, ACycleFillsNMinusThreeBlocksInAnyOrder) {
  std::vector<BalObservation> observations = path(40);
  observations.push_back(observation(39, 39));  // closes the ring
  observations.push_back(observation(0, 39));
  const ReducedCameraSystemShape shape = reduced_camera_system_shape(40, observations);
  EXPECT_EQ(shape.num_points, 40);
  EXPECT_EQ(shape.s_blocks, 40 + 40);
  EXPECT_EQ(shape.l_blocks, 40 + 40 + (40 - 3));
}

TEST(ReducedCameraSystemTest, APointSeenByEveryCameraMakesSDense) {
  const int n = 30;
  std::vector<BalObservation> observations;
  for (int i = 0; i < n; ++i) observations.push_back(observation(i, 0));
  const ReducedCameraSystemShape shape = reduced_camera_system_shape(n, observations);
  EXPECT_EQ(shape.num_points, 1);
  EXPECT_EQ(shape.s_blocks, n * (n + 1) / 2);
  EXPECT_EQ(shape.l_blocks, n * (n + 1) / 2);
  EXPECT_DOUBLE_EQ(shape.l_block_flops, n * (n + 1) * (2 * n + 1) / 6.0);  // Σ c², c = 1…n
  EXPECT_EQ(choose_sparse_library_for_schur(shape), ceres::SUITE_SPARSE);
}

TEST(ReducedCameraSystemTest, RepeatedObservationsAndUnseenPointsCountOnce) {
  std::vector<BalObservation> observations = {observation(0, 0), observation(1, 0),
                                              observation(1, 0), observation(0, 0),
                                              observation(2, 4), observation(1, 4)};
  const ReducedCameraSystemShape shape = reduced_camera_system_shape(4, observations);
  EXPECT_EQ(shape.num_points, 2);  // points 1–3 are seen by no camera
  EXPECT_EQ(shape.s_blocks, 4 + 2);
  EXPECT_EQ(shape.l_blocks, 4 + 2);
}

TEST(ReducedCameraSystemTest, NoCamerasIsAnEmptyShape) {
  const ReducedCameraSystemShape shape = reduced_camera_system_shape(0, {});
  EXPECT_EQ(shape.s_blocks, 0);
  EXPECT_EQ(shape.l_blocks, 0);
  EXPECT_EQ(shape.l_block_flops, 0);
}

TEST(ReducedCameraSystemTest, RejectsObservationsOutOfRange) {
  EXPECT_THROW(reduced_camera_system_shape(2, {observation(2, 0)}), std::invalid_argument);
  EXPECT_THROW(reduced_camera_system_shape(2, {observation(-1, 0)}), std::invalid_argument);
  EXPECT_THROW(reduced_camera_system_shape(2, {observation(0, -1)}), std::invalid_argument);
  EXPECT_THROW(reduced_camera_system_shape(-1, {}), std::invalid_argument);
}

TEST(ReducedCameraSystemTest, TheThresholdIsBlockFlopsPerPoint) {
  ReducedCameraSystemShape shape;
  shape.num_points = 1000;
  shape.l_block_flops = kEigenSparseMaxBlockFlopsPerPoint * 1000;
  EXPECT_EQ(choose_sparse_library_for_schur(shape), ceres::EIGEN_SPARSE);
  shape.l_block_flops = kEigenSparseMaxBlockFlopsPerPoint * 1000 + 1;
  EXPECT_EQ(choose_sparse_library_for_schur(shape), ceres::SUITE_SPARSE);
}

}  // namespace
}  // namespace se3ba
