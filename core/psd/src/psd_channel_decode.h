// Private to the PSD reader: checking and decoding the pixel payload of one channel.
//
// A payload is the bytes after a channel's 2-byte compression word (or, for the composite,
// one channel's share of the merged image). check* functions validate sizes without
// decoding (used while walking, so inspect catches a broken file); decode* functions produce
// a native-order PsdPlane. Allocations are bounded by the payload size times the codec's
// largest expansion, checked first. A ZIP stream must end (Adler-32 included) after at least
// the plane's bytes; extra output is dropped. Errors go to the cursor's shared PsdParseState.
#pragma once

#include <cstdint>
#include <vector>

#include "psd_byte_cursor.h"
#include "slabfarm/psd_reader.h"

namespace slabfarm {

constexpr uint16_t kPsdRaw = 0, kPsdRle = 1, kPsdZip = 2, kPsdZipPrediction = 3;

// Bytes of one big-endian row of `width` samples (depth 1: packed bits).
uint64_t psdRowBytes(uint64_t width, int depth);

// Validates a layer channel payload (a window over exactly it) for a width x height plane.
bool checkPsdChannelPayload(PsdByteCursor payload, uint16_t compression, uint64_t width,
                            uint64_t height, int depth, bool psb);

// Whether `planes` decoded planes of width x height at `depth` fit in memory before they are
// allocated: the checks above bound a plane by the file's bytes, but ZIP data may still claim
// about 1000 times its size; at most half of this machine's memory (docs/limits.md). Fails the
// cursor with the sizes when not.
bool checkPsdPlaneMemory(PsdByteCursor& cursor, uint64_t width, uint64_t height, int depth, uint64_t planes);

// Reads `rows` RLE byte counts (2 bytes each, 4 in PSB); checks each row can unpack to
// rowBytes (PackBits expands at most 128 times) and returns their sum via total.
bool readPsdRleCounts(PsdByteCursor& cursor, uint64_t rows, uint64_t rowBytes, bool psb,
                      std::vector<uint64_t>* counts, uint64_t* total);

// Unpacks rows with the given counts from cursor into out (rows x rowBytes bytes).
bool unpackPsdRleRows(PsdByteCursor& cursor, const uint64_t* counts, uint64_t rows,
                      uint64_t rowBytes, uint8_t* out);

// Decodes a layer channel payload into plane (whose rect and channelId the caller set).
// Also used for the composite, which is laid out as one plane of channels x height rows.
bool decodePsdChannelPayload(PsdByteCursor payload, uint16_t compression, int depth, bool psb,
                             PsdPlane& plane);

// Sizes plane's storage for its rect at `depth` and returns where its rows of big-endian
// file bytes go (in place, or in scratch for depth 1); finishPsdPlane then converts them to
// native samples. REQUIRES: the plane size was validated (check*) before.
uint8_t* preparePsdPlane(PsdPlane& plane, int depth, std::vector<uint8_t>& scratch);
void finishPsdPlane(PsdPlane& plane, int depth, const std::vector<uint8_t>& scratch);

}  // namespace slabfarm
