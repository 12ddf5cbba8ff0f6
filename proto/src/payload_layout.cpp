// Payload layout of each body (see payload_layout.h).
#include "slabfarm/proto/payload_layout.h"

#include <limits>

namespace slabfarm::proto {
namespace {

using Kind = v1::PayloadFrame::Kind;

void addChannels(const v1::EncodedLayer& layer, const std::string& prefix,
                 std::vector<ExpectedFrame>& out) {
  for (int c = 0; c < layer.channels_size(); ++c) {
    uint64_t bytes = 0;
    // row_lengths are uint32 and the header is capped (64 KiB by default), so this sum
    // stays far from overflow; saturate anyway so no limit setting can make it wrap.
    for (uint32_t length : layer.channels(c).row_lengths()) {
      bytes = bytes > std::numeric_limits<uint64_t>::max() - length
                  ? std::numeric_limits<uint64_t>::max()
                  : bytes + length;
    }
    out.push_back({v1::PayloadFrame::LAYER_ROWS, bytes, prefix + " channel " + std::to_string(c)});
  }
}

}  // namespace

std::vector<ExpectedFrame> expectedPayload(const v1::Envelope& envelope) {
  std::vector<ExpectedFrame> frames;
  switch (envelope.body_case()) {
    case v1::Envelope::kResult: {
      const v1::SlabResultHeader& result = envelope.result();
      for (int i = 0; i < result.layers_size(); ++i) {
        addChannels(result.layers(i), "layer " + std::to_string(i), frames);
      }
      if (result.has_composite()) addChannels(result.composite(), "composite", frames);
      for (int i = 0; i < result.files_size(); ++i) {
        frames.push_back({v1::PayloadFrame::SHADER_FILE, result.files(i).size(),
                          "file " + std::to_string(i)});
      }
      break;
    }
    case v1::Envelope::kBundleChunk:
      frames.push_back({v1::PayloadFrame::BUNDLE_BYTES, std::nullopt, "bundle bytes"});
      break;
    case v1::Envelope::kBundleOffer:
      frames.push_back({v1::PayloadFrame::MANIFEST, std::nullopt, "manifest"});
      break;
    case v1::Envelope::kBlobChunk:
      frames.push_back({v1::PayloadFrame::BLOB_BYTES, std::nullopt, "blob bytes"});
      break;
    default:
      break;
  }
  return frames;
}

WireStatus checkPayloadLayout(const v1::Envelope& envelope) {
  const std::vector<ExpectedFrame> expected = expectedPayload(envelope);
  const auto described = static_cast<size_t>(envelope.payload_size());
  if (described != expected.size()) {
    return WireError{bodyName(envelope) + " carries " + std::to_string(expected.size()) +
                     " payload frames, the envelope describes " + std::to_string(described)};
  }
  for (size_t i = 0; i < expected.size(); ++i) {
    const v1::PayloadFrame& frame = envelope.payload(static_cast<int>(i));
    const std::string where =
        "payload frame " + std::to_string(i) + " (" + expected[i].role + ")";
    if (frame.kind() != expected[i].kind) {
      return WireError{where + ": kind " + kindName(frame.kind()) + ", expected " +
                       kindName(expected[i].kind)};
    }
    if (expected[i].size && frame.size() != *expected[i].size) {
      return WireError{where + ": " + std::to_string(frame.size()) + " bytes, expected " +
                       std::to_string(*expected[i].size) +
                       (frame.kind() == v1::PayloadFrame::LAYER_ROWS ? " (its row_lengths' sum)"
                                                                     : " (the file's size)")};
    }
  }
  if (envelope.body_case() == v1::Envelope::kBundleChunk) {
    const v1::BundleChunk& chunk = envelope.bundle_chunk();
    const uint64_t size = envelope.payload(0).size();
    if (chunk.offset() > chunk.total_size() || size > chunk.total_size() - chunk.offset()) {
      return WireError{"bundle chunk: offset " + std::to_string(chunk.offset()) + " + " +
                       std::to_string(size) + " bytes is past the bundle's total_size " +
                       std::to_string(chunk.total_size())};
    }
  }
  if (envelope.body_case() == v1::Envelope::kBlobChunk) {
    const v1::BlobChunk& chunk = envelope.blob_chunk();
    const uint64_t size = envelope.payload(0).size();
    if (chunk.offset() > chunk.total_size() || size > chunk.total_size() - chunk.offset()) {
      return WireError{"blob chunk: offset " + std::to_string(chunk.offset()) + " + " +
                       std::to_string(size) + " bytes is past the blob's total_size " +
                       std::to_string(chunk.total_size())};
    }
  }
  return wireOk();
}

std::string bodyName(const v1::Envelope& envelope) {
  if (envelope.body_case() == v1::Envelope::BODY_NOT_SET) return "no body";
  const auto* field = v1::Envelope::descriptor()->FindFieldByNumber(envelope.body_case());
  return field ? field->name() : "body " + std::to_string(envelope.body_case());
}

std::string kindName(int kind) {
  if (!v1::PayloadFrame::Kind_IsValid(kind)) return std::to_string(kind);
  return v1::PayloadFrame::Kind_Name(static_cast<Kind>(kind));
}

}  // namespace slabfarm::proto
