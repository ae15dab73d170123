// bal_tool: the scene utilities of problems/ from the command line, on BAL files and COLMAP
// sparse model folders:
//   generate  a synthetic scene (generator.h, colmap_generator.h)   perturb  a Ceres-style
//   convert   BAL .txt <-> .txt.bz2 <-> COLMAP bin/txt, or to .ply        perturbation
//   stats     sizes, tracks, initial error (for COLMAP: model_analyzer's figures)
#include <gflags/gflags.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "apps/app_common.h"
#include "apps/colmap_app.h"
#include "apps/perturb_flags.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/colmap.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"
#include "se3ba/problems/generator.h"
#include "se3ba/problems/parameterization.h"
#include "se3ba/problems/stats.h"

namespace se3ba {
namespace {
// --camera_model's help: COLMAP's models as camera_models.h lists them.
const std::string& camera_model_flag_help() {
  static const std::string help =
      "generate --format=colmap: one of " + supported_colmap_camera_model_names() +
      " (COLMAP's models; principal point at the image centre, mild distortion).";
  return help;
}
}  // namespace
}  // namespace se3ba

DEFINE_string(input, "", "Input BAL scene or COLMAP model folder (perturb, convert, stats).");
DEFINE_string(output, "",
              "Output (generate, perturb, convert): a BAL file .txt, .txt.bz2 (compressed) or, "
              "for convert, .ply; or a COLMAP model folder (empty or new).");
DEFINE_string(format, "",
              "generate: bal (default) or colmap. convert: colmap writes a COLMAP model folder, "
              "bal a BAL (or .ply) file; default: colmap when --output is an existing folder, "
              "ends in '/' or --output_format is given, else bal.");
DEFINE_string(camera_model, "simple_radial", se3ba::camera_model_flag_help().c_str());
DEFINE_bool(shared_camera, true,
            "generate --format=colmap: one camera shared by every image (true) or one camera per "
            "image (false).");
DEFINE_int32(rig_cameras, 0,
             "generate --format=colmap: the scene taken by a rig of this many cameras (COLMAP "
             "3.12 rigs and frames; see generate_colmap_rig_model); 0: images on their own.");
DEFINE_string(input_format, "",
              "COLMAP input: bin or txt (default: bin when its three files are there, else txt).");
DEFINE_string(output_format, "",
              "COLMAP output: bin (default for generate and BAL input) or txt; perturb and convert "
              "of a COLMAP model default to the input's format.");
DEFINE_string(json, "", "stats: also write the statistics as JSON here.");
DEFINE_string(layout, "ring", "generate: ring, trajectory or nadir.");
DEFINE_int32(num_cameras, 10, "generate: number of cameras.");
DEFINE_int32(num_points, 500, "generate: number of points.");
DEFINE_double(pixel_noise, 0.5, "generate: std of the observation noise, pixels.");
DEFINE_double(focal, 500, "generate: focal length f, pixels.");
DEFINE_double(k1, 0, "generate: radial distortion k1.");
DEFINE_double(k2, 0, "generate: radial distortion k2.");
DEFINE_double(min_track, 2, "generate: every point is seen by at least this many cameras.");
DEFINE_double(image_half_size, 0, "generate: image half size in pixels (0: 0.8 * focal).");
DEFINE_double(scale, 10, "generate: scene size (ring radius, nadir height).");
DEFINE_double(max_depth, 0,
              "generate: farthest depth at which a camera sees a point, world units (0: 3 x "
              "--scale); shorter makes shorter tracks.");
DEFINE_string(up_axis, "z",
              "generate: world up axis, z or x (x puts nadir cameras at pitch "
              "-90 degrees: the YPR gimbal lock).");
DEFINE_int32(seed, 1, "generate: random seed.");

