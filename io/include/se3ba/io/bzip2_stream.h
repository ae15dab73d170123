// Byte streams of se3ba::io's file readers and writers: the ByteSource interface, a plain-file
// source, and the bzip2 pair (libbz2): Bz2Source decompresses while reading, Bz2OutBuf compresses
// while writing. bzlib.h stays private; errors are FileFormatError / FileIoError (errors.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace se3ba {

// Raw bytes of a (decompressed) file, read in chunks.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Reads up to n bytes into dst; returns 0 only at the end of the data.
  virtual std::size_t read(char* dst, std::size_t n) = 0;
  // Bytes of the file on disk consumed so far (compressed bytes for bzip2), for progress reports.
  virtual std::uint64_t consumed() const = 0;
};

// The bytes of an open file as they are: first `prefix` (bytes the caller already read from
// `file`, e.g. to sniff a magic number), then the rest of `file`. Does not own `file`; `path`
// names it in messages. A read error throws FileIoError "<path>: read error: <reason>".
class PlainSource : public ByteSource {
 public:
  PlainSource(std::FILE* file, std::string path, std::string prefix = {});

  std::size_t read(char* dst, std::size_t n) override;
  std::uint64_t consumed() const override;  // prefix + bytes read from `file`

 private:
  std::FILE* file_;
  std::string path_;
  std::string prefix_;
  std::size_t prefix_pos_ = 0;
  std::uint64_t consumed_ = 0;
};

// The decompressed bytes of a bzip2 file (libbz2's BZ2_bzRead), `prefix` being its first bytes
// already read by the caller (e.g. the "BZh" magic). Concatenated streams (as pbzip2 writes them)
// are read in sequence. Does not own `file`. Corrupt or truncated data throws FileFormatError
// "<path>: corrupt bz2 stream: ..."; a read error libbz2 reports as such (BZ_IO_ERROR) and lack
// of memory throw FileIoError.
class Bz2Source : public ByteSource {
 public:
  Bz2Source(std::FILE* file, std::string path, std::string prefix = {});
  ~Bz2Source() override;
  Bz2Source(const Bz2Source&) = delete;
  Bz2Source& operator=(const Bz2Source&) = delete;

  std::size_t read(char* dst, std::size_t n) override;
  std::uint64_t consumed() const override;  // position in `file` (ftell), 0 if unknown

 private:
  void open(char* unused, int num_unused);
  void close();
  void next_stream();

  std::FILE* file_;
  std::string path_;
  void* handle_ = nullptr;  // libbz2's BZFILE (a typedef of void)
  bool done_ = false;
};

// A std::streambuf that bzip2-compresses (BZ2_bzCompress, block size 900k) what is written to it
// and writes the compressed bytes to `sink`, which must outlive it. Call finish() to end the
// bzip2 stream; without it the output is an incomplete stream. A failing sink or compressor
// throws FileIoError naming `path`; an std::ostream over this buffer rethrows it when its
// exceptions() include badbit.
class Bz2OutBuf : public std::streambuf {
 public:
  Bz2OutBuf(std::ostream* sink, std::string path);
  ~Bz2OutBuf() override;
  Bz2OutBuf(const Bz2OutBuf&) = delete;
  Bz2OutBuf& operator=(const Bz2OutBuf&) = delete;

  // Compresses what is buffered and writes the end of the bzip2 stream.
  void finish();

 protected:
  int_type overflow(int_type ch) override;

 private:
  struct Stream;  // libbz2's bz_stream
  void compress(int action);

  std::ostream* sink_;
  std::string path_;
  std::unique_ptr<Stream> stream_;
  std::vector<char> in_;
  std::vector<char> out_;
};

}  // namespace se3ba
