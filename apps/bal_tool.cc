// bal_tool: the scene utilities of problems/ from the command line:
//   generate  a synthetic scene (generator.h)          perturb  a Ceres-style perturbation
//   convert   BAL .txt <-> .txt.bz2, or to .ply        stats    sizes, tracks, initial error
#include <gflags/gflags.h>

#include <iostream>
#include <map>
#include <set>

#include "apps/app_common.h"
#include "apps/perturb_flags.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/problems/generator.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/stats.h"

DEFINE_string(input, "", "Input BAL scene (perturb, convert, stats).");
DEFINE_string(output, "",
              "Output file (generate, perturb, convert): BAL .txt, .txt.bz2 "
              "(compressed) or, for convert, .ply.");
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
DEFINE_string(up_axis, "z",
              "generate: world up axis, z or x (x puts nadir cameras at pitch "
              "-90 degrees: the YPR gimbal lock).");
DEFINE_int32(seed, 1, "generate: random seed.");

namespace se3ba {
namespace {

constexpr char kUsage[] =
    "BAL scene utilities.\n"
    "  bal_tool generate --layout=ring|trajectory|nadir [--num_cameras=10 --num_points=500 ...]\n"
    "                    --output=scene.txt[.bz2]\n"
    "  bal_tool perturb  --input=a.txt --output=b.txt [--rotation_sigma=deg "
    "--translation_sigma=s\n"
    "                    --point_sigma=s --random_seed=n]\n"
    "  bal_tool convert  --input=a.txt --output=a.txt.bz2 | a.txt | a.ply\n"
    "  bal_tool stats    --input=a.txt [--json=stats.json]\n"
    "Exit status: 0 done; 2 bad input; 4 I/O error.";

// The flags each command uses; setting another one of bal_tool's flags is a usage error.
const std::map<std::string, std::set<std::string>>& command_flags() {
  static const std::map<std::string, std::set<std::string>> flags = {
      {"generate",
       {"output", "layout", "num_cameras", "num_points", "pixel_noise", "focal", "k1", "k2",
        "min_track", "image_half_size", "scale", "up_axis", "seed"}},
      {"perturb",
       {"input", "output", "rotation_sigma", "translation_sigma", "point_sigma", "random_seed"}},
      {"convert", {"input", "output"}},
      {"stats", {"input", "json"}}};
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

int generate() {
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
  options.up_axis = FLAGS_up_axis;
  options.seed = static_cast<uint32_t>(FLAGS_seed);
  const BalScene scene = generate_scene(options);
  write_bal(FLAGS_output, scene);
  std::cout << "bal_tool generate: " << options.layout << " scene, " << scene.num_cameras()
            << " cameras, " << scene.num_points() << " points, " << scene.num_observations()
            << " observations -> " << FLAGS_output << "\n";
  return kExitOk;
}

int perturb() {
  check_not_same_file(FLAGS_input, FLAGS_output, "output");
  const PerturbOptions options = perturb_options_from_flags();
  BalScene scene = read_input();
  perturb_scene(&scene, options);
  write_bal(FLAGS_output, scene);
  std::cout << "bal_tool perturb: " << FLAGS_input << " -> " << FLAGS_output << "\n";
  return kExitOk;
}

int convert() {
  check_not_same_file(FLAGS_input, FLAGS_output, "output");
  const BalScene scene = read_input();
  if (ends_with(FLAGS_output, ".ply")) {
    write_ply(FLAGS_output, scene);
  } else {
    write_bal(FLAGS_output, scene);
  }
  std::cout << "bal_tool convert: " << FLAGS_input << " -> " << FLAGS_output << "\n";
  return kExitOk;
}

int stats() {
  const SceneStats s = compute_stats(read_input());
  std::cout << format_stats(s);
  if (!FLAGS_json.empty()) {
    check_not_same_file(FLAGS_input, FLAGS_json, "json");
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
