// Tests of write_file_atomically: content, replacement, no partial or temporary files on failure;
// what a path resolves to (symlinks, devices, FIFOs, descriptors) and that writing through such
// a path leaves the node what it was.
#include "se3ba/io/atomic_file.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/files.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/scene.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::read_bytes;

// A fresh empty directory per test, inside one the test process removes when it exits.
std::string fresh_dir(const std::string& name) {
  return testing::fresh_test_dir("se3ba_atomic_file_test_", "_" + name);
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

// --- what a path resolves to ---

using Kind = OutputTarget::Kind;

TEST(ResolveOutputTarget, DescriptorSpellings) {
  for (const auto& [path, fd] : std::vector<std::pair<std::string, int>>{
           {"-", 1},
           {"/dev/stdout", 1},
           {"/dev/stderr", 2},
           {"/dev/fd/1", 1},
           {"/proc/self/fd/2", 2},
           {"/proc/" + std::to_string(::getpid()) + "/fd/7", 7}}) {
    SCOPED_TRACE(path);
    const OutputTarget target = resolve_output_target(path);
    EXPECT_EQ(target.kind, Kind::kDescriptor);
    EXPECT_EQ(target.fd, fd);
  }
  EXPECT_EQ(describe_output("-"), "standard output");
  EXPECT_EQ(describe_output("/dev/fd/2"), "standard error");
  EXPECT_EQ(describe_output("out.txt"), "out.txt");
}

TEST(ResolveOutputTarget, FilesAndSymlinkChains) {
  const std::string dir = fresh_dir("resolve");
  EXPECT_EQ(resolve_output_target(dir + "/new.txt").kind, Kind::kReplace);
  EXPECT_EQ(resolve_output_target(dir + "/new.txt").path, dir + "/new.txt");
  fs::create_directories(dir + "/real");
  { std::ofstream(dir + "/real/target.txt") << "old"; }
  fs::create_symlink("real/target.txt", dir + "/relative_link");       // relative to the link
  fs::create_symlink(dir + "/relative_link", dir + "/absolute_link");  // a chain of two
  fs::create_symlink("real/missing.txt", dir + "/dangling_link");
  for (const std::string link : {"/relative_link", "/absolute_link"}) {
    const OutputTarget target = resolve_output_target(dir + link);
    EXPECT_EQ(target.kind, Kind::kReplace) << link;
    EXPECT_TRUE(fs::equivalent(target.path, dir + "/real/target.txt")) << target.path;
  }
  // A dangling link: the file it names is created, as open(2) would.
  EXPECT_EQ(fs::path(resolve_output_target(dir + "/dangling_link").path).lexically_normal(),
            fs::path(dir + "/real/missing.txt").lexically_normal());
}

TEST(ResolveOutputTarget, RefusesDirectoriesLoopsAndEmptyPaths) {
  const std::string dir = fresh_dir("resolve_refuses");
  fs::create_symlink("loop_b", dir + "/loop_a");
  fs::create_symlink("loop_a", dir + "/loop_b");
  fs::create_directories(dir + "/sub");
  fs::create_symlink("sub", dir + "/link_to_dir");
  for (const std::string& path : {dir + "/loop_a", dir + "/sub", dir + "/link_to_dir"}) {
    EXPECT_THROW(resolve_output_target(path), FileIoError) << path;
  }
  EXPECT_THROW(resolve_output_target(""), FileIoError);
  try {
    resolve_output_target(dir + "/loop_a");
  } catch (const FileIoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("too many levels of symbolic links"));
  }
}

// --- writing through symlinks, FIFOs, devices and descriptors ---

