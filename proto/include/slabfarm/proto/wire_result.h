// WireError and WireResult<T>: the outcome of a fallible wire call (decode, send, receive).
//
// proto/ never includes core (docs/architecture.md), so it cannot use slabfarm::Result; this is its own
// small equivalent with the same shape (ok(), value()), and error() in place of status().
// A WireError's message is one line naming what was wrong and where ("payload frame 2 (layer 0
// channel 1): 812 bytes, its row_lengths sum to 810"); callers prefix the peer and log it.
// Plain values: movable between threads, not shared. No exception leaves the codec.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace slabfarm::proto {

struct WireError {
  std::string message;
};

// Either a value or a WireError. REQUIRES: value() only when ok(), error() only when !ok().
template <class T>
class WireResult {
 public:
  WireResult(T value) : v_(std::move(value)) {}        // NOLINT: implicit by design
  WireResult(WireError error) : v_(std::move(error)) {}  // NOLINT: implicit by design
  bool ok() const { return std::holds_alternative<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const WireError& error() const { return std::get<WireError>(v_); }

 private:
  std::variant<T, WireError> v_;
};

// The result of a call with nothing to return (send, socket options).
struct WireDone {};
using WireStatus = WireResult<WireDone>;
inline WireStatus wireOk() { return WireDone{}; }

}  // namespace slabfarm::proto
