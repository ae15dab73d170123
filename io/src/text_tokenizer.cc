// Whitespace tokenizer over a ByteSource: refills and error messages (the per-token scan is
// inline in text_tokenizer.h).
#include "text_tokenizer.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "se3ba/io/errors.h"

namespace se3ba {
namespace text_detail {

std::string printable(const char* begin, const char* end) {
  std::string out;
  const std::size_t n = static_cast<std::size_t>(end - begin);
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 40); ++i) {
    const unsigned char c = static_cast<unsigned char>(begin[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
  }
  if (n > 40) out += "...";
  return out;
}

Tokenizer::Tokenizer(ByteSource* source, const std::string& path, std::uint64_t file_size,
                     const std::function<void(double)>& progress)
    : source_(source),
      path_(path),
      file_size_(file_size),
      progress_(progress),
      buffer_(kReadChunk + kMaxTokenLength + 1) {}

void Tokenizer::report_done() const {
  if (progress_) progress_(1.0);
}

bool Tokenizer::fill() {
  if (eof_) return false;
  const std::size_t keep = end_ - pos_;
  if (keep > 0 && pos_ > 0) std::memmove(buffer_.data(), buffer_.data() + pos_, keep);
  pos_ = 0;
  end_ = keep;
  const std::size_t got = source_->read(buffer_.data() + end_, buffer_.size() - end_);
  end_ += got;
  if (got == 0) eof_ = true;
  if (progress_ && file_size_ > 0) {
    const double fraction =
        std::min(1.0, static_cast<double>(source_->consumed()) / static_cast<double>(file_size_));
    if (fraction > last_fraction_) {
      last_fraction_ = fraction;
      progress_(fraction);
    }
  }
  return got > 0;
}

void Tokenizer::fail_too_long(std::size_t token_end) const {
  throw FileFormatError(path_ + ":" + std::to_string(line_) + ": token longer than " +
                        std::to_string(kMaxTokenLength) + " characters: '" +
                        printable(buffer_.data() + pos_, buffer_.data() + token_end) + "'");
}

}  // namespace text_detail
}  // namespace se3ba
