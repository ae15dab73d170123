// Atomic file output (temp file in the same directory + rename).
#include "se3ba/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <vector>

#include "se3ba/io/bzip2_stream.h"
#include "se3ba/io/errors.h"

namespace se3ba {
namespace {

// The process umask, read without changing it (Linux: /proc/self/status), else 022.
mode_t current_umask() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  mode_t mask = 022;
  if (f == nullptr) return mask;
  char line[256];
  while (std::fgets(line, sizeof(line), f) != nullptr) {
    unsigned int value = 0;
    if (std::sscanf(line, "Umask: %o", &value) == 1) {
      mask = static_cast<mode_t>(value);
      break;
    }
  }
  std::fclose(f);
  return mask;
}

// Removes the temporary file unless release() was called.
class TempFileGuard {
 public:
  explicit TempFileGuard(std::string path) : path_(std::move(path)) {}
  ~TempFileGuard() {
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;
  void release() { path_.clear(); }

 private:
  std::string path_;
};

}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  write_file_atomically(path, write, Compression::kNone);
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           Compression compression) {
  namespace fs = std::filesystem;
  if (path.empty()) throw FileIoError("cannot write a file with an empty path");
  struct stat target_stat {};
  const bool target_exists = ::stat(path.c_str(), &target_stat) == 0;
  if (target_exists && S_ISDIR(target_stat.st_mode)) {
    throw FileIoError(path + ": is a directory, expected a file path to write");
  }
  const fs::path target(path);
  if (!target.has_filename()) throw FileIoError(path + ": expected a file path, not a directory");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  struct stat dir_stat {};
  if (::stat(dir.c_str(), &dir_stat) != 0 || !S_ISDIR(dir_stat.st_mode)) {
    throw FileIoError(path + ": cannot write: directory '" + dir.string() + "' does not exist");
  }

  std::string temp = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> temp_buffer(temp.begin(), temp.end());
  temp_buffer.push_back('\0');
  const int fd = ::mkstemp(temp_buffer.data());
  if (fd < 0) {
    throw FileIoError(path + ": cannot create a temporary file in '" + dir.string() +
                      "': " + errno_text());
  }
  temp = temp_buffer.data();
  TempFileGuard guard(temp);
  const mode_t mode = target_exists ? (target_stat.st_mode & 07777) : (0666 & ~current_umask());
  const bool chmod_ok = ::fchmod(fd, mode) == 0;
  ::close(fd);
  if (!chmod_ok) throw FileIoError(temp + ": cannot set permissions: " + errno_text());

  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw FileIoError(temp + ": cannot open for writing: " + errno_text());
    if (compression == Compression::kBzip2) {
      Bz2OutBuf buffer(&out, path);
      std::ostream compressed(&buffer);
      compressed.exceptions(std::ios::badbit);  // rethrow the streambuf's FileIoError
      write(compressed);
      if (!compressed) throw FileIoError(path + ": write failed");
      buffer.finish();
    } else {
      write(out);
    }
    out.flush();
    if (!out) throw FileIoError(path + ": write failed: " + errno_text());
    out.close();
    if (out.fail()) throw FileIoError(path + ": closing the file failed: " + errno_text());
  }
  const int sync_fd = ::open(temp.c_str(), O_RDONLY);
  if (sync_fd < 0) throw FileIoError(temp + ": cannot reopen for fsync: " + errno_text());
  const bool sync_ok = ::fsync(sync_fd) == 0;
  ::close(sync_fd);
  if (!sync_ok) throw FileIoError(path + ": fsync failed: " + errno_text());
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    throw FileIoError(path + ": cannot rename the temporary file into place: " + errno_text());
  }
  guard.release();
}

}  // namespace se3ba