namespace se3ba {
namespace {

constexpr char kUsage[] =
    "BAL scene and COLMAP model utilities.\n"
    "  bal_tool generate --layout=ring|trajectory|nadir [--num_cameras=10 --num_points=500 ...]\n"
    "                    --output=scene.txt[.bz2]\n"
    "  bal_tool generate --format=colmap --camera_model=MODEL (COLMAP's, see --help)\n"
    "                    [--shared_camera=true|false | --rig_cameras=N]\n"
    "                    [--output_format=bin|txt]\n"
    "                    --output=DIR\n"
    "  bal_tool perturb  --input=a.txt|DIR --output=b.txt|DIR [--rotation_sigma=deg "
    "--translation_sigma=s\n"
    "                    --point_sigma=s --random_seed=n]\n"
    "  bal_tool convert  --input=a.txt --output=a.txt.bz2 | a.txt | a.ply | DIR [--output_format]\n"
    "  bal_tool convert  --input=DIR [--input_format] --output=a.txt | a.ply | DIR2\n"
    "  bal_tool stats    --input=a.txt|DIR [--json=stats.json]\n"
    "A --input folder is a COLMAP sparse model; an --output folder must be empty or new.\n"
    "Exit status: 0 done; 2 bad input; 4 I/O error; 6 out of memory. '-' is standard input for\n"
    "--input (a BAL file) and standard output for --output and --json.";

// The flags each command uses; setting another one of bal_tool's flags is a usage error.
const std::map<std::string, std::set<std::string>>& command_flags() {
  static const std::map<std::string, std::set<std::string>> flags = {
      {"generate",
       {"output", "layout", "num_cameras", "num_points", "pixel_noise", "focal", "k1", "k2",
        "min_track", "image_half_size", "scale", "max_depth", "up_axis", "seed", "format",
        "camera_model", "shared_camera", "rig_cameras", "output_format"}},
      {"perturb",
       {"input", "output", "rotation_sigma", "translation_sigma", "point_sigma", "random_seed",
        "input_format", "output_format"}},
      {"convert", {"input", "output", "format", "input_format", "output_format"}},
      {"stats", {"input", "json", "input_format"}}};
  return flags;
}

void check_flags_apply(const std::string& command) {
  const std::set<std::string>& allowed = command_flags().at(command);
  std::set<std::string> ours;
  for (const auto& [name, used] : command_flags()) ours.insert(used.begin(), used.end());
  for (const std::string& name : ours) {
    gflags::CommandLineFlagInfo info;
    if (gflags::GetCommandLineFlagInfo(name.c_str(), &info) && !info.is_default &&
        allowed.count(name) == 0) {
      throw UsageError("--" + name + " does not apply to 'bal_tool " + command + "'");
    }
  }
  for (const char* required : {"input", "output"}) {
    gflags::CommandLineFlagInfo info;
    gflags::GetCommandLineFlagInfo(required, &info);
    if (allowed.count(required) != 0 && info.current_value.empty()) {
      throw UsageError("'bal_tool " + command + "' needs --" + required);
    }
  }
}

BalScene read_input() {
  BalScene scene = read_bal(FLAGS_input, make_read_progress(FLAGS_input));
  validate_scene(scene, FLAGS_input);
  return scene;
}

bool flag_given(const char* name) { return !gflags::GetCommandLineFlagInfoOrDie(name).is_default; }

// The BAL input of perturb, convert and stats takes no COLMAP input flag.
void refuse_input_format_for_bal() {
  if (flag_given("input_format")) {
    throw UsageError(
        "--input_format applies to COLMAP input (a model folder), not to the BAL file " +
        FLAGS_input);
  }
}

ColmapInput read_colmap_flags_input() {
  return read_colmap_input(FLAGS_input,
                           parse_colmap_format_flag(FLAGS_input_format, "input_format"));
}

// The camera centres C = −Rᵀ·t of a model's images (any camera model).
std::vector<Vec3> colmap_camera_centers(const ColmapModel& model) {
  std::vector<Vec3> centers;
  for (const ColmapImage& image : model.images) {
    const Mat3 R = quat_to_rotation(quat_normalize(Quat(image.qvec)));
    centers.push_back(-(R.transpose() * image.tvec));
  }
  return centers;
}

// Sets every 3D point's ERROR to its mean reprojection error at the model's values
// (update_colmap_model on a copy: the poses, intrinsics and points are kept bit for bit).
void set_point_errors(ColmapModel* model) {
  const BaProblem problem(ba_scene_from_colmap(*model), BuildOptions{});
  ColmapModel updated = *model;
  update_colmap_model(problem, &updated);
  for (std::size_t j = 0; j < model->points3D.size(); ++j) {
    model->points3D[j].error = updated.points3D[j].error;
  }
}

int generate() {
  if (FLAGS_format != "" && FLAGS_format != "bal" && FLAGS_format != "colmap") {
    throw UsageError("--format=" + FLAGS_format +
                     " is not a valid value for generate; expected bal or colmap");
  }
  const bool colmap = FLAGS_format == "colmap";
  if (!colmap) {
    for (const char* flag : {"camera_model", "shared_camera", "rig_cameras", "output_format"}) {
      if (flag_given(flag)) {
        throw UsageError(std::string("--") + flag +
                         " applies to 'bal_tool generate --format=colmap'");
      }
    }
  } else {
    for (const char* flag : {"k1", "k2"}) {
      if (flag_given(flag)) {
        throw UsageError(std::string("--") + flag +
                         " does not apply to --format=colmap (its distortion is the camera "
                         "model's, fixed and mild; see --help)");
      }
    }
  }
  GeneratorOptions options;
  options.layout = FLAGS_layout;
  options.num_cameras = FLAGS_num_cameras;
  options.num_points = FLAGS_num_points;
  options.pixel_noise = FLAGS_pixel_noise;
  options.focal = FLAGS_focal;
  options.k1 = FLAGS_k1;
  options.k2 = FLAGS_k2;
  options.min_track = FLAGS_min_track;
  options.image_half_size = FLAGS_image_half_size;
  options.scale = FLAGS_scale;
  options.max_depth = FLAGS_max_depth;
  options.up_axis = FLAGS_up_axis;
  options.seed = static_cast<uint32_t>(FLAGS_seed);
  if (colmap) {
    CameraModel model;
    try {
      model = parse_camera_model(FLAGS_camera_model);
    } catch (const InputError& e) {
      throw UsageError("--camera_model=" + FLAGS_camera_model + ": " + e.what());
    }
    if (camera_model_info(model).colmap_id < 0) {
      throw UsageError(
          "--camera_model=" + FLAGS_camera_model +
          " is not a COLMAP model; expected one of: " + supported_colmap_camera_model_names());
    }
    const std::optional<ColmapFormat> format =
        parse_colmap_format_flag(FLAGS_output_format, "output_format");
    check_colmap_output_dir(FLAGS_output, "output");
    if (FLAGS_rig_cameras < 0 || (FLAGS_rig_cameras > 0 && flag_given("shared_camera"))) {
      throw UsageError("--rig_cameras=" + std::to_string(FLAGS_rig_cameras) +
                       ": expected a count >= 1 of the rig's cameras (each with its own camera), "
                       "without --shared_camera");
    }
    const bool rig = FLAGS_rig_cameras > 0;
    const ColmapModel generated = rig ? generate_colmap_rig_model(options, model, FLAGS_rig_cameras)
                                      : generate_colmap_model(options, model, FLAGS_shared_camera);
    const ColmapFormat written = format.value_or(ColmapFormat::kBinary);
    write_colmap_output(FLAGS_output, generated, written);
    std::cout << "bal_tool generate: " << options.layout << " scene, "
              << camera_model_info(model).colmap_name << " camera"
              << (rig ? " per rig camera, a rig of " + std::to_string(FLAGS_rig_cameras) +
                            " cameras in " + std::to_string(generated.frames.size()) + " frames, "
                  : FLAGS_shared_camera ? " shared by "
                                        : " per image, ")
              << generated.images.size() << " images, " << generated.points3D.size() << " points, "
              << generated.num_observations() << " observations ("
              << generated.num_points2D() - generated.num_observations()
              << " keypoints without a 3D point) -> " << FLAGS_output << " (COLMAP "
              << describe_colmap_format(written, generated.has_rigs) << ")\n";
    return kExitOk;
  }
  check_outputs({}, {{"output", FLAGS_output}});
  const BalScene scene = generate_scene(options);
  write_bal(FLAGS_output, scene);
  std::cout << "bal_tool generate: " << options.layout << " scene, " << scene.num_cameras()
            << " cameras, " << scene.num_points() << " points, " << scene.num_observations()
            << " observations -> " << FLAGS_output << "\n";
  return kExitOk;
}

int perturb_colmap() {
  const PerturbOptions options = perturb_options_from_flags();
  const std::optional<ColmapFormat> format =
      parse_colmap_format_flag(FLAGS_output_format, "output_format");
  check_colmap_output_dir(FLAGS_output, "output");
  ColmapInput input = read_colmap_flags_input();
  BaScene scene = colmap_input_scene(input);
  perturb_ba_scene(&scene, options);
  // The perturbed poses and points back into the model, ERROR at the perturbed values.
  const BaProblem problem(scene, BuildOptions{});
  update_colmap_model(problem, &input.model);
  const ColmapFormat written = format.value_or(input.format);
  write_colmap_output(FLAGS_output, input.model, written);
  std::cout << "bal_tool perturb: " << FLAGS_input << " -> " << FLAGS_output << " (COLMAP "
            << describe_colmap_format(written, input.model.has_rigs) << ")\n";
  return kExitOk;
}

int perturb() {
  if (is_colmap_input(FLAGS_input)) return perturb_colmap();
  refuse_input_format_for_bal();
  if (flag_given("output_format")) {
    throw UsageError("--output_format applies to COLMAP output; perturb writes a BAL input as BAL");
  }
  check_outputs({FLAGS_input}, {{"output", FLAGS_output}});
  const PerturbOptions options = perturb_options_from_flags();
  BalScene scene = read_input();
  perturb_scene(&scene, options);
  write_bal(FLAGS_output, scene);
  std::cout << "bal_tool perturb: " << FLAGS_input << " -> " << FLAGS_output << "\n";
  return kExitOk;
}

// Whether convert writes a COLMAP model folder (--format, --output_format, or the output).
bool convert_to_colmap() {
  if (FLAGS_format == "colmap") return true;
  if (FLAGS_format == "bal") {
    if (flag_given("output_format")) {
      throw UsageError("--output_format applies to COLMAP output, not to --format=bal");
    }
    return false;
  }
  if (!FLAGS_format.empty()) {
    throw UsageError("--format=" + FLAGS_format +
                     " is not a valid value for convert; expected colmap or bal");
  }
  std::error_code ec;
  return flag_given("output_format") || std::filesystem::is_directory(FLAGS_output, ec) ||
         FLAGS_output.back() == '/';
}

int convert_colmap(bool to_colmap) {
  const std::optional<ColmapFormat> format =
      parse_colmap_format_flag(FLAGS_output_format, "output_format");
  if (to_colmap) {
    check_colmap_output_dir(FLAGS_output, "output");
  } else {
    check_outputs({FLAGS_input}, {{"output", FLAGS_output}});
  }
  const ColmapInput input = read_colmap_flags_input();
  std::string what;
  if (to_colmap) {
    const ColmapFormat written = format.value_or(input.format);
    write_colmap_output(FLAGS_output, input.model, written);
    what = "COLMAP " + describe_colmap_format(written, input.model.has_rigs);
  } else if (ends_with(FLAGS_output, ".ply")) {
    std::vector<Vec3> points;
    for (const ColmapPoint3D& p : input.model.points3D) points.push_back(p.xyz);
    write_ply(FLAGS_output, colmap_camera_centers(input.model), points);
    what = "PLY: " + std::to_string(input.model.images.size()) + " camera centres, " +
           std::to_string(points.size()) + " points";
  } else {
    BalScene scene;
    try {
      scene = colmap_to_bal(input.model);
    } catch (const InvalidValueError& e) {
      throw InvalidValueError(FLAGS_input + ": " + e.what());
    }
    write_bal(FLAGS_output, scene);
    what = "BAL: " + std::to_string(scene.num_cameras()) + " cameras (one per image), " +
           std::to_string(scene.num_points()) + " points, " +
           std::to_string(scene.num_observations()) + " observations" +
           (input.model.has_rigs ? "; the rigs and frames are not kept: BAL has none, each image "
                                   "is a camera at its own pose"
                                 : "");
  }
  std::cout << "bal_tool convert: " << FLAGS_input << " (COLMAP "
            << describe_colmap_format(input.format, input.model.has_rigs) << ") -> " << FLAGS_output
            << " (" << what << ")\n";
  return kExitOk;
}

int convert() {
  const bool to_colmap = convert_to_colmap();
  if (is_colmap_input(FLAGS_input)) return convert_colmap(to_colmap);
  refuse_input_format_for_bal();
  if (to_colmap) {
    const std::optional<ColmapFormat> format =
        parse_colmap_format_flag(FLAGS_output_format, "output_format");
    check_colmap_output_dir(FLAGS_output, "output");
    ColmapModel model = bal_to_colmap(read_input());
    set_point_errors(&model);
    const ColmapFormat written = format.value_or(ColmapFormat::kBinary);
    write_colmap_output(FLAGS_output, model, written);
    std::cout << "bal_tool convert: " << FLAGS_input << " -> " << FLAGS_output << " (COLMAP "
              << describe_colmap_format(written) << ": " << model.images.size()
              << " RADIAL cameras and images, " << model.points3D.size()
              << " points, ERROR = each point's mean reprojection error)\n";
    return kExitOk;
  }
  check_outputs({FLAGS_input}, {{"output", FLAGS_output}});
  const BalScene scene = read_input();
  if (ends_with(FLAGS_output, ".ply")) {
    write_ply(FLAGS_output, scene);
  } else {
    write_bal(FLAGS_output, scene);
  }
  std::cout << "bal_tool convert: " << FLAGS_input << " -> " << FLAGS_output << "\n";
  return kExitOk;
}

int stats_colmap() {
  const ColmapStats s = compute_colmap_stats(read_colmap_flags_input());
  std::cout << format_colmap_stats(s);
  if (!FLAGS_json.empty()) {
    nlohmann::json json = colmap_stats_json(s);
    json["input"] = FLAGS_input;
    write_json_file(FLAGS_json, json);
  }
  return kExitOk;
}

int stats() {
  check_outputs({FLAGS_input}, {{"json", FLAGS_json}});  // before the statistics are printed
  if (is_colmap_input(FLAGS_input)) return stats_colmap();
  refuse_input_format_for_bal();
  const SceneStats s = compute_stats(read_input());
  std::cout << format_stats(s);
  if (!FLAGS_json.empty()) {
    write_json_file(FLAGS_json, {{"input", FLAGS_input},
                                 {"num_cameras", s.num_cameras},
                                 {"num_points", s.num_points},
                                 {"num_observations", s.num_observations},
                                 {"obs_per_camera",
                                  {{"min", s.min_obs_per_camera},
                                   {"mean", s.mean_obs_per_camera},
                                   {"max", s.max_obs_per_camera}}},
                                 {"obs_per_point",
                                  {{"min", s.min_obs_per_point},
                                   {"mean", s.mean_obs_per_point},
                                   {"max", s.max_obs_per_point}}},
                                 {"initial_rms_px", s.initial_rms_px},
                                 {"initial_cost", s.initial_cost},
                                 {"num_behind_camera", s.num_behind_camera}});
  }
  return kExitOk;
}

int run(int argc, char** argv) {
  if (argc != 2 || command_flags().count(argv[1]) == 0) {
    throw UsageError(std::string(argc < 2 ? "no command given"
                                          : "unknown command '" + std::string(argv[1]) + "'") +
                     (argc > 2 ? " (or extra arguments)" : "") +
                     "; expected one of: generate, perturb, convert, stats (see --help)");
  }
  const std::string command = argv[1];
  check_flags_apply(command);
  if (command == "generate") return generate();
  if (command == "perturb") return perturb();
  if (command == "convert") return convert();
  return stats();
}

}  // namespace
}  // namespace se3ba

int main(int argc, char** argv) {
  se3ba::init_tool(se3ba::kUsage, &argc, &argv);
  return se3ba::run_tool("bal_tool", [&] { return se3ba::run(argc, argv); });
}
