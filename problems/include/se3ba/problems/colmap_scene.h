// COLMAP sparse models (se3ba/io/colmap.h) as bundle-adjustment scenes, and the solution back
// into the model. COLMAP's image pose is cam_from_world: P = R(q)·X + t with q = (qw, qx, qy, qz)
// (Hamilton, scalar first, as se3ba's), the camera looking along +z; its camera models are
// camera_models.h's: every model of COLMAP 3.8 (SIMPLE_PINHOLE … THIN_PRISM_FISHEYE).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "se3ba/io/colmap.h"
#include "se3ba/problems/ba_scene.h"
#include "se3ba/problems/builder.h"

namespace se3ba {

// Where a model was read from, for messages: its folder and the format read.
struct ColmapOrigin {
  std::string dir;
  ColmapFormat format = ColmapFormat::kBinary;
};

// The model as a BaScene: image i is model.images[i], point j model.points3D[j], and one
// intrinsics block per camera of a supported model, in file order (shared by every image of that
// camera); one observation per keypoint with a 3D point, image by image in keypoint order.
// Quaternions are normalized. A camera that no image uses and whose model se3ba does not support
// is left out of the scene (update_colmap_model leaves it as it is).
// Throws InvalidValueError when an image's camera model is not one se3ba supports (the message
// names the model and lists the supported ones), when a supported camera's parameters fail
// check_camera_params (a focal length <= 0), or when the model does not hold together (an image
// of a missing camera, a keypoint of a missing 3D point). A camera's message starts
// "camera <id> (record r of n)"; with `origin`, camera messages start with the cameras file's
// path ("<dir>/cameras.bin: camera 1 (record 1 of 2): ...") and the others with "<dir>: ".
// With rigs and frames (COLMAP ≥ 3.12) each image's pose is its frame's rig_from_world, composed
// with its camera's sensor_from_rig for a non-reference camera, and must equal the stored image
// pose (to 1e-9); the scene's BaRigs hold the frames and the rig cameras (none when every frame
// holds one image, of its rig's reference camera). A rig camera with an image but no
// sensor_from_rig throws InvalidValueError.
BaScene ba_scene_from_colmap(const ColmapModel& model, const ColmapOrigin* origin = nullptr);

// check_camera_params on every camera of a model se3ba supports (the others are skipped): throws
// InvalidValueError "camera <id> (record r of n) (<MODEL>): ..." for a parameter count, a
// non-finite value or a focal length <= 0, after the cameras file's path with `origin`.
// ba_scene_from_colmap runs it on the model read; ba_solve on the model a solve left.
void check_colmap_camera_params(const ColmapModel& model, const ColmapOrigin* origin = nullptr);

// Writes `problem`'s current poses, intrinsics and points back into `model` (the model it was
// built from, through ba_scene_from_colmap; cameras left out of the scene stay), and sets every 3D
// point's ERROR to its mean reprojection error in pixels over its track (what COLMAP stores and
// model_analyzer reports). Keypoints, names, ids, colours and track order are kept; each frame's
// rig_from_world becomes its image's new pose.
void update_colmap_model(const BaProblem& problem, ColmapModel* model);

// Per point of `scene`, the mean of `errors_px` (one per observation, in scene order, as
// BaProblem::reprojection_errors_px gives them) over its track: the ERROR COLMAP stores; none for
// a point without observations.
std::vector<std::optional<double>> mean_point_errors_px(const BaScene& scene,
                                                        const std::vector<double>& errors_px);

// The gauge of COLMAP's bundle adjuster, as BuildOptions indices: the first image's pose fixed
// (fixed_poses: its intrinsics stay free) and the second image's translation x
// (fixed_translation_x_cameras); none for fewer images. Images without observations are skipped
// (COLMAP would hold such an image, which holds nothing). With rigs: the frame of the first image
// of a reference camera, and the translation x of the next frame, among the frames with
// observations (none where held rig cameras with a baseline set the scale). Nothing with
// options->fix_rig_from_world (every frame held).
void set_colmap_gauge(const BaScene& scene, BuildOptions* options);

// The indices (into model.images) of the images named in `list`: each item an image id or an
// image name. Throws InvalidValueError naming an item that matches no image.
std::vector<int> colmap_image_indices(const ColmapModel& model,
                                      const std::vector<std::string>& list);

}  // namespace se3ba
