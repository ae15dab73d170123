// File output: temp file beside the target + rename for regular files; write-through for
// devices, FIFOs, sockets and open descriptors.
#include "se3ba/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <streambuf>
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

// An output streambuf on a file descriptor: write(2) with EINTR retried; the first failure's
// errno is kept and every later write fails too.
class FdOutBuf : public std::streambuf {
 public:
  explicit FdOutBuf(int fd) : fd_(fd), buffer_(std::size_t{1} << 16) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    if (error_ != 0) return false;
    for (const char* p = pbase(); p < pptr();) {
      const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      p += n;
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return true;
  }

  int fd_;
  int error_ = 0;
  std::vector<char> buffer_;
};

// The descriptor a path names: 1 for "-" and /dev/stdout, 2 for /dev/stderr, N for
// "/dev/fd/N", "/proc/self/fd/N" and "/proc/<own pid>/fd/N"; -1 otherwise.
int descriptor_number(const std::string& path) {
  if (path == "-" || path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  std::string rest;
  const std::string own = "/proc/" + std::to_string(::getpid()) + "/fd/";
  for (const std::string& prefix : {std::string("/dev/fd/"), std::string("/proc/self/fd/"), own}) {
    if (path.compare(0, prefix.size(), prefix) == 0) rest = path.substr(prefix.size());
  }
  if (rest.empty() || rest.size() > 6 || rest.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::stoi(rest);
}

// Streams `write` (compressed or not) through `fd`; `name` is what messages call it.
void stream_to_fd(int fd, const std::string& name, const std::function<void(std::ostream&)>& write,
                  Compression compression) {
  FdOutBuf buffer(fd);
  std::ostream out(&buffer);
  const auto fail = [&](const std::string& what) {
    const int error = buffer.error();
    throw FileIoError(name + ": " + what +
                      (error != 0 ? ": " + std::string(std::strerror(error)) : ""));
  };
  if (compression == Compression::kBzip2) {
    Bz2OutBuf compressing(&out, name);
    std::ostream compressed(&compressing);
    compressed.exceptions(std::ios::badbit);  // rethrow the streambuf's FileIoError
    write(compressed);
    if (!compressed) fail("write failed");
    compressing.finish();
  } else {
    write(out);
  }
  out.flush();
  if (!out || buffer.error() != 0) fail("write failed");
}

}  // namespace

std::string describe_output(const std::string& path) {
  const int fd = descriptor_number(path);
  if (fd == 1) return "standard output";
  if (fd == 2) return "standard error";
  return path;
}

OutputTarget resolve_output_target(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) throw FileIoError("cannot write a file with an empty path");
  fs::path current(path);
  for (int hops = 0; hops <= 40; ++hops) {
    const std::string text = current.string();
    const int fd = descriptor_number(text);
    if (fd >= 0) return {OutputTarget::Kind::kDescriptor, hops == 0 ? path : text, fd};
    struct stat st {};
    if (::lstat(text.c_str(), &st) != 0) {
      if (errno == ENOENT) return {OutputTarget::Kind::kReplace, text, -1};  // a new file
      throw FileIoError(path + ": cannot examine '" + text + "': " + errno_text());
    }
    if (S_ISDIR(st.st_mode)) {
      throw FileIoError(path + ": is a directory, expected a file path to write");
    }
    if (S_ISREG(st.st_mode)) return {OutputTarget::Kind::kReplace, text, -1};
    if (!S_ISLNK(st.st_mode)) return {OutputTarget::Kind::kWriteThrough, text, -1};
    std::error_code ec;
    const fs::path link = fs::read_symlink(current, ec);
    if (ec) throw FileIoError(path + ": cannot read the symlink '" + text + "': " + ec.message());
    // A /proc "magic" link (e.g. to "pipe:[1234]") names no path: open(2) follows it itself.
    if (text.compare(0, 6, "/proc/") == 0 && !link.is_absolute()) {
      struct stat node {};
      if (::stat(text.c_str(), &node) != 0) {
        throw FileIoError(path + ": cannot examine '" + text + "': " + errno_text());
      }
      if (S_ISDIR(node.st_mode)) {
        throw FileIoError(path + ": is a directory, expected a file path to write");
      }
      return {OutputTarget::Kind::kWriteThrough, text, -1};
    }
    current = link.is_absolute() ? link : current.parent_path() / link;
  }
  throw FileIoError(path + ": too many levels of symbolic links");
}

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  write_file_atomically(path, write, Compression::kNone);
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           Compression compression) {
  namespace fs = std::filesystem;
  const OutputTarget resolved = resolve_output_target(path);
  if (resolved.kind == OutputTarget::Kind::kDescriptor) {
    if (::fcntl(resolved.fd, F_GETFL) == -1) {
      throw FileIoError(path + ": file descriptor " + std::to_string(resolved.fd) + " is not open");
    }
    stream_to_fd(resolved.fd, describe_output(path), write, compression);
    return;
  }
  if (resolved.kind == OutputTarget::Kind::kWriteThrough) {
    const int fd = ::open(resolved.path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw FileIoError(path + ": cannot open for writing: " + errno_text());
    try {
      stream_to_fd(fd, path, write, compression);
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0) throw FileIoError(path + ": closing failed: " + errno_text());
    return;
  }

  const fs::path target(resolved.path);
  const std::string name = path == resolved.path ? path : path + " (-> " + resolved.path + ")";
  if (!target.has_filename()) throw FileIoError(path + ": expected a file path, not a directory");
  struct stat target_stat {};
  const bool target_exists = ::stat(resolved.path.c_str(), &target_stat) == 0;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  struct stat dir_stat {};
  if (::stat(dir.c_str(), &dir_stat) != 0 || !S_ISDIR(dir_stat.st_mode)) {
    throw FileIoError(name + ": cannot write: directory '" + dir.string() + "' does not exist");
  }

  std::string temp = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> temp_buffer(temp.begin(), temp.end());
  temp_buffer.push_back('\0');
  const int fd = ::mkstemp(temp_buffer.data());
  if (fd < 0) {
    throw FileIoError(name + ": cannot create a temporary file in '" + dir.string() +
                      "': " + errno_text());
  }
  temp = temp_buffer.data();
  TempFileGuard guard(temp);
  const mode_t mode = target_exists ? (target_stat.st_mode & 07777) : (0666 & ~current_umask());
  if (::fchmod(fd, mode) != 0) {
    const std::string reason = errno_text();
    ::close(fd);
    throw FileIoError(temp + ": cannot set permissions: " + reason);
  }
  try {
    stream_to_fd(fd, name, write, compression);
  } catch (...) {
    ::close(fd);
    throw;
  }
  const bool sync_ok = ::fsync(fd) == 0;
  const std::string sync_error = sync_ok ? "" : errno_text();
  if (::close(fd) != 0) throw FileIoError(name + ": closing the file failed: " + errno_text());
  if (!sync_ok) throw FileIoError(name + ": fsync failed: " + sync_error);
  if (std::rename(temp.c_str(), resolved.path.c_str()) != 0) {
    throw FileIoError(name + ": cannot rename the temporary file into place: " + errno_text());
  }
  guard.release();
}

}  // namespace se3ba
