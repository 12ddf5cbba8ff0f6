// PSD row codec: PackBits and the per-row encoding of channel samples for PSD/PSB files.
//
// A channel row in a PSD is the row's samples as big-endian bytes, stored raw or packed with
// PackBits (one run per row). Workers use these functions to encode slab rows the way the
// writer would, so the master can concatenate them. Pure functions; thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "slabfarm/psd_document.h"

namespace slabfarm {

// Appends the PackBits encoding of in[0..n) to out; returns the bytes appended.
size_t packBits(const uint8_t* in, size_t n, std::vector<uint8_t>& out);
// Decodes exactly outSize bytes from in[0..inSize); false if the input is short or overruns.
bool unpackBits(const uint8_t* in, size_t inSize, uint8_t* out, size_t outSize);
// The largest PackBits output for n input bytes.
constexpr size_t packBitsWorstCase(size_t n) { return n + (n + 127) / 128; }

int psdBytesPerSample(int depth);  // 8 -> 1, 16 -> 2, 32 -> 4

// The one rule turning a value into a stored sample, for every writer of samples (constant
// channels, layer encoding, the sample document): [0, 1] to 8/16 bits rounds to nearest and
// clamps, NaN -> 0; 32-bit keeps the value except NaN -> 0 (a NaN breaks Photoshop's compositing).
uint8_t quantize8(float value);
uint16_t quantize16(float value);
float quantize32(float value);

// The compression every row of a channel with rowSamples samples gets: RLE unless a packed
// row could overflow the PSD's 16-bit row count (PSD only, and with oiio24Safe in PSB too:
// OpenImageIO 2.4 corrupts rows over 65535 unpacked bytes, OIIO #3806, and fails on packed
// rows over 65535 bytes, measured by tests/conformance/test_limits.py). A function
// of the width alone, so every slab of a channel agrees without looking at the others.
PsdCompression psdRowCompression(int64_t rowSamples, int depth, bool psb, bool oiio24Safe);

// Appends one encoded row of count samples (uint8_t, uint16_t or float by depth, native byte
// order) to rows: its bytes and its length.
void encodePsdRow(const void* samples, size_t count, int depth, PsdCompression compression,
                  EncodedRows& rows);

// The inverse of encodePsdRow: one stored row (`length` bytes at `bytes`, raw or PackBits) as
// count native samples (uint8_t, uint16_t or float by depth) in `samples`. False when the bytes
// do not decode to exactly that many samples. ChannelRowReader reads encoded rows through it.
bool decodePsdRow(const uint8_t* bytes, size_t length, size_t count, int depth,
                  PsdCompression compression, void* samples);

// Mattes straight colour over white in place, the way the composite is stored:
// c' = c * a + (1 - a) * max (max = 255, 65535 or 1.0). alpha is a row of the same depth.
void matteRowOverWhite(void* colour, const void* alpha, size_t count, int depth);

}  // namespace slabfarm
