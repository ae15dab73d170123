// ASCII PLY export of a BAL scene (camera centres and points), viewable in MeshLab/CloudCompare.
#pragma once

#include <string>
#include <vector>

#include "se3ba/core/types.h"
#include "se3ba/io/scene.h"

namespace se3ba {

// Centre of a BAL camera in world coordinates: C = −Rᵀ·t, R = R(angle_axis) (world-to-camera).
Vec3 bal_camera_center(const BalCamera& camera);

// Writes an ASCII PLY point cloud: one vertex per camera centre (green, 0 255 0) followed by one
// per point (white), each "x y z red green blue" with float coordinates and uchar colours.
// Written atomically (write_file_atomically); throws FileFormatError for non-finite values,
// FileIoError on I/O failure.
void write_ply(const std::string& path, const BalScene& scene);

// The same file from camera centres (green) and points (white) given directly, e.g. the centres
// C = −Rᵀ·t of COLMAP images. Throws FileFormatError naming the first non-finite vertex.
void write_ply(const std::string& path, const std::vector<Vec3>& camera_centers,
               const std::vector<Vec3>& points);

}  // namespace se3ba
