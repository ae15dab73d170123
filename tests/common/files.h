// Files of the tests: a fresh scratch directory per test (an object, or a fixture holding one),
// whole-file reads and raw writes (so broken files can be written at all), directory listings.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace se3ba::testing {

namespace fs = std::filesystem;

// `name` with every character but [A-Za-z0-9] turned to '_': a test's name as one path component
// (a parameterized test's name holds '/').
inline std::string path_component(std::string name) {
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

// <tmp>/<prefix><suite>_<test>_<pid> of the running test (path_component), emptied, created
// (unless `create` is false) and removed with the object.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix, bool create = true) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name =
        path_component(std::string(info->test_suite_name()) + "_" + info->name());
    dir_ = fs::temp_directory_path() / (prefix + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    if (create) fs::create_directories(dir_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const fs::path& dir() const { return dir_; }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

// A fixture with a ScratchDir per test: dir_ and path(name) inside it.
class ScratchDirTest : public ::testing::Test {
 protected:
  explicit ScratchDirTest(const std::string& prefix, bool create = true)
      : scratch_(prefix, create), dir_(scratch_.dir()) {}
  std::string path(const std::string& name) const { return scratch_.path(name); }

  ScratchDir scratch_;
  const fs::path dir_;
};

// <tmp>/<prefix><pid>: a directory of this test process's own, created on first use and removed
// when the process exits. ctest runs every test in a process of its own, two at a time, so a
// directory shared by name would let one test's files overwrite another's.
inline std::string process_scratch_dir(const std::string& prefix) {
  struct Owned {
    fs::path dir;
    explicit Owned(fs::path d) : dir(std::move(d)) {
      fs::remove_all(dir);
      fs::create_directories(dir);
    }
    ~Owned() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  };
  static std::map<std::string, std::unique_ptr<Owned>> dirs;
  std::unique_ptr<Owned>& owned = dirs[prefix];
  if (!owned) {
    owned =
        std::make_unique<Owned>(fs::temp_directory_path() / (prefix + std::to_string(::getpid())));
  }
  return owned->dir.string();
}

// <process_scratch_dir(prefix)>/<test name><suffix> (path_component): emptied and created, and
// removed with the process's scratch directory.
inline std::string fresh_test_dir(const std::string& prefix, const std::string& suffix = "") {
  const fs::path dir =
      fs::path(process_scratch_dir(prefix)) /
      path_component(::testing::UnitTest::GetInstance()->current_test_info()->name() + suffix);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// The whole file ("" when it cannot be read).
inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << "cannot write " << path;
}

// The rest of the first line of `text` that starts with `prefix`; nullopt when no line does.
// (Plain string search: GCC 12's <regex> trips -Wmaybe-uninitialized under the sanitizers.)
inline std::optional<std::string> line_after(const std::string& text, const std::string& prefix) {
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    if (text.compare(begin, prefix.size(), prefix) == 0 && end - begin >= prefix.size())
      return text.substr(begin + prefix.size(), end - begin - prefix.size());
    begin = end + 1;
  }
  return std::nullopt;
}

// Every entry of `dir` (names only), sorted.
inline std::vector<std::string> list_dir(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace se3ba::testing
