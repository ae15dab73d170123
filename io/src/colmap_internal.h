// Internal to se3ba::io: the format readers and serializers behind colmap.h, and the checks they
// share. Not installed.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "se3ba/io/colmap.h"

namespace se3ba {
namespace colmap_detail {

// Names of the files as they appear in messages (paths when reading or writing); rigs and frames
// are empty for a model without them.
struct FileNames {
  std::string cameras, images, points3D, rigs, frames;
};

// Where each record starts: a byte offset (binary) or a line number (text), by record index.
struct RecordLocations {
  const char* unit = "byte";  // "byte" | "line"
  std::vector<std::uint64_t> cameras, images, points3D, rigs, frames;
};

// "camera 7 (record 2 of 5, line 12)": the id, the record index and, when known, its location.
std::string record_label(const char* kind, std::uint64_t id, std::size_t index, std::size_t count,
                         const std::vector<std::uint64_t>* locations, const char* unit);

// Parses the three files, and the rigs and frames files when paths.rigs is set (has_rigs); checks
// the structure (sizes, counts, syntax, model ids/names and parameter counts, sensor types) but
// not the links between records (validate does). No index is built.
ColmapModel read_binary(const FileNames& paths, RecordLocations* locations);
ColmapModel read_text(const FileNames& paths, RecordLocations* locations);

// The three files' bytes, in the order cameras, images, points3D. The model must be valid.
// serialize_text throws FileFormatError (naming names.images) for a name holding whitespace.
std::array<std::string, 3> serialize_binary(const ColmapModel& model);
std::array<std::string, 3> serialize_text(const ColmapModel& model, const FileNames& names);
// The rigs and frames files' bytes. The model must be valid.
std::array<std::string, 2> serialize_rigs_binary(const ColmapModel& model);
std::array<std::string, 2> serialize_rigs_text(const ColmapModel& model);

// The checks of rigs and frames (validate's last step), given the camera and image id indices.
void validate_rigs(const ColmapModel& model, const FileNames& names,
                   const RecordLocations* locations,
                   const std::unordered_map<std::uint32_t, std::size_t>& camera_index,
                   const std::unordered_map<std::uint32_t, std::size_t>& image_index);

// validate_colmap_model with a prefix per file and optional record locations.
void validate(const ColmapModel& model, const FileNames& names, const RecordLocations* locations);

}  // namespace colmap_detail
}  // namespace se3ba
