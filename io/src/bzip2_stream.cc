// Plain and bzip2 byte sources, and the bzip2-compressing streambuf (libbz2's high-level
// BZ2_bzRead interface for reading, BZ2_bzCompress for writing; see the libbz2 manual, ch. 3).
#include "se3ba/io/bzip2_stream.h"

#include <bzlib.h>

#include <algorithm>
#include <climits>
#include <cstring>

#include "se3ba/io/errors.h"

namespace se3ba {
namespace {

constexpr std::size_t kBz2Buffer = std::size_t{1} << 18;  // bytes per BZ2_bzCompress call

}  // namespace

PlainSource::PlainSource(std::FILE* file, std::string path, std::string prefix)
    : file_(file), path_(std::move(path)), prefix_(std::move(prefix)) {}

std::size_t PlainSource::read(char* dst, std::size_t n) {
  if (prefix_pos_ < prefix_.size()) {
    const std::size_t k = std::min(n, prefix_.size() - prefix_pos_);
    std::memcpy(dst, prefix_.data() + prefix_pos_, k);
    prefix_pos_ += k;
    consumed_ += k;
    return k;
  }
  const std::size_t k = std::fread(dst, 1, n, file_);
  if (k == 0 && std::ferror(file_)) throw FileIoError(path_ + ": read error: " + errno_text());
  consumed_ += k;
  return k;
}

std::uint64_t PlainSource::consumed() const { return consumed_; }

namespace {

[[noreturn]] void fail_read(const std::string& path, int error) {
  switch (error) {
    case BZ_IO_ERROR:
      throw FileIoError(path + ": read error: " + errno_text());
    case BZ_MEM_ERROR:
      throw FileIoError(path + ": out of memory while decompressing bzip2 data");
    case BZ_UNEXPECTED_EOF:
      throw FileFormatError(path +
                            ": corrupt bz2 stream: the compressed data ends early "
                            "(truncated file?)");
    case BZ_DATA_ERROR_MAGIC:
      throw FileFormatError(path + ": corrupt bz2 stream: bad stream header (expected 'BZh')");
    case BZ_DATA_ERROR:
      throw FileFormatError(path + ": corrupt bz2 stream: data integrity (CRC) error");
    default:
      throw FileFormatError(path + ": corrupt bz2 stream: libbz2 error " + std::to_string(error));
  }
}

}  // namespace

Bz2Source::Bz2Source(std::FILE* file, std::string path, std::string prefix)
    : file_(file), path_(std::move(path)) {
  open(prefix.data(), static_cast<int>(prefix.size()));
}

Bz2Source::~Bz2Source() { close(); }

std::size_t Bz2Source::read(char* dst, std::size_t n) {
  const int want = static_cast<int>(std::min<std::size_t>(n, INT_MAX));
  while (!done_) {
    int error = BZ_OK;
    const int got = BZ2_bzRead(&error, handle_, dst, want);
    if (error == BZ_OK) {
      if (got > 0) return static_cast<std::size_t>(got);
      continue;
    }
    if (error == BZ_STREAM_END) {
      next_stream();
      if (got > 0) return static_cast<std::size_t>(got);
      continue;
    }
    fail_read(path_, error);
  }
  return 0;
}

std::uint64_t Bz2Source::consumed() const {
  const long pos = std::ftell(file_);
  return pos < 0 ? 0 : static_cast<std::uint64_t>(pos);
}

void Bz2Source::open(char* unused, int num_unused) {
  int error = BZ_OK;
  handle_ = BZ2_bzReadOpen(&error, file_, /*verbosity=*/0, /*small=*/0, unused, num_unused);
  if (error != BZ_OK) {
    handle_ = nullptr;
    fail_read(path_, error);
  }
}

void Bz2Source::close() {
  if (handle_ == nullptr) return;
  int error = BZ_OK;
  BZ2_bzReadClose(&error, handle_);
  handle_ = nullptr;
}

// After the end of one stream: continue with the next one, if any bytes follow.
void Bz2Source::next_stream() {
  int error = BZ_OK;
  void* unused = nullptr;
  int num_unused = 0;
  BZ2_bzReadGetUnused(&error, handle_, &unused, &num_unused);
  if (error != BZ_OK) fail_read(path_, error);
  std::vector<char> rest(static_cast<char*>(unused), static_cast<char*>(unused) + num_unused);
  close();
  if (rest.empty()) {
    const int c = std::fgetc(file_);
    if (c == EOF) {
      if (std::ferror(file_)) throw FileIoError(path_ + ": read error: " + errno_text());
      done_ = true;
      return;
    }
    rest.push_back(static_cast<char>(c));
  }
  open(rest.data(), static_cast<int>(rest.size()));
}

struct Bz2OutBuf::Stream {
  bz_stream s;
};

Bz2OutBuf::Bz2OutBuf(std::ostream* sink, std::string path)
    : sink_(sink),
      path_(std::move(path)),
      stream_(std::make_unique<Stream>()),
      in_(kBz2Buffer),
      out_(kBz2Buffer) {
  std::memset(&stream_->s, 0, sizeof(stream_->s));
  const int rc = BZ2_bzCompressInit(&stream_->s, /*blockSize100k=*/9, /*verbosity=*/0,
                                    /*workFactor=*/0);
  if (rc != BZ_OK) {
    throw FileIoError(path_ + ": cannot initialize bzip2 compression (libbz2 error " +
                      std::to_string(rc) + ")");
  }
  setp(in_.data(), in_.data() + in_.size());
}

Bz2OutBuf::~Bz2OutBuf() { BZ2_bzCompressEnd(&stream_->s); }

void Bz2OutBuf::finish() { compress(BZ_FINISH); }

Bz2OutBuf::int_type Bz2OutBuf::overflow(int_type ch) {
  compress(BZ_RUN);
  if (!traits_type::eq_int_type(ch, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(ch);
    pbump(1);
  }
  return traits_type::not_eof(ch);
}

void Bz2OutBuf::compress(int action) {
  bz_stream& stream = stream_->s;
  stream.next_in = pbase();
  stream.avail_in = static_cast<unsigned int>(pptr() - pbase());
  for (;;) {
    stream.next_out = out_.data();
    stream.avail_out = static_cast<unsigned int>(out_.size());
    const int rc = BZ2_bzCompress(&stream, action);
    if (rc < 0) {
      throw FileIoError(path_ + ": bzip2 compression failed (libbz2 error " + std::to_string(rc) +
                        ")");
    }
    const std::size_t produced = out_.size() - stream.avail_out;
    sink_->write(out_.data(), static_cast<std::streamsize>(produced));
    if (!*sink_) throw FileIoError(path_ + ": write failed: " + errno_text());
    if (action == BZ_RUN && stream.avail_in == 0) break;
    if (action == BZ_FINISH && rc == BZ_STREAM_END) break;
  }
  setp(in_.data(), in_.data() + in_.size());
}

}  // namespace se3ba
