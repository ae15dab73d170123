// Tests of bzip2_stream.h: PlainSource, Bz2Source (concatenated streams, corrupt data) and
// Bz2OutBuf (bytes as the bzip2 tool writes them, round trip, failing sink).
#include "se3ba/io/bzip2_stream.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "common/files.h"
#include "se3ba/io/errors.h"

namespace se3ba {
namespace {

using ::testing::HasSubstr;
using testing::read_bytes;
using testing::write_bytes;

constexpr std::uint32_t kSeed = 20240611;

// `printf 'hello\n' | bzip2 -9`.
const std::string kHelloBz2(
    "\x42\x5a\x68\x39\x31\x41\x59\x26\x53\x59\xc1\xc0\x80\xe2\x00\x00\x01\x41\x00\x00\x10\x02"
    "\x44\xa0\x00\x30\xcd\x00\xc3\x46\x29\x97\x17\x72\x45\x38\x50\x90\xc1\xc0\x80\xe2",
    42);

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

FilePtr open_file(const std::string& path, const char* mode) {
  FilePtr f(std::fopen(path.c_str(), mode));
  EXPECT_TRUE(f != nullptr) << "cannot open " << path;
  return f;
}

// What Bz2OutBuf makes of `text`, written through an std::ostream in one piece.
std::string compress(const std::string& text) {
  std::ostringstream sink;
  Bz2OutBuf buffer(&sink, "memory.bz2");
  std::ostream out(&buffer);
  out.exceptions(std::ios::badbit);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  buffer.finish();
  return sink.str();
}

// Everything `source` yields, read in chunks of `chunk` bytes.
std::string read_all(ByteSource* source, std::size_t chunk = 4093) {
  std::string out;
  std::string buffer(chunk, '\0');
  for (;;) {
    const std::size_t got = source->read(&buffer[0], buffer.size());
    if (got == 0) return out;
    out.append(buffer, 0, got);
  }
}

// Text of `size` bytes: random numbers and separators, compressible like a BAL file.
std::string bal_like_text(std::size_t size) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> value(-1000.0, 1000.0);
  std::string text;
  while (text.size() < size) text += std::to_string(value(rng)) + (rng() % 4 == 0 ? "\n" : " ");
  text.resize(size);
  return text;
}

class Bzip2StreamTest : public testing::ScratchDirTest {
 protected:
  Bzip2StreamTest() : ScratchDirTest("se3ba_bzip2_stream_") {}

  // Decompresses the file `bytes` with Bz2Source.
  std::string decompress(const std::string& bytes, const std::string& name = "in.bz2") {
    const std::string file = path(name);
    write_bytes(file, bytes);
    FilePtr f = open_file(file, "rb");
    Bz2Source source(f.get(), file);
    return read_all(&source);
  }
};

TEST_F(Bzip2StreamTest, Bz2OutBufWritesWhatTheBzip2ToolWrites) {
  EXPECT_EQ(compress("hello\n"), kHelloBz2);
}

TEST_F(Bzip2StreamTest, Bz2SourceReadsWhatTheBzip2ToolWrites) {
  EXPECT_EQ(decompress(kHelloBz2), "hello\n");
}

TEST_F(Bzip2StreamTest, RoundTripOfSeveralMegabytes) {
  const std::string text = bal_like_text(std::size_t{3} << 20);  // > one 900k block, > buffers
  const std::string bytes = compress(text);
  ASSERT_EQ(bytes.substr(0, 4), "BZh9");
  EXPECT_LT(bytes.size(), text.size() / 2);

  const std::string file = path("big.bz2");
  write_bytes(file, bytes);
  FilePtr f = open_file(file, "rb");
  Bz2Source source(f.get(), file);
  std::string out;
  std::string buffer(65537, '\0');
  std::uint64_t last_consumed = 0;
  for (std::size_t got; (got = source.read(&buffer[0], buffer.size())) > 0;) {
    out.append(buffer, 0, got);
    ASSERT_GE(source.consumed(), last_consumed);
    last_consumed = source.consumed();
  }
  EXPECT_EQ(source.read(&buffer[0], buffer.size()), 0u);  // stays at the end
  EXPECT_EQ(last_consumed, bytes.size());
  ASSERT_EQ(out.size(), text.size());
  EXPECT_TRUE(out == text);
}

TEST_F(Bzip2StreamTest, RoundTripOfBytesWrittenOneByOne) {
  const std::string text = bal_like_text(300000) + std::string("\0\xff\x01", 3);
  std::ostringstream sink;
  Bz2OutBuf buffer(&sink, "memory.bz2");
  std::ostream out(&buffer);
  for (const char c : text) out.put(c);
  buffer.finish();
  EXPECT_TRUE(decompress(sink.str()) == text);
}

TEST_F(Bzip2StreamTest, EmptyInputMakesAnEmptyStream) {
  const std::string bytes = compress("");
  EXPECT_EQ(bytes.substr(0, 3), "BZh");
  EXPECT_EQ(decompress(bytes), "");
}

TEST_F(Bzip2StreamTest, Bz2SourceReadsConcatenatedStreamsInSequence) {
  const std::string a = bal_like_text(100000);
  const std::string b = "second stream\n";
  // pbzip2 and `cat a.bz2 b.bz2` write several streams; empty ones are allowed between.
  EXPECT_TRUE(decompress(compress(a) + compress("") + compress(b) + kHelloBz2) ==
              a + b + "hello\n");
}

TEST_F(Bzip2StreamTest, Bz2SourceStartsWithThePrefixTheCallerRead) {
  const std::string file = path("prefix.bz2");
  write_bytes(file, kHelloBz2 + kHelloBz2);
  FilePtr f = open_file(file, "rb");
  char magic[3];
  ASSERT_EQ(std::fread(magic, 1, 3, f.get()), 3u);
  Bz2Source source(f.get(), file, std::string(magic, 3));
  EXPECT_EQ(read_all(&source, 1), "hello\nhello\n");
  EXPECT_EQ(source.consumed(), 2 * kHelloBz2.size());
}

TEST_F(Bzip2StreamTest, CorruptDataThrowsFileFormatErrorNamingTheFile) {
  const std::string bytes = compress(bal_like_text(200000));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x55;
  std::string bad_crc = kHelloBz2;
  bad_crc[bad_crc.size() - 1] ^= 0x01;  // the stream's combined CRC
  const struct {
    const char* name;
    std::string bytes;
    const char* message;
  } kCases[] = {
      {"flipped.bz2", flipped, "corrupt bz2 stream"},
      {"bad_crc.bz2", bad_crc, "data integrity (CRC) error"},
      {"truncated.bz2", bytes.substr(0, bytes.size() * 2 / 3), "ends early (truncated file?)"},
      {"magic_only.bz2", "BZh", "ends early (truncated file?)"},
      {"not_bz2.bz2", "hello, world\n", "bad stream header (expected 'BZh')"},
      {"garbage_after.bz2", kHelloBz2 + "garbage", "bad stream header (expected 'BZh')"},
  };
  for (const auto& c : kCases) {
    SCOPED_TRACE(c.name);
    try {
      decompress(c.bytes, c.name);
      ADD_FAILURE() << "expected FileFormatError";
    } catch (const FileFormatError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path(c.name) + ": corrupt bz2 stream"));
      EXPECT_THAT(e.what(), HasSubstr(c.message));
    }
  }
}

