// PsdByteCursor: a bounds-checked big-endian reader over a window of a file held in memory.
//
// Private to the PSD reader. Errors are sticky and shared: every cursor made from one
// PsdParseState reports into it, the first failure wins and records the absolute file
// offset plus the parser's current context ("layer record 3"). After a failure every read
// returns zero and every window is empty, so a parser may check ok() at loop heads and
// before allocating instead of after every field. The state builds the one-line message
// "<source>: offset N: <context>: <what>". Not thread-safe; one parse = one thread.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>

#include "slabfarm/status.h"

namespace slabfarm {

class PsdParseState {
 public:
  explicit PsdParseState(std::string source) : source_(std::move(source)) {}

  bool ok() const { return !failed_; }
  void fail(uint64_t offset, const std::string& what) {
    if (failed_) return;
    failed_ = true;
    message_ = source_ + ": offset " + std::to_string(offset) + ": " +
               (context_.empty() ? "" : context_ + ": ") + what;
  }
  Status status() const { return failed_ ? Status::corrupt(message_) : Status(); }

  const std::string& context() const { return context_; }
  void setContext(std::string context) { context_ = std::move(context); }

 private:
  std::string source_;
  std::string context_;
  bool failed_ = false;
  std::string message_;
};

// Sets the parse context for a scope and restores the previous one on exit.
class PsdParseContext {
 public:
  PsdParseContext(PsdParseState& state, std::string context)
      : state_(state), saved_(state.context()) {
    state_.setContext(std::move(context));
  }
  ~PsdParseContext() { state_.setContext(std::move(saved_)); }
  PsdParseContext(const PsdParseContext&) = delete;
  PsdParseContext& operator=(const PsdParseContext&) = delete;

 private:
  PsdParseState& state_;
  std::string saved_;
};

class PsdByteCursor {
 public:
  // Window [begin, end) of file; REQUIRES: begin <= end <= file.size().
  PsdByteCursor(std::span<const uint8_t> file, uint64_t begin, uint64_t end, PsdParseState& state)
      : file_(file), pos_(begin), end_(end), state_(&state) {}

  bool ok() const { return state_->ok(); }
  uint64_t offset() const { return pos_; }
  uint64_t end() const { return end_; }
  uint64_t remaining() const { return ok() ? end_ - pos_ : 0; }
  PsdParseState& state() const { return *state_; }

  // Fails at the current offset (or at `offset`) with `what`; returns false for chaining.
  bool fail(const std::string& what) { return failAt(pos_, what); }
  bool failAt(uint64_t offset, const std::string& what) {
    state_->fail(offset, what);
    return false;
  }

  // True when n more bytes exist; otherwise fails with a truncation message naming `what`.
  bool need(uint64_t n, const char* what) {
    if (!ok()) return false;
    if (n <= end_ - pos_) return true;
    return fail(std::string(what) + ": needs " + std::to_string(n) + " bytes, " +
                std::to_string(end_ - pos_) + " left");
  }

  uint8_t u8(const char* what = "field") { return uint8_t(read(1, what)); }
  uint16_t u16(const char* what = "field") { return uint16_t(read(2, what)); }
  int16_t i16(const char* what = "field") { return int16_t(u16(what)); }
  uint32_t u32(const char* what = "field") { return uint32_t(read(4, what)); }
  int32_t i32(const char* what = "field") { return int32_t(u32(what)); }
  uint64_t u64(const char* what = "field") { return read(8, what); }
  // A length field: 8 bytes when wide (PSB sections), else 4.
  uint64_t length(bool wide, const char* what) { return wide ? u64(what) : u32(what); }

  // The next n bytes as a view (empty after a failure).
  std::span<const uint8_t> bytes(uint64_t n, const char* what) {
    if (!need(n, what)) return {};
    auto view = file_.subspan(size_t(pos_), size_t(n));
    pos_ += n;
    return view;
  }
  void skip(uint64_t n, const char* what) {
    if (need(n, what)) pos_ += n;
  }
  // Skips min(n, remaining): for padding that old writers sometimes leave out.
  void skipUpTo(uint64_t n) {
    if (ok()) pos_ += n < end_ - pos_ ? n : end_ - pos_;
  }
  // A cursor over the next n bytes; this one moves past them.
  PsdByteCursor window(uint64_t n, const char* what) {
    uint64_t begin = pos_;
    if (!need(n, what)) return PsdByteCursor(file_, pos_, pos_, *state_);
    pos_ += n;
    return PsdByteCursor(file_, begin, begin + n, *state_);
  }
  // Reads a length field and returns a window over that many following bytes.
  PsdByteCursor lengthWindow(bool wide, const char* what) {
    uint64_t n = length(wide, what);
    return window(n, what);
  }

 private:
  uint64_t read(int n, const char* what) {
    if (!need(uint64_t(n), what)) return 0;
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 8) | file_[size_t(pos_ + uint64_t(i))];
    pos_ += uint64_t(n);
    return v;
  }

  std::span<const uint8_t> file_;
  uint64_t pos_;
  uint64_t end_;
  PsdParseState* state_;
};

}  // namespace slabfarm
