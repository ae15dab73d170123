// Tests of write_file_atomically: content, replacement, no partial or temporary files on failure.
#include "se3ba/io/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/files.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/scene.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::read_bytes;

// A fresh empty directory per test.
std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "se3ba_atomic_file_test/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::set<std::string> listing(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    names.insert(entry.path().filename().string());
  }
  return names;
}

TEST(WriteFileAtomically, WritesTheContent) {
  const std::string dir = fresh_dir("writes");
  const std::string path = dir + "/out.txt";
  write_file_atomically(path, [](std::ostream& out) { out << "hello\n" << 42; });
  EXPECT_EQ(read_bytes(path), "hello\n42");
  EXPECT_EQ(listing(dir), std::set<std::string>{"out.txt"});  // no temporary left behind
}

TEST(WriteFileAtomically, ReplacesAnExistingFile) {
  const std::string dir = fresh_dir("replaces");
  const std::string path = dir + "/out.txt";
  write_file_atomically(path, [](std::ostream& out) { out << "a much longer old content"; });
  write_file_atomically(path, [](std::ostream& out) { out << "new"; });
  EXPECT_EQ(read_bytes(path), "new");
  EXPECT_EQ(listing(dir), std::set<std::string>{"out.txt"});
}

TEST(WriteFileAtomically, ThrowingWriterLeavesNoFileAndNoTemporary) {
  const std::string dir = fresh_dir("throwing_new");
  const std::string path = dir + "/out.txt";
  EXPECT_THROW(write_file_atomically(path,
                                     [](std::ostream& out) {
                                       out << "partial data";
                                       throw std::runtime_error("writer failed");
                                     }),
               std::runtime_error);
  EXPECT_TRUE(listing(dir).empty());
}

TEST(WriteFileAtomically, ThrowingWriterKeepsTheOldFileIntact) {
  const std::string dir = fresh_dir("throwing_existing");
  const std::string path = dir + "/out.txt";
  write_file_atomically(path, [](std::ostream& out) { out << "old content"; });
  try {
    write_file_atomically(path, [](std::ostream& out) {
      out << "partial";
      throw FileFormatError("bad scene");
    });
    ADD_FAILURE() << "expected the writer's exception";
  } catch (const FileFormatError& e) {
    EXPECT_STREQ(e.what(), "bad scene");  // propagated unchanged
  }
  EXPECT_EQ(read_bytes(path), "old content");
  EXPECT_EQ(listing(dir), std::set<std::string>{"out.txt"});
}

TEST(WriteFileAtomically, FailedStreamIsAnIoErrorAndLeavesNoFile) {
  const std::string dir = fresh_dir("failed_stream");
  const std::string path = dir + "/out.txt";
  EXPECT_THROW(write_file_atomically(path,
                                     [](std::ostream& out) {
                                       out << "data";
                                       out.setstate(std::ios::badbit);
                                     }),
               FileIoError);
  EXPECT_TRUE(listing(dir).empty());
}

TEST(WriteFileAtomically, RefusesADirectory) {
  const std::string dir = fresh_dir("refuses_dir");
  fs::create_directories(dir + "/sub");
  try {
    write_file_atomically(dir + "/sub", [](std::ostream& out) { out << "x"; });
    ADD_FAILURE() << "expected FileIoError";
  } catch (const FileIoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a directory"));
  }
  EXPECT_EQ(listing(dir), std::set<std::string>{"sub"});
  EXPECT_TRUE(fs::is_empty(dir + "/sub"));
}

TEST(WriteFileAtomically, RefusesAMissingDirectory) {
  const std::string dir = fresh_dir("missing_dir");
  EXPECT_THROW(write_file_atomically(dir + "/no/such/out.txt", [](std::ostream&) {}), FileIoError);
  EXPECT_THROW(write_file_atomically("", [](std::ostream&) {}), FileIoError);
}

TEST(WriteFileAtomically, NewFileGetsUmaskPermissionsAndReplacedFileKeepsItsMode) {
  const std::string dir = fresh_dir("modes");
  const std::string path = dir + "/out.txt";
  const mode_t mask = ::umask(022);
  ::umask(mask);
  write_file_atomically(path, [](std::ostream& out) { out << "x"; });
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  write_file_atomically(path, [](std::ostream& out) { out << "y"; });
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

TEST(WriteFileAtomically, Bzip2CompressionWritesAStreamReadBalReads) {
  const std::string dir = fresh_dir("bzip2");
  const std::string path = dir + "/scene.bin";
  const std::string text = "1 1 1\n0 0 1.5 2.5\n0\n0\n0\n0\n0\n0\n100\n0\n0\n1\n2\n-3\n";
  write_file_atomically(
      path, [&](std::ostream& out) { out << text; }, Compression::kBzip2);
  const std::string bytes = read_bytes(path);
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes.substr(0, 3), "BZh");
  EXPECT_EQ(bytes.find("0 0 1.5 2.5"), std::string::npos);  // compressed, not plain text
  const BalScene scene = read_bal(path);
  ASSERT_EQ(scene.num_observations(), 1);
  EXPECT_EQ(scene.observations[0].uv, Vec2(1.5, 2.5));
  EXPECT_EQ(scene.points[0], Vec3(1, 2, -3));
  EXPECT_EQ(listing(dir), std::set<std::string>{"scene.bin"});
}

TEST(WriteFileAtomically, ThrowingWriterWithCompressionLeavesNoFile) {
  const std::string dir = fresh_dir("bzip2_throwing");
  EXPECT_THROW(write_file_atomically(
                   dir + "/out.bz2",
                   [](std::ostream& out) {
                     for (int i = 0; i < 100000; ++i) out << i << '\n';
                     throw std::runtime_error("writer failed");
                   },
                   Compression::kBzip2),
               std::runtime_error);
  EXPECT_TRUE(listing(dir).empty());
}

}  // namespace
}  // namespace se3ba
