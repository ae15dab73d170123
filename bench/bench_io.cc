// Reading and writing COLMAP models and BAL files, ms per call and bytes per second of the files: a
// ring of N images around 2000·N/40 points (every image sees most points, as in an object scan),
// shared SIMPLE_RADIAL camera, generated once per size and written to a temporary folder.
//
//   bench_io --benchmark_filter=Colmap      # or Bal
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "se3ba/io/bal_io.h"
#include "se3ba/io/colmap.h"
#include "se3ba/problems/colmap_generator.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;

// One scratch folder per process, removed at exit.
const fs::path& scratch() {
  static const struct Scratch {
    fs::path dir;
    Scratch() : dir(fs::temp_directory_path() / ("se3ba_bench_io_" + std::to_string(getpid()))) {
      fs::create_directories(dir);
    }
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } s;
  return s.dir;
}

const ColmapModel& model_of(int num_images) {
  static std::map<int, ColmapModel> models;
  auto it = models.find(num_images);
  if (it == models.end()) {
    GeneratorOptions g;
    g.layout = "ring";
    g.num_cameras = num_images;
    g.num_points = 50 * num_images;
    g.seed = 9;
    it = models.emplace(num_images, generate_colmap_model(g, CameraModel::kSimpleRadial)).first;
  }
  return it->second;
}

std::uintmax_t folder_bytes(const fs::path& dir) {
  std::uintmax_t bytes = 0;
  for (const auto& entry : fs::directory_iterator(dir)) bytes += entry.file_size();
  return bytes;
}

// The model of `num_images` written once in `format`; its folder.
fs::path written_model(int num_images, ColmapFormat format) {
  const fs::path dir = scratch() / ("model_" + std::to_string(num_images) + "_" +
                                    (format == ColmapFormat::kBinary ? "bin" : "txt"));
  if (!fs::exists(dir)) write_colmap_model(dir.string(), model_of(num_images), format);
  return dir;
}

void set_counters(benchmark::State& state, std::uintmax_t bytes, std::size_t observations) {
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes) * state.iterations());
  state.counters["observations"] = static_cast<double>(observations);
}

void BM_ReadColmap(benchmark::State& state, ColmapFormat format) {
  const int num_images = static_cast<int>(state.range(0));
  const fs::path dir = written_model(num_images, format);
  for (auto _ : state) benchmark::DoNotOptimize(read_colmap_model(dir.string(), format));
  set_counters(state, folder_bytes(dir), model_of(num_images).num_observations());
}

void BM_WriteColmap(benchmark::State& state, ColmapFormat format) {
  const int num_images = static_cast<int>(state.range(0));
  const ColmapModel& model = model_of(num_images);
  const fs::path dir = scratch() / "out";
  for (auto _ : state) write_colmap_model(dir.string(), model, format);
  set_counters(state, folder_bytes(dir), model.num_observations());
  fs::remove_all(dir);
}

void BM_ReadBal(benchmark::State& state) {
  const int num_images = static_cast<int>(state.range(0));
  const fs::path file = scratch() / ("scene_" + std::to_string(num_images) + ".txt");
  if (!fs::exists(file)) write_bal(file.string(), colmap_to_bal(model_of(num_images)));
  for (auto _ : state) benchmark::DoNotOptimize(read_bal(file.string()));
  set_counters(state, fs::file_size(file), model_of(num_images).num_observations());
}

void BM_WriteBal(benchmark::State& state) {
  const int num_images = static_cast<int>(state.range(0));
  const BalScene scene = colmap_to_bal(model_of(num_images));
  const fs::path file = scratch() / "out.txt";
  for (auto _ : state) write_bal(file.string(), scene);
  set_counters(state, fs::file_size(file), model_of(num_images).num_observations());
  fs::remove(file);
}

// 40 images: statue40's size (≈ 80k observations); 130: the largest real models to expect
// (≈ 0.85M observations).
BENCHMARK_CAPTURE(BM_ReadColmap, binary, ColmapFormat::kBinary)
    ->Arg(40)
    ->Arg(130)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadColmap, text, ColmapFormat::kText)
    ->Arg(40)
    ->Arg(130)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteColmap, binary, ColmapFormat::kBinary)
    ->Arg(40)
    ->Arg(130)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WriteColmap, text, ColmapFormat::kText)
    ->Arg(40)
    ->Arg(130)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadBal)->Arg(40)->Arg(130)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteBal)->Arg(40)->Arg(130)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace se3ba

BENCHMARK_MAIN();
