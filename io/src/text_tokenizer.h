// Internal to se3ba::io: whitespace-separated tokens with line numbers, read from a ByteSource in
// chunks (the lexer of the BAL reader). Not installed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "se3ba/io/bzip2_stream.h"

namespace se3ba {
namespace text_detail {

constexpr std::size_t kReadChunk = std::size_t{1} << 18;  // bytes decoded per refill
constexpr std::size_t kMaxTokenLength = 256;              // longer tokens are malformed

// A token as printed in an error message: control bytes escaped as \xNN, cut after 40 bytes.
std::string printable(const char* begin, const char* end);

// ' ', '\n', '\t', '\r', '\v', '\f' (the "C" locale's isspace).
inline bool is_space(char c) {
  return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Whitespace-separated tokens from a ByteSource, with line numbers, refilled in chunks of
// kReadChunk bytes. A token longer than kMaxTokenLength throws FileFormatError "<path>:<line>:
// token longer than ...". `path` and `progress` must outlive the tokenizer; `progress`, when set,
// gets the fraction source->consumed() / file_size after each refill (when file_size > 0),
// strictly increasing, and 1.0 from report_done().
class Tokenizer {
 public:
  Tokenizer(ByteSource* source, const std::string& path, std::uint64_t file_size,
            const std::function<void(double)>& progress);

  // The next token as [*begin, *end), valid until the next call; false at the end of the data.
  bool next(const char** begin, const char** end) { return skip_space() && scan_token(begin, end); }

  // Skips whitespace; true if no token follows.
  bool at_end() { return !skip_space(); }

  long line() const { return line_; }  // line of the last token (or of the end of the data)
  long last_token_line() const { return last_token_line_; }  // 0 before the first token
  const std::string& path() const { return path_; }

  void report_done() const;

 private:
  // Inline: called once per token. Skips whitespace, counting lines; false if no token follows.
  bool skip_space() {
    for (;;) {
      while (pos_ < end_) {
        const char c = buffer_[pos_];
        if (c == '\n') {
          ++line_;
        } else if (!is_space(c)) {
          return true;
        }
        ++pos_;
      }
      if (!fill()) return false;
    }
  }

  bool scan_token(const char** begin, const char** end) {
    std::size_t i = pos_;
    for (;;) {
      while (i < end_ && !is_space(buffer_[i])) ++i;
      if (i < end_ || eof_) break;
      if (i - pos_ > kMaxTokenLength) break;
      const std::size_t scanned = i - pos_;
      if (!fill()) {
        i = end_;
        break;
      }
      i = pos_ + scanned;
    }
    if (i - pos_ > kMaxTokenLength) fail_too_long(i);
    *begin = buffer_.data() + pos_;
    *end = buffer_.data() + i;
    pos_ = i;
    last_token_line_ = line_;
    return true;
  }

  // Moves the unread bytes [pos_, end_) to the front and reads more; false if none came.
  bool fill();
  [[noreturn]] void fail_too_long(std::size_t token_end) const;

  ByteSource* source_;
  const std::string& path_;
  std::uint64_t file_size_;
  const std::function<void(double)>& progress_;
  std::vector<char> buffer_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
  long line_ = 1;
  long last_token_line_ = 0;
  double last_fraction_ = 0.0;
};

}  // namespace text_detail
}  // namespace se3ba
