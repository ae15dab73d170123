// Shared by the COLMAP fuzz targets: the fuzz input holds a three-file model, split as
//   [u16 LE n_cameras][u16 LE n_images][n_cameras bytes][n_images bytes][the rest: points3D]
// (lengths clamped to what is there; a short input gives empty files); for the rigs targets, the
// rigs and frames files of the fixed model colmap_small_model(), split as
//   [u16 LE n_rigs][n_rigs bytes][the rest: frames]
// (split_files<3> and split_files<2>; colmap_rig_scene's five files: split_files<5>). The files are
// written to a per-process scratch directory and read with read_colmap_model; only
// se3ba::InputError is caught, and only FileFormatError (naming the file) is an expected answer. An
// accepted model must survive the writers and readers of both formats bit for bit.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <typeinfo>

#include "colmap_small_model.h"
#include "fuzz_common.h"
#include "se3ba/io/colmap.h"

namespace se3ba {
namespace fuzz {

// The input as N files: N − 1 u16 LE lengths, then the files in turn, the last one the rest
// (each length clamped to what is there; a short input gives empty files).
template <std::size_t N>
std::array<std::string, N> split_files(const std::uint8_t* data, std::size_t size) {
  std::size_t pos = std::min<std::size_t>(size, 2 * (N - 1));
  std::array<std::string, N> files;
  const char* bytes = reinterpret_cast<const char*>(data);
  for (std::size_t k = 0; k + 1 < N; ++k) {
    const std::size_t at = 2 * k;
    const std::size_t length =
        at + 1 < size ? static_cast<std::size_t>(data[at] | (data[at + 1] << 8)) : 0;
    const std::size_t n = std::min(length, size - pos);
    files[k].assign(bytes + pos, n);
    pos += n;
  }
  files[N - 1].assign(bytes + pos, size - pos);
  return files;
}

inline std::array<std::string, 3> split_model_input(const std::uint8_t* data, std::size_t size) {
  return split_files<3>(data, size);
}

inline std::string scratch_dir(const char* name) {
  const std::string dir = scratch_path(name);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  if (ec) finding("cannot create scratch directory " + dir + ": " + ec.message());
  return dir;
}

inline void put_model_files(const std::string& dir, ColmapFormat f,
                            const std::array<std::string, 3>& files) {
  const std::array<std::string, 3> names = colmap_file_names(f);
  for (int i = 0; i < 3; ++i) {
    write_bytes(dir + "/" + names[i], files[i].data(), files[i].size());
  }
}

inline void put_rig_files(const std::string& dir, ColmapFormat f, const std::string& rigs,
                          const std::string& frames) {
  const std::array<std::string, 2> names = colmap_rig_file_names(f);
  write_bytes(dir + "/" + names[0], rigs.data(), rigs.size());
  write_bytes(dir + "/" + names[1], frames.data(), frames.size());
}

inline std::array<std::string, 3> get_model_files(const std::string& dir, ColmapFormat f) {
  const std::array<std::string, 3> names = colmap_file_names(f);
  std::array<std::string, 3> files;
  for (int i = 0; i < 3; ++i) {
    std::ifstream in(dir + "/" + names[i], std::ios::binary);
    if (!in) finding("cannot read back " + dir + "/" + names[i]);
    files[i].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return files;
}

inline bool same_pose(const ColmapRigidPose& a, const ColmapRigidPose& b) {
  for (int k = 0; k < 4; ++k) {
    if (!same_bits(a.qvec[k], b.qvec[k])) return false;
  }
  for (int k = 0; k < 3; ++k) {
    if (!same_bits(a.tvec[k], b.tvec[k])) return false;
  }
  return true;
}

// Bit-for-bit equality of two models' rigs and frames.
inline bool same_rigs(const ColmapModel& a, const ColmapModel& b) {
  if (a.has_rigs != b.has_rigs || a.rigs.size() != b.rigs.size() ||
      a.frames.size() != b.frames.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.rigs.size(); ++i) {
    const ColmapRig &x = a.rigs[i], &y = b.rigs[i];
    if (x.rig_id != y.rig_id || x.sensors.size() != y.sensors.size()) return false;
    for (std::size_t k = 0; k < x.sensors.size(); ++k) {
      const ColmapRigSensor &p = x.sensors[k], &q = y.sensors[k];
      if (p.sensor.type != q.sensor.type || p.sensor.id != q.sensor.id ||
          p.sensor_from_rig.has_value() != q.sensor_from_rig.has_value()) {
        return false;
      }
      if (p.sensor_from_rig && !same_pose(*p.sensor_from_rig, *q.sensor_from_rig)) return false;
    }
  }
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    const ColmapFrame &x = a.frames[i], &y = b.frames[i];
    if (x.frame_id != y.frame_id || x.rig_id != y.rig_id || x.data.size() != y.data.size() ||
        !same_pose(x.rig_from_world, y.rig_from_world)) {
      return false;
    }
    for (std::size_t k = 0; k < x.data.size(); ++k) {
      if (x.data[k].sensor.type != y.data[k].sensor.type ||
          x.data[k].sensor.id != y.data[k].sensor.id || x.data[k].data_id != y.data[k].data_id) {
        return false;
      }
    }
  }
  return true;
}

// Bit-for-bit equality of two models.
inline bool same_model(const ColmapModel& a, const ColmapModel& b) {
  if (a.cameras.size() != b.cameras.size() || a.images.size() != b.images.size() ||
      a.points3D.size() != b.points3D.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    const ColmapCamera &x = a.cameras[i], &y = b.cameras[i];
    if (x.camera_id != y.camera_id || x.model_id != y.model_id || x.width != y.width ||
        x.height != y.height || x.params.size() != y.params.size()) {
      return false;
    }
    for (std::size_t k = 0; k < x.params.size(); ++k) {
      if (!same_bits(x.params[k], y.params[k])) return false;
    }
  }
  for (std::size_t i = 0; i < a.images.size(); ++i) {
    const ColmapImage &x = a.images[i], &y = b.images[i];
    if (x.image_id != y.image_id || x.camera_id != y.camera_id || x.name != y.name ||
        x.points2D.size() != y.points2D.size()) {
      return false;
    }
    for (int k = 0; k < 4; ++k) {
      if (!same_bits(x.qvec[k], y.qvec[k])) return false;
    }
    for (int k = 0; k < 3; ++k) {
      if (!same_bits(x.tvec[k], y.tvec[k])) return false;
    }
    for (std::size_t k = 0; k < x.points2D.size(); ++k) {
      const ColmapPoint2D &p = x.points2D[k], &q = y.points2D[k];
      if (!same_bits(p.xy.x(), q.xy.x()) || !same_bits(p.xy.y(), q.xy.y()) ||
          p.point3D_id != q.point3D_id) {
        return false;
      }
    }
  }
  for (std::size_t i = 0; i < a.points3D.size(); ++i) {
    const ColmapPoint3D &x = a.points3D[i], &y = b.points3D[i];
    if (x.point3D_id != y.point3D_id || x.rgb != y.rgb || !same_bits(x.error, y.error) ||
        x.track.size() != y.track.size()) {
      return false;
    }
    for (int k = 0; k < 3; ++k) {
      if (!same_bits(x.xyz[k], y.xyz[k])) return false;
    }
    for (std::size_t k = 0; k < x.track.size(); ++k) {
      if (x.track[k].image_id != y.track[k].image_id ||
          x.track[k].point2D_idx != y.track[k].point2D_idx) {
        return false;
      }
    }
  }
  return same_rigs(a, b);
}

// read_colmap_model(dir, format): true with *model set when accepted; false for a FileFormatError
// whose message starts with one of the model's file paths; any other InputError is a finding
// (the files are regular and readable), and other exceptions escape to libFuzzer.
inline bool read_model(const std::string& dir, ColmapFormat format, ColmapModel* model) {
  try {
    *model = read_colmap_model(dir, format);
    return true;
  } catch (const FileFormatError& e) {
    bool named = false;
    for (const std::string& name : colmap_model_file_names(format, /*with_rigs=*/true)) {
      const std::string path = dir + "/" + name + ":";
      named = named || std::strncmp(e.what(), path.c_str(), path.size()) == 0;
    }
    if (!named) finding(std::string("error message does not start with a file path: ") + e.what());
    return false;
  } catch (const InputError& e) {
    finding(std::string("read_colmap_model threw ") + typeid(e).name() +
            " on regular files: " + e.what());
  }
}

// Whether some image name holds a character COLMAP's text format cannot (whitespace).
inline bool has_untextable_name(const ColmapModel& m) {
  for (const ColmapImage& im : m.images) {
    if (im.name.find_first_of(" \t\r\v\f\n") != std::string::npos) return true;
  }
  return false;
}

// An accepted model: validates, and writing then reading it in either format gives it back bit
// for bit; its binary files are `binary` when given (the binary round trip is byte-identical).
inline void check_accepted_model(const ColmapModel& model, const std::string& work,
                                 const std::array<std::string, 3>* binary) {
  try {
    validate_colmap_model(model, "accepted");
  } catch (const InputError& e) {
    finding(std::string("read_colmap_model accepted a model validate rejects: ") + e.what());
  }
  const std::string bin = work + "/bin";
  const std::string txt = work + "/txt";
  try {
    write_colmap_model(bin, model, ColmapFormat::kBinary);
  } catch (const InputError& e) {
    finding(std::string("writing an accepted model as binary threw: ") + e.what());
  }
  if (binary != nullptr && get_model_files(bin, ColmapFormat::kBinary) != *binary) {
    finding("binary read -> write is not byte-identical");
  }
  ColmapModel back;
  if (!read_model(bin, ColmapFormat::kBinary, &back)) finding("written binary model is rejected");
  if (!same_model(model, back)) finding("binary write -> read is not bit-exact");
  try {
    write_colmap_model(txt, model, ColmapFormat::kText);
  } catch (const FileFormatError& e) {
    if (!has_untextable_name(model)) {
      finding(std::string("writing an accepted model as text threw: ") + e.what());
    }
    return;
  } catch (const InputError& e) {
    finding(std::string("writing an accepted model as text threw: ") + e.what());
  }
  if (has_untextable_name(model)) finding("a name with whitespace was written as text");
  if (!read_model(txt, ColmapFormat::kText, &back)) finding("written text model is rejected");
  if (!same_model(model, back)) finding("text write -> read is not bit-exact");
  const std::array<std::string, 3> text = get_model_files(txt, ColmapFormat::kText);
  try {
    write_colmap_model(txt, back, ColmapFormat::kText);
  } catch (const InputError& e) {
    finding(std::string("rewriting a text model threw: ") + e.what());
  }
  if (get_model_files(txt, ColmapFormat::kText) != text) {
    finding("text read -> write is not identical");
  }
}

// The whole target: split, write, read as `format`, check, clean up.
inline void read_and_check_model(const std::uint8_t* data, std::size_t size, ColmapFormat format,
                                 const char* name) {
  const std::string work = scratch_dir(name);
  const std::string in = work + "/in";
  std::filesystem::create_directory(in);
  const std::array<std::string, 3> files = split_model_input(data, size);
  put_model_files(in, format, files);
  ColmapModel model;
  if (read_model(in, format, &model)) {
    check_accepted_model(model, work, format == ColmapFormat::kBinary ? &files : nullptr);
  }
  std::error_code ec;
  std::filesystem::remove_all(work, ec);
}

// The rigs targets: colmap_small_model() in `format` with the input's rigs and frames files; an
// accepted model is checked as above, and its binary rigs and frames files are the input's.
inline void read_and_check_rigs(const std::uint8_t* data, std::size_t size, ColmapFormat format,
                                const char* name) {
  const std::string work = scratch_dir(name);
  const std::string in = work + "/in";
  try {
    write_colmap_model(in, testing::colmap_small_model(), format);
  } catch (const InputError& e) {
    finding(std::string("the rigs targets' base model is rejected: ") + e.what());
  }
  const auto [rigs, frames] = split_files<2>(data, size);
  put_rig_files(in, format, rigs, frames);
  ColmapModel model;
  if (read_model(in, format, &model)) {
    if (!model.has_rigs) finding("a model with rigs and frames files was read without them");
    check_accepted_model(model, work, nullptr);
    if (format == ColmapFormat::kBinary) {
      const std::string out = work + "/bin";
      std::ifstream r(out + "/rigs.bin", std::ios::binary),
          f(out + "/frames.bin", std::ios::binary);
      const std::string rigs_back{std::istreambuf_iterator<char>(r), {}};
      const std::string frames_back{std::istreambuf_iterator<char>(f), {}};
      if (rigs_back != rigs || frames_back != frames) {
        finding("binary rigs/frames read -> write is not byte-identical");
      }
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(work, ec);
}

}  // namespace fuzz
}  // namespace se3ba
