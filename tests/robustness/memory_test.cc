// Memory: a header claiming 10⁹ observations (32 GB of them) fails fast without
// allocating for them: read_bal in a forked child under an address-space limit (RLIMIT_AS; not
// under AddressSanitizer, which reserves terabytes) and with its peak RSS (getrusage) compared
// to a child that does nothing; the same through a pipe (no file size to check against) and
// through the ba_solve executable. A solve under address-space limits too small for it ends
// with exit 6 and a message, never an abort, and writes nothing.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>

#include "common/scenes.h"
#include "robustness_util.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/io/bal_io.h"

namespace se3ba {
namespace {

namespace fs = robustness::fs;
using robustness::ChildOptions;
using robustness::ChildResult;

// What an honest reader may use for these files: its buffers and a bounded reservation.
constexpr long kMaxExtraRssKb = 64 * 1024;
constexpr long long kAddressSpaceLimit = 512LL << 20;  // on top of the current size

// 4 cameras, 3 points, then a header-claimed 10⁹ observations of which only 5 exist.
std::string absurd_text(const std::string& header) {
  std::string text = header + "\n";
  for (int i = 0; i < 5; ++i)
    text += std::to_string(i % 4) + " " + std::to_string(i % 3) + " 1.5 -2.5\n";
  return text;
}

// Outcome codes of the reading child.
constexpr int kChildFormatError = 0, kChildOtherError = 1, kChildAccepted = 2, kChildBadAlloc = 3;

int read_in_child(const std::string& path) {
  try {
    read_bal(path);
    return kChildAccepted;
  } catch (const FileFormatError& e) {
    std::printf("%s\n", e.what());
    return kChildFormatError;
  } catch (const std::bad_alloc&) {
    std::printf("std::bad_alloc\n");
    return kChildBadAlloc;
  } catch (const std::exception& e) {
    std::printf("%s\n", e.what());
    return kChildOtherError;
  }
}

class AbsurdHeaderTest : public robustness::ScratchDirTest {
 protected:
  ChildOptions limited() const {
    ChildOptions options;
    if (!robustness::kAddressSanitizer) options.address_space_limit = kAddressSpaceLimit;
    options.timeout_s = 60;
    return options;
  }
  // Peak RSS of a child that only forks and exits: what every child starts with.
  long baseline_rss_kb() const {
    return robustness::run_child([] { return 0; }).max_rss_kb;
  }
  void expect_bounded_failure(const std::string& input) {
    const long baseline = baseline_rss_kb();
    const ChildResult r = robustness::run_child([&] { return read_in_child(input); }, limited());
    EXPECT_EQ(r.exit_code, kChildFormatError) << robustness::describe(r);
    EXPECT_THAT(r.output, ::testing::HasSubstr("1000000000"));
    EXPECT_LT(r.max_rss_kb - baseline, kMaxExtraRssKb)
        << "peak RSS " << r.max_rss_kb << " kB vs " << baseline << " kB for an idle child";
    std::printf("%s: peak RSS %ld kB (idle child %ld kB)%s\n", fs::path(input).filename().c_str(),
                r.max_rss_kb, baseline,
                robustness::kAddressSanitizer ? "" : ", under RLIMIT_AS +512 MB");
  }
};

TEST_F(AbsurdHeaderTest, PlainFileClaimingABillionObservationsFailsWithoutAllocating) {
  robustness::write_bytes(path("absurd.txt"), absurd_text("4 3 1000000000"));
  expect_bounded_failure(path("absurd.txt"));
}

TEST_F(AbsurdHeaderTest, Bz2FileClaimingABillionOfEverythingFailsWithoutAllocating) {
  const std::string text = absurd_text("1000000000 1000000000 1000000000");
  write_file_atomically(
      path("absurd.txt.bz2"), [&](std::ostream& out) { out << text; }, Compression::kBzip2);
  expect_bounded_failure(path("absurd.txt.bz2"));
}

// A pipe has no size to check the header against: the reader must still only reserve a bounded
// amount, and fail at the end of the data.
TEST_F(AbsurdHeaderTest, PipeClaimingABillionObservationsFailsWithoutAllocating) {
  const std::string fifo = path("absurd.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // The writer waits (at most 30 s) for the reading child to open the pipe, so a child that
  // dies early cannot hang the test.
  std::signal(SIGPIPE, SIG_IGN);
  std::thread writer([&] {
    int fd = -1;
    for (int i = 0; i < 3000 && fd < 0; ++i) {
      fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (fd < 0) return;
    ::fcntl(fd, F_SETFL, 0);
    std::string text = absurd_text("4 3 1000000000");
    for (int i = 0; i < 20000; ++i) text += "1 2 3.25 -4.5\n";  // 280 kB of real observations
    for (std::size_t done = 0; done < text.size();) {
      const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    ::close(fd);
  });
  const long baseline = baseline_rss_kb();
  const ChildResult r = robustness::run_child([&] { return read_in_child(fifo); }, limited());
  writer.join();
  EXPECT_EQ(r.exit_code, kChildFormatError) << robustness::describe(r);
  EXPECT_THAT(r.output, ::testing::HasSubstr("unexpected end of file"));
  EXPECT_LT(r.max_rss_kb - baseline, kMaxExtraRssKb) << robustness::describe(r);
}

#ifdef SE3BA_BA_SOLVE
TEST_F(AbsurdHeaderTest, BaSolveRejectsTheHeaderWithBoundedPeakRss) {
  robustness::write_bytes(path("absurd.txt"), absurd_text("4 3 1000000000"));
  const ChildResult idle = robustness::run_program({SE3BA_BA_SOLVE, "--help"});
  const ChildResult r = robustness::run_program({SE3BA_BA_SOLVE, "--input=" + path("absurd.txt"),
                                                 "--output=" + path("out.txt"), "--progress=false"},
                                                limited());
  EXPECT_EQ(r.exit_code, 2) << robustness::describe(r);
  EXPECT_THAT(r.output, ::testing::HasSubstr(path("absurd.txt")));
  EXPECT_THAT(r.output, ::testing::HasSubstr("1000000000 observations"));
  EXPECT_FALSE(fs::exists(path("out.txt")));
  EXPECT_LT(r.max_rss_kb - idle.max_rss_kb, kMaxExtraRssKb)
      << "ba_solve peak RSS " << r.max_rss_kb << " kB, ba_solve --help " << idle.max_rss_kb
      << " kB";
  std::printf("ba_solve on the absurd header: peak RSS %ld kB (--help: %ld kB)\n", r.max_rss_kb,
              idle.max_rss_kb);
}

// Under limits from below what ba_solve needs to start to above what its solve needs, every run
// either succeeds with complete outputs or exits 6 (out of memory) with a message saying so and
// no output file; never an abort, a core dump or another status. The default linear solver and
// sparse_schur (SuiteSparse: its C allocations fail inside Ceres, which then stops on a CHECK;
// OpenMP exits when it cannot start a thread). The low limits fail while the file is read, the
// higher ones while the problem is built or solved.
TEST_F(AbsurdHeaderTest, SolveWithoutEnoughMemoryExitsSixAndWritesNothing) {
  if (robustness::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer reserves terabytes";
  write_bal(path("scene.txt"), testing::perturbed(testing::ring_scene(20, 3000, 4), 1.0, 0.1, 0.1));
  for (const std::string linear_solver : {"auto", "sparse_schur"}) {
    int out_of_memory = 0, solved = 0;
    for (long long mb = 32; mb <= 224; mb += 8) {
      SCOPED_TRACE(linear_solver + " under " + std::to_string(mb) + " MB");
      ChildOptions options;
      options.terminal = false;
      options.address_space_total = mb << 20;
      fs::remove_all(dir_ / "out");
      fs::create_directories(dir_ / "out");
      const ChildResult r = robustness::run_program(
          {SE3BA_BA_SOLVE, "--input=" + path("scene.txt"), "--progress=false",
           "--linear_solver=" + linear_solver, "--output=" + path("out/solved.txt"),
           "--report=" + path("out/report.json")},
          options);
      if (r.exit_code == 127 &&
          r.output.find("error while loading shared libraries") != std::string::npos) {
        continue;  // the dynamic loader itself did not fit: ba_solve never ran
      }
      ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 6) << robustness::describe(r);
      if (r.exit_code == 6) {
        ++out_of_memory;
        EXPECT_THAT(r.output, ::testing::HasSubstr("ba_solve: out of memory"));
        EXPECT_TRUE(robustness::list_dir(dir_ / "out").empty())
            << robustness::join(robustness::list_dir(dir_ / "out"));
      } else {
        ++solved;
        EXPECT_TRUE(robustness::complete_bal_file(path("out/solved.txt")));
      }
    }
    EXPECT_GT(out_of_memory, 0) << linear_solver << ": no limit was too small";

    EXPECT_GT(solved, 0) << linear_solver << ": no limit was large enough";
  }
}

// A header whose counts the file really holds (600,000 observations, 24 MB) but that does not fit
// the address space: the read fails with exit 6 and the message, nothing is written.
TEST_F(AbsurdHeaderTest, FileThatFitsItsHeaderButNotMemoryExitsSix) {
  if (robustness::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer reserves terabytes";
  constexpr int kPoints = 300000;
  std::string text = "2 " + std::to_string(kPoints) + " " + std::to_string(2 * kPoints) + "\n";
  text.reserve(std::size_t{26} << 20);
  for (int i = 0; i < kPoints; ++i) {
    for (int c = 0; c < 2; ++c)
      text += std::to_string(c) + " " + std::to_string(i) + " 1.25 -2.5\n";
  }
  text += "0\n0\n0\n0\n0\n-5\n500\n0\n0\n0\n0\n0\n1\n0\n-5\n500\n0\n0\n";
  for (int i = 0; i < kPoints; ++i) text += "0.5\n-0.25\n1\n";
  robustness::write_bytes(path("big.txt"), text);
  int while_reading = 0;
  for (long long mb = 40; mb <= 96; mb += 8) {
    SCOPED_TRACE("under " + std::to_string(mb) + " MB");
    ChildOptions options;
    options.terminal = false;
    options.address_space_total = mb << 20;
    const ChildResult r =
        robustness::run_program({SE3BA_BA_SOLVE, "--input=" + path("big.txt"), "--progress=false",
                                 "--output=" + path("solved.txt")},
                                options);
    if (r.exit_code == 127) continue;  // the dynamic loader itself did not fit
    ASSERT_EQ(r.exit_code, 6) << robustness::describe(r).substr(0, 3000);
    EXPECT_THAT(r.output, ::testing::HasSubstr("ba_solve: out of memory"));
    EXPECT_FALSE(fs::exists(path("solved.txt")));
    // ba_solve logs the scene's counts once it has read it.
    if (r.output.find(" cameras, ") == std::string::npos) ++while_reading;
  }
  EXPECT_GT(while_reading, 0) << "no limit stopped the read";
}
#endif

}  // namespace
}  // namespace se3ba
