// COLMAP sparse models in the tools: which --input is one, reading it with errors that name the
// file, the output-folder checks and the all-or-nothing write, a Ceres-style perturbation of a
// BaScene, camera centres for PLY, the figures a report gives in COLMAP's terms, and the
// statistics `colmap model_analyzer` prints (src/exe/model.cc, RunModelAnalyzer in COLMAP 3.8).
// No gflags here: bal_tool links this without ba_solve's flags.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "se3ba/io/colmap.h"
#include "se3ba/problems/ba_scene.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/generator.h"

namespace se3ba {

// A --input names a COLMAP model when it is a directory (the files in it say which format).
bool is_colmap_input(const std::string& path);

// "" → nullopt (COLMAP's choice: binary when its three files are there, else text); "bin" or
// "txt"; anything else throws UsageError naming --flag.
std::optional<ColmapFormat> parse_colmap_format_flag(const std::string& value,
                                                     const std::string& flag);

struct ColmapInput {
  std::string dir;
  ColmapModel model;
  ColmapFormat format = ColmapFormat::kBinary;  // the format read
};

// read_colmap_model(dir, format); its FileFormatError / FileIoError as they are.
ColmapInput read_colmap_input(const std::string& dir, std::optional<ColmapFormat> format);

// "binary (cameras.bin, images.bin, points3D.bin)" or "text (cameras.txt, …)"; with_rigs adds
// the rigs and frames files.
std::string describe_colmap_format(ColmapFormat format, bool with_rigs = false);

// ba_scene_from_colmap on the model read, its messages naming the folder and the cameras file:
// "<dir>/cameras.<ext>: camera <id> (record r of n): ..." for a camera of a model se3ba does not
// support that an image uses, or whose parameters check_camera_params rejects.
BaScene colmap_input_scene(const ColmapInput& input);

// --<flag>=dir for a COLMAP model: an existing empty directory, or a new one whose parent exists.
// Throws UsageError for a non-empty directory or an existing non-directory, FileIoError when the
// parent is missing or not writable. Checked before a solve, so nothing is solved for nothing.
void check_colmap_output_dir(const std::string& dir, const std::string& flag);

// Writes the model into `dir`, all or nothing: a new directory is written as a temporary sibling
// and renamed into place; into an existing (empty) one the three files are written
// (write_colmap_model: each atomically) and removed again if one fails. Throws as
// write_colmap_model does.
void write_colmap_output(const std::string& dir, const ColmapModel& model, ColmapFormat format);

// perturb_scene (generator.h) on a BaScene: the same draws in the same order (points, then per
// image a rotation about its centre and a centre shift); intrinsics and observations untouched; a
// zero sigma leaves its part bit-identical. The noise is isotropic, so the frame convention of
// the images (+z or −z forward) does not change its distribution. With rigs the frames are
// perturbed (the rig cameras' poses in their rigs kept) and the images recomposed.
// The cameras --linear_solver=auto and --sparse_linear_algebra_library=auto size the reduced
// camera system by: the images, or with rigs the frames and rig cameras (the pose blocks), each
// observation counted on its frame.
struct PoseBlockShape {
  int num_pose_blocks = 0;
  std::vector<BalObservation> observations;
};
PoseBlockShape pose_block_shape(const BaScene& scene);

void perturb_ba_scene(BaScene* scene, const PerturbOptions& options);

// The images' centres C = −Rᵀ·t (world frame), in image order.
std::vector<Vec3> camera_centers(const BaScene& scene);

// Observations whose point is at P_z <= 0 in its image's camera (COLMAP cameras look down +z).
int count_behind_camera(const BaScene& scene);

// The reprojection residual r = π(T_cam_world·X) − uv of every observation of `scene`, in its
// order, from the camera models of camera_models.h directly: what BaProblem's costs evaluate at
// the scene's values (to rounding), without building a problem. `first_unprojectable` is the
// first observation whose camera model has no image of its point (its residual is left 0), −1 if
// none.
struct SceneResiduals {
  std::vector<Vec2> residuals;
  int first_unprojectable = -1;
};
SceneResiduals scene_residuals(const BaScene& scene);

// The first observation (index into scene.observations) whose camera model has no image of its
// point at the scene's values, so that its residual cannot be evaluated: P_z = 0, or outside the
// domain of the division models and EUCM (camera_models.h); −1 if every one projects.
int first_unprojectable_observation(const BaScene& scene);
// "image 3 (name.jpg), its keypoint of 3D point 17: camera 1 (DIVISION) has no image of the
// point (...)" for that observation of a scene read from `model` (colmap_input_scene).
std::string describe_unprojectable_observation(const ColmapModel& model, const BaScene& scene,
                                               int observation);
// If an observation cannot be projected, writes "<tool>: warning: <input>: <its description>; its
// residual cannot be evaluated, so <what_fails>" to stderr.
void warn_if_unprojectable(const char* tool, const std::string& input, const ColmapModel& model,
                           const BaScene& scene, const char* what_fails);

// The "input" object of a report: path, format "colmap", colmap_format, and the counts
// (num_cameras: COLMAP cameras; num_images; num_points; num_observations; num_points2D; with
// rigs and frames num_rigs and num_frames).
nlohmann::json colmap_input_json(const ColmapInput& input);

// Two means of |r| at the problem's current values, from one evaluation of its residuals: over
// the observations, and over the points of each point's mean over its
// track (what `colmap model_analyzer` reports as "Mean reprojection error" for a model written
// now: the mean of the points' ERROR). `scene` is the one the problem was built from. NaN without
// observations, or where a residual cannot be evaluated.
struct ReprojectionErrorMeans {
  double per_observation_px;
  double per_point_px;
};
ReprojectionErrorMeans reprojection_error_means_px(const BaProblem& problem, const BaScene& scene);

// COLMAP's cost unit √(cost / num_residuals) (PrintSolverSummary, src/optim/bundle_adjustment.cc;
// Ceres' num_residuals_reduced); NaN for no residuals or a negative ("not computed") cost.
double colmap_cost_px(double cost, int num_residuals);

// Per camera: camera_id, model (COLMAP's name), param_names, and its params in `initial` and
// `final` (models with the same cameras in the same order).
nlohmann::json colmap_cameras_json(const ColmapModel& initial, const ColmapModel& final);

// The figures of `colmap model_analyzer` (observations = keypoints with a 3D point; mean track
// length = observations / points; mean reprojection error = the mean of the stored ERROR over the
// points that have one, ERROR ≠ −1), plus the same error recomputed from the model with se3ba's
// camera models (when every camera model is supported).
struct ColmapStats {
  std::string format;  // "bin" | "txt"
  int num_cameras = 0, num_images = 0, num_registered_images = 0, num_points = 0;
  long long num_observations = 0, num_points2D = 0;
  double mean_track_length = 0, mean_observations_per_image = 0;
  long long min_track_length = 0, max_track_length = 0;
  double mean_reprojection_error_px = 0;   // model_analyzer's: mean stored ERROR
  std::vector<std::string> camera_models;  // per camera, COLMAP's name
  bool recomputed = false;
  std::string not_recomputed_reason;  // when !recomputed
  double recomputed_mean_px = 0;      // mean |r| over observations
  double recomputed_rms_px = 0;       // sqrt(mean |r|²)
  double cost = 0;                    // ½·Σ|r|²
  double cost_px = 0;                 // colmap_cost_px(cost, 2·observations)
  int num_behind_camera = 0;
};
ColmapStats compute_colmap_stats(const ColmapInput& input);
std::string format_colmap_stats(const ColmapStats& stats);  // model_analyzer's lines, then ours
nlohmann::json colmap_stats_json(const ColmapStats& stats);

}  // namespace se3ba
