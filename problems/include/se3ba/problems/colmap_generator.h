// Synthetic COLMAP sparse models: generate_scene's geometry (generator.h) with one of COLMAP's
// camera models (camera_models.h), for tests and for bal_tool generate --format=colmap.
#pragma once

#include "se3ba/io/colmap.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/generator.h"

namespace se3ba {

// A COLMAP model of the scene generate_scene(options) draws (with k1 = k2 = 0: the distortion
// below replaces BAL's), every image registered:
//   poses   image i+1 = BAL camera i turned into COLMAP's +z-forward frame, T = F·T_bal with
//           F = diag(1, −1, −1), qvec unit with qw ≥ 0, named "image_%06d.jpg" (i+1);
//   cameras one camera (id 1) shared by every image, or one per image (id i+1) when
//           !shared_camera, each with its focal length f·(1 + 0.01·u), u ~ U(−1, 1);
//           width = height = 2·⌈1.1·h⌉ with h = options.image_half_size (0: 0.8·f), principal
//           point at the image centre (width/2, height/2), fy = 1.01·fx where the model has two,
//           and mild barrel distortion: SIMPLE_RADIAL k = −0.04; RADIAL k1, k2 = −0.04, 0.005;
//           OPENCV k1, k2, p1, p2 = −0.04, 0.005, 0.0005, −0.0003;
//   points  point j+1 = generate_scene's point j, random colour; its track lists the images that
//           see it in image order; keypoint = the model's projection (camera_models.h) plus
//           N(0, pixel_noise²) per coordinate; ERROR = the mean |noise| over its track;
//   keypoints without a 3D point: 5 per image at random positions, inserted at random places
//           in the image's keypoint list (POINT3D_ID −1).
// Everything is drawn from seeded std::mt19937s: the same arguments give the same model. Throws
// InvalidValueError for bad options (as generate_scene), a model COLMAP does not have (kBal), or
// a keypoint outside its image (not expected with the margins above).
ColmapModel generate_colmap_model(const GeneratorOptions& options, CameraModel camera_model,
                                  bool shared_camera = true);

// The scene of generate_colmap_model(options, camera_model, true) taken by a rig of
// num_rig_cameras ≥ 1 cameras (COLMAP ≥ 3.12 rigs and frames): one rig (id 1) whose reference
// camera is camera 1, and one frame per generated image (frame f + 1, rig_from_world = that
// image's pose, which is camera 1's image). Rig camera c = 1 … num_rig_cameras − 1 is camera
// c + 1 (focal length × (1 + 0.02·c)), turned by 10°·c about the rig's y axis and shifted by
// 0.02·scale·c along its x axis (its sensor_from_rig); its image of frame f (id c·N + f + 1 for N
// generated images, named "cam<c>/image_%06d.jpg") observes the frame's points whose projection
// lies inside it, with the same noise. Every point's ERROR is its mean reprojection error over
// its track. Throws InvalidValueError as generate_colmap_model, and for num_rig_cameras < 1.
ColmapModel generate_colmap_rig_model(const GeneratorOptions& options, CameraModel camera_model,
                                      int num_rig_cameras);

}  // namespace se3ba
