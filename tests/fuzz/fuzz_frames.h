// Fuzz inputs that stand for a multipart ZeroMQ message: the frames back to back, each as
// [u32 little-endian length][bytes]. A length that runs past the end takes what remains, so
// every input splits into frames (libFuzzer's mutations need no valid framing to reach the
// decoders). The seed writer (fuzz_seeds.cpp) joins real messages the same way.
// Plain functions of their inputs; test-only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <zmq.hpp>

namespace slabfarm::fuzz {

inline std::vector<std::string_view> splitFrames(const uint8_t* data, size_t size) {
  std::vector<std::string_view> frames;
  size_t at = 0;
  while (at < size) {
    uint32_t length = 0;
    for (size_t i = 0; i < 4 && at < size; ++i, ++at) length |= uint32_t(data[at]) << (8 * i);
    const size_t take = length < size - at ? length : size - at;
    frames.emplace_back(reinterpret_cast<const char*>(data + at), take);
    at += take;
  }
  return frames;
}

inline std::vector<zmq::message_t> zmqFrames(const std::vector<std::string_view>& frames) {
  std::vector<zmq::message_t> out;
  out.reserve(frames.size());
  for (std::string_view f : frames) out.emplace_back(f.data(), f.size());
  return out;
}

inline std::string joinFrames(const std::vector<std::string>& frames) {
  std::string out;
  for (const std::string& f : frames) {
    for (int i = 0; i < 4; ++i) out.push_back(char((f.size() >> (8 * i)) & 0xff));
    out += f;
  }
  return out;
}

}  // namespace slabfarm::fuzz
