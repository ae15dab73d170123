// File output that never destroys what a path points at: a regular file either appears complete
// under its final name or not at all; a device, FIFO, socket or standard stream is written
// through; "-" is standard output.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace se3ba {

// Where a write to a path goes, decided the way open(2) would follow it.
struct OutputTarget {
  enum class Kind {
    kReplace,       // a regular file (or a new one): written to a temporary beside it, renamed
    kWriteThrough,  // an existing device, FIFO or socket: opened for writing and streamed
    kDescriptor,    // "-", /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N: the open fd N
  };
  Kind kind = Kind::kReplace;
  // kReplace: the file that is replaced, every symlink on the way resolved (so a symlink to a
  // file keeps pointing at it); kWriteThrough: the node; kDescriptor: "-" or the path given.
  std::string path;
  int fd = -1;  // kDescriptor only
};

// Resolves `path` (at most 40 symlinks; relative link targets against the link's directory).
// Throws FileIoError for an empty path, a directory, a symlink loop, or a path that cannot be
// examined (e.g. a component without search permission).
OutputTarget resolve_output_target(const std::string& path);

// "standard output" for "-" (and the other descriptor spellings: "standard error",
// "file descriptor N"), else the path: what messages call an output.
std::string describe_output(const std::string& path);

// Writes `path` by calling `write` on a stream, according to resolve_output_target:
// - kReplace: to a temporary file ".<name>.tmp-XXXXXX" in the target's directory, then flushed,
//   fsync-ed and renamed over the target. If `write` throws, or any step fails, the temporary is
//   removed, the target is left untouched (an existing file keeps its old content) and the
//   exception propagates. A new file gets mode 0666 & ~umask; a replaced file keeps its mode.
//   Two processes writing the same path leave one of the two files complete, never a mix.
// - kWriteThrough, kDescriptor: streamed as written; what was written before a failure stays
//   written (a device or a pipe cannot take it back).
// I/O failures (ENOSPC, EPIPE, EIO, a missing directory, …) throw FileIoError naming the path.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

enum class Compression { kNone, kBzip2 };

// As above; with kBzip2 what `write` writes is bzip2-compressed (libbz2, block size 900k) on its
// way to the file, so the file is a .bz2 that `bzip2 -d` and read_bal read.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           Compression compression);

}  // namespace se3ba