TEST_F(Bzip2StreamTest, StreamWithoutFinishIsIncomplete) {
  std::ostringstream sink;
  {
    Bz2OutBuf buffer(&sink, "memory.bz2");
    std::ostream out(&buffer);
    out << bal_like_text(400000);
  }
  EXPECT_THROW(decompress(sink.str()), FileFormatError);
}

TEST_F(Bzip2StreamTest, FailingSinkThrowsFileIoErrorNamingThePath) {
  std::ofstream sink;  // never opened: every write fails
  Bz2OutBuf buffer(&sink, "out.txt.bz2");
  std::ostream out(&buffer);
  out.exceptions(std::ios::badbit);
  out << "a few bytes";
  try {
    buffer.finish();
    ADD_FAILURE() << "expected FileIoError";
  } catch (const FileIoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("out.txt.bz2: write failed"));
  }
  // Through the std::ostream (a full buffer is compressed on the way), with badbit rethrown.
  std::ofstream sink2;
  Bz2OutBuf buffer2(&sink2, "out2.txt.bz2");
  std::ostream out2(&buffer2);
  out2.exceptions(std::ios::badbit);
  EXPECT_THROW(out2 << bal_like_text(2 << 20), FileIoError);
}

TEST_F(Bzip2StreamTest, PlainSourceYieldsThePrefixThenTheFile) {
  const std::string file = path("plain.txt");
  write_bytes(file, "3 4 5\nrest of the file\n");
  FilePtr f = open_file(file, "rb");
  char head[3];
  ASSERT_EQ(std::fread(head, 1, 3, f.get()), 3u);
  PlainSource source(f.get(), file, std::string(head, 3));
  char two[2];
  ASSERT_EQ(source.read(two, 2), 2u);  // within the prefix
  EXPECT_EQ(std::string(two, 2), "3 ");
  EXPECT_EQ(source.consumed(), 2u);
  EXPECT_EQ(read_all(&source, 5), "4 5\nrest of the file\n");
  EXPECT_EQ(source.consumed(), read_bytes(file).size());
}

TEST_F(Bzip2StreamTest, PlainSourceReadErrorThrowsFileIoError) {
  const std::string file = path("write_only.txt");
  write_bytes(file, "data");
  FilePtr f = open_file(file, "ab");  // reading a stream opened for writing fails (EBADF)
  PlainSource source(f.get(), file);
  char buffer[16];
  try {
    source.read(buffer, sizeof(buffer));
    ADD_FAILURE() << "expected FileIoError";
  } catch (const FileIoError& e) {
    EXPECT_THAT(e.what(), HasSubstr(file + ": read error: "));
  }
}

}  // namespace
}  // namespace se3ba
