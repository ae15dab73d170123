// Atomic file output: a file either appears complete under its final name or not at all.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace se3ba {

// Writes `path` by calling `write` on a stream to a temporary file in the same directory
// (".<name>.tmp-XXXXXX"), then flushing, fsync-ing and renaming it over `path`. If `write`
// throws, or any step fails, the temporary is removed, `path` is left untouched (an existing
// file keeps its old content) and the exception propagates; I/O failures throw FileIoError.
// Refuses (FileIoError) when `path` is a directory or its directory does not exist.
// A new file gets mode 0666 & ~umask; a replaced file keeps its mode.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

enum class Compression { kNone, kBzip2 };

// As above; with kBzip2 what `write` writes is bzip2-compressed (libbz2, block size 900k) on its
// way to the file, so the file is a .bz2 that `bzip2 -d` and read_bal read.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           Compression compression);

}  // namespace se3ba
