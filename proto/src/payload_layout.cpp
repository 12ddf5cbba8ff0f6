// Payload layout of each body (see payload_layout.h).
#include "slabfarm/proto/payload_layout.h"

#include <limits>

namespace slabfarm::proto {
namespace {

using Kind = v1::PayloadFrame::Kind;

// How many ways the channel says its row lengths (one is right).
int rowLengthForms(const v1::EncodedChannel& channel) {
  return int(channel.row_lengths_size() != 0) + int(channel.has_uniform_row_length()) +
         int(channel.has_packbits_row_bytes());
}

// A channel's frame size: uniform_row_length x rows, or the sum of its row_lengths; nullopt for
// PackBits rows, whose ends only a walk of the rows finds (decodeSlabResult's).
std::optional<uint64_t> channelBytes(const v1::EncodedChannel& channel, uint32_t rows) {
  if (channel.has_packbits_row_bytes()) return std::nullopt;
  if (channel.has_uniform_row_length()) return uint64_t(channel.uniform_row_length()) * rows;  // 32-bit each
  uint64_t bytes = 0;
  // row_lengths are uint32 and the header is capped (64 KiB by default), so this sum
  // stays far from overflow; saturate anyway so no limit setting can make it wrap.
  for (uint32_t length : channel.row_lengths()) {
    bytes = bytes > std::numeric_limits<uint64_t>::max() - length ? std::numeric_limits<uint64_t>::max()
                                                                  : bytes + length;
  }
  return bytes;
}

void addChannels(const v1::EncodedLayer& layer, uint32_t rows, const std::string& prefix,
                 std::vector<ExpectedFrame>& out) {
  for (int c = 0; c < layer.channels_size(); ++c) {
    const v1::EncodedChannel& channel = layer.channels(c);
    ExpectedFrame frame{v1::PayloadFrame::LAYER_ROWS, channelBytes(channel, rows), prefix + " channel " + std::to_string(c), "", ""};
    frame.sizeRule = channel.has_uniform_row_length() ? "uniform_row_length x rows" : "its row_lengths' sum";
    if (rowLengthForms(channel) > 1)
      frame.contradiction = "more than one of row_lengths, uniform_row_length, packbits_row_bytes";
    out.push_back(std::move(frame));
  }
}

}  // namespace

std::vector<ExpectedFrame> expectedPayload(const v1::Envelope& envelope) {
  std::vector<ExpectedFrame> frames;
  switch (envelope.body_case()) {
    case v1::Envelope::kResult: {
      const v1::SlabResultHeader& result = envelope.result();
      // Rows of a uniform channel: the header's; decodeSlabResult checks them against the assignment.
      const uint32_t rows = result.y1() > result.y0() ? result.y1() - result.y0() : 0;
      for (int i = 0; i < result.layers_size(); ++i) {
        addChannels(result.layers(i), rows, "layer " + std::to_string(i), frames);
      }
      if (result.has_composite()) addChannels(result.composite(), rows, "composite", frames);
      for (int i = 0; i < result.files_size(); ++i) {
        frames.push_back({v1::PayloadFrame::SHADER_FILE, result.files(i).size(), "file " + std::to_string(i),
                          "the file's size", ""});
      }
      break;
    }
    case v1::Envelope::kBundleChunk:
      frames.push_back({v1::PayloadFrame::BUNDLE_BYTES, std::nullopt, "bundle bytes", "", ""});
      break;
    case v1::Envelope::kBundleOffer:
      frames.push_back({v1::PayloadFrame::MANIFEST, std::nullopt, "manifest", "", ""});
      break;
    case v1::Envelope::kBlobChunk:
      frames.push_back({v1::PayloadFrame::BLOB_BYTES, std::nullopt, "blob bytes", "", ""});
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
    if (!expected[i].contradiction.empty()) return WireError{where + ": " + expected[i].contradiction};
    if (frame.kind() != expected[i].kind) {
      return WireError{where + ": kind " + kindName(frame.kind()) + ", expected " +
                       kindName(expected[i].kind)};
    }
    if (expected[i].size && frame.size() != *expected[i].size) {
      return WireError{where + ": " + std::to_string(frame.size()) + " bytes, expected " +
                       std::to_string(*expected[i].size) +
                       " (" + expected[i].sizeRule + ")"};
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