TEST(WriteFileAtomically, SymlinkToAFileReplacesTheTargetAndKeepsTheLink) {
  const std::string dir = fresh_dir("symlink");
  { std::ofstream(dir + "/target.txt") << "old"; }
  ASSERT_EQ(::chmod((dir + "/target.txt").c_str(), 0640), 0);
  fs::create_symlink("target.txt", dir + "/link.txt");
  write_file_atomically(dir + "/link.txt", [](std::ostream& out) { out << "new"; });
  EXPECT_TRUE(fs::is_symlink(dir + "/link.txt"));
  EXPECT_EQ(fs::read_symlink(dir + "/link.txt"), "target.txt");
  EXPECT_EQ(read_bytes(dir + "/target.txt"), "new");
  struct stat st {};
  ASSERT_EQ(::stat((dir + "/target.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(listing(dir), (std::set<std::string>{"link.txt", "target.txt"}));
}

TEST(WriteFileAtomically, SymlinkIntoAnotherDirectoryPutsTheTemporaryThere) {
  const std::string dir = fresh_dir("symlink_other_dir");
  fs::create_directories(dir + "/a");
  fs::create_directories(dir + "/b");
  { std::ofstream(dir + "/b/target.txt") << "old"; }
  fs::create_symlink("../b/target.txt", dir + "/a/link.txt");
  write_file_atomically(dir + "/a/link.txt", [](std::ostream& out) { out << "new"; });
  EXPECT_TRUE(fs::is_symlink(dir + "/a/link.txt"));
  EXPECT_EQ(read_bytes(dir + "/b/target.txt"), "new");
  EXPECT_EQ(listing(dir + "/a"), std::set<std::string>{"link.txt"});
  EXPECT_EQ(listing(dir + "/b"), std::set<std::string>{"target.txt"});
}

TEST(WriteFileAtomically, FifoIsWrittenThroughAndStaysAFifo) {
  const std::string dir = fresh_dir("fifo");
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(resolve_output_target(fifo).kind, Kind::kWriteThrough);
  std::string expected;
  for (int i = 0; i < 50000; ++i) expected += std::to_string(i) + "\n";  // > a pipe's buffer
  auto reader = std::async(std::launch::async, [&] { return read_bytes(fifo); });
  write_file_atomically(fifo, [&](std::ostream& out) { out << expected; });
  EXPECT_EQ(reader.get(), expected);
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(listing(dir), std::set<std::string>{"pipe"});
}

TEST(WriteFileAtomically, FifoWhoseReaderLeavesIsAnIoErrorNamingThePath) {
  const std::string dir = fresh_dir("fifo_epipe");
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto old_handler = std::signal(SIGPIPE, SIG_IGN);  // EPIPE instead of death, as the tools
  auto reader = std::async(std::launch::async, [&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    char byte;
    if (fd >= 0) {
      [[maybe_unused]] const ssize_t n = ::read(fd, &byte, 1);
      ::close(fd);
    }
  });
  try {
    write_file_atomically(fifo, [](std::ostream& out) {
      const std::string block(1 << 16, 'x');
      for (int i = 0; i < 1000 && out; ++i) out << block;
    });
    ADD_FAILURE() << "expected FileIoError";
  } catch (const FileIoError& e) {
    EXPECT_THAT(e.what(), HasSubstr(fifo));
    EXPECT_THAT(e.what(), HasSubstr(std::strerror(EPIPE)));
  }
  reader.get();
  std::signal(SIGPIPE, old_handler);
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

// A character device of our own (mknod needs root and CAP_MKNOD; never the real /dev nodes).
bool make_char_device(const std::string& path, unsigned major_number, unsigned minor_number) {
  return ::mknod(path.c_str(), S_IFCHR | 0666, ::makedev(major_number, minor_number)) == 0;
}

TEST(WriteFileAtomically, FullDeviceIsAnIoErrorAndStaysADevice) {
  const std::string dir = fresh_dir("dev_full");
  const std::string device = dir + "/full";
  if (!make_char_device(device, 1, 7))
    GTEST_SKIP() << "cannot mknod here: " << std::strerror(errno);
  EXPECT_EQ(resolve_output_target(device).kind, Kind::kWriteThrough);
  try {
    write_file_atomically(device, [](std::ostream& out) { out << "some data\n"; });
    ADD_FAILURE() << "expected FileIoError";
  } catch (const FileIoError& e) {
    EXPECT_THAT(e.what(), HasSubstr(device));
    EXPECT_THAT(e.what(), HasSubstr(std::strerror(ENOSPC)));
  }
  struct stat st {};
  ASSERT_EQ(::lstat(device.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_EQ(st.st_rdev, ::makedev(1, 7));
  EXPECT_EQ(listing(dir), std::set<std::string>{"full"});
}

TEST(WriteFileAtomically, NullDeviceAndASymlinkToItAreWrittenThrough) {
  const std::string dir = fresh_dir("dev_null");
  const std::string device = dir + "/null";
  if (!make_char_device(device, 1, 3))
    GTEST_SKIP() << "cannot mknod here: " << std::strerror(errno);
  fs::create_symlink("null", dir + "/link");
  for (const std::string& path : {device, dir + "/link"}) {
    write_file_atomically(
        path, [](std::ostream& out) { out << "discarded"; }, Compression::kBzip2);
  }
  struct stat st {};
  ASSERT_EQ(::lstat(device.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_TRUE(fs::is_symlink(dir + "/link"));
  EXPECT_EQ(listing(dir), (std::set<std::string>{"link", "null"}));
}

TEST(WriteFileAtomically, DescriptorPathWritesToThatDescriptor) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const std::string path = "/dev/fd/" + std::to_string(fds[1]);
  write_file_atomically(path, [](std::ostream& out) { out << "through fd"; });
  EXPECT_NE(::fcntl(fds[1], F_GETFD), -1);  // still open: the caller's descriptor
  ::close(fds[1]);
  std::string got;
  char buffer[64];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof(buffer))) > 0;) got.append(buffer, n);
  ::close(fds[0]);
  EXPECT_EQ(got, "through fd");
  EXPECT_THROW(write_file_atomically("/dev/fd/987", [](std::ostream& out) { out << "x"; }),
               FileIoError);
}

// Many writers of one path at once: every read sees one writer's whole file, never a mix.
TEST(WriteFileAtomically, ConcurrentWritersLeaveOneCompleteFile) {
  const std::string dir = fresh_dir("concurrent");
  const std::string path = dir + "/out.txt";
  const auto content = [](int writer) {
    return std::string(200000, static_cast<char>('a' + writer));
  };
  for (int round = 0; round < 20; ++round) {
    std::vector<std::thread> writers;
    for (int w = 0; w < 4; ++w) {
      writers.emplace_back([&, w] {
        const std::string text = content(w);
        write_file_atomically(path, [&](std::ostream& out) { out << text; });
      });
    }
    for (std::thread& t : writers) t.join();
    const std::string got = read_bytes(path);
    ASSERT_EQ(got.size(), 200000u);
    EXPECT_EQ(got, content(got[0] - 'a'));
    EXPECT_EQ(listing(dir), std::set<std::string>{"out.txt"});
  }
}

}  // namespace
}  // namespace se3ba
