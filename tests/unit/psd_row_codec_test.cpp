// PackBits and row encoding: round trips, worst cases, compression choice, matting.
#include "slabfarm/psd_row_codec.h"

#include <gtest/gtest.h>

#include <random>

namespace slabfarm {
namespace {

std::vector<uint8_t> roundTrip(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> packed;
  const size_t appended = packBits(in.data(), in.size(), packed);
  EXPECT_EQ(appended, packed.size());
  EXPECT_LE(packed.size(), packBitsWorstCase(in.size()));
  std::vector<uint8_t> out(in.size());
  EXPECT_TRUE(unpackBits(packed.data(), packed.size(), out.data(), out.size()));
  return out;
}

TEST(PackBits, RoundTripsPatterns) {
  std::mt19937 rng(7);
  for (size_t n : {0, 1, 2, 3, 127, 128, 129, 130, 255, 256, 1000, 65536}) {
    std::vector<uint8_t> noise(n), runs(n), mixed(n);
    for (size_t i = 0; i < n; ++i) {
      noise[i] = uint8_t(rng());
      runs[i] = uint8_t(i / 300);
      mixed[i] = (i / 5) % 2 ? uint8_t(rng() % 3) : uint8_t(9);
    }
    EXPECT_EQ(roundTrip(noise), noise) << n;
    EXPECT_EQ(roundTrip(runs), runs) << n;
    EXPECT_EQ(roundTrip(mixed), mixed) << n;
  }
}

TEST(PackBits, KnownEncoding) {
  // Apple's Technical Note TN1023 example.
  const std::vector<uint8_t> in = {0xAA, 0xAA, 0xAA, 0x80, 0x00, 0x2A, 0xAA, 0xAA, 0xAA, 0xAA,
                                   0x80, 0x00, 0x2A, 0x22, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA,
                                   0xAA, 0xAA, 0xAA, 0xAA};
  std::vector<uint8_t> packed;
  packBits(in.data(), in.size(), packed);
  const std::vector<uint8_t> want = {0xFE, 0xAA, 0x02, 0x80, 0x00, 0x2A, 0xFD, 0xAA, 0x03,
                                     0x80, 0x00, 0x2A, 0x22, 0xF7, 0xAA};
  EXPECT_EQ(packed, want);
  EXPECT_EQ(roundTrip(in), in);
}

// The packet rules written out byte by byte: the fast encoder must make the same packets.
std::vector<uint8_t> referencePackBits(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out;
  const size_t n = in.size();
  size_t i = 0;
  while (i < n) {
    size_t run = 1;
    while (i + run < n && run < 128 && in[i + run] == in[i]) ++run;
    if (run >= 2) {
      out.push_back(uint8_t(257 - run));
      out.push_back(in[i]);
      i += run;
      continue;
    }
    size_t lit = 1;
    while (i + lit < n && lit < 128) {
      const size_t j = i + lit;
      if (j + 2 < n && in[j] == in[j + 1] && in[j] == in[j + 2]) break;
      ++lit;
    }
    out.push_back(uint8_t(lit - 1));
    out.insert(out.end(), in.begin() + long(i), in.begin() + long(i + lit));
    i += lit;
  }
  return out;
}

TEST(PackBits, SameOutputAsTheBytewiseRules) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3000; ++trial) {
    const size_t n = rng() % 700;
    const unsigned alphabet = 2 + rng() % 40;  // small alphabets make runs of 2 and 3 often
    std::vector<uint8_t> in(n);
    for (auto& b : in) b = uint8_t(rng() % alphabet);
    // Plant runs near the 16-byte block edges and the 128-byte literal limit.
    if (n > 140) std::fill_n(in.begin() + long(rng() % (n - 20)), 3 + rng() % 4, uint8_t(99));
    std::vector<uint8_t> got;
    packBits(in.data(), in.size(), got);
    ASSERT_EQ(got, referencePackBits(in)) << "trial " << trial << " n " << n;
  }
}

TEST(PackBits, LongRunsSplitAt128) {
  std::vector<uint8_t> in(300, 5), packed;
  packBits(in.data(), in.size(), packed);
  EXPECT_EQ(packed, (std::vector<uint8_t>{0x81, 5, 0x81, 5, 0xD5, 5}));
}

TEST(PackBits, RejectsShortOrOverrunningInput) {
  std::vector<uint8_t> out(10);
  const uint8_t shortLiteral[] = {0x05, 1, 2};
  EXPECT_FALSE(unpackBits(shortLiteral, sizeof shortLiteral, out.data(), out.size()));
  const uint8_t overrun[] = {0x80 + 0x70, 1};  // a run of 145 copies into 10 bytes
  EXPECT_FALSE(unpackBits(overrun, sizeof overrun, out.data(), out.size()));
  EXPECT_FALSE(unpackBits(nullptr, 0, out.data(), out.size()));
}

TEST(RowCompression, FallsBackToRawForLongRows) {
  EXPECT_EQ(psdRowCompression(4096, 8, false, true), PsdCompression::kRle);
  // 8-bit PSD: the packed worst case of n bytes is n + ceil(n / 128), which must fit a u16.
  EXPECT_EQ(psdRowCompression(65000, 8, false, true), PsdCompression::kRle);
  EXPECT_EQ(psdRowCompression(65100, 8, false, true), PsdCompression::kRaw);
  // PSB with oiio24Safe: the same worst-case rule (OIIO 2.4 fails on longer packed rows).
  EXPECT_EQ(psdRowCompression(65026, 8, true, true), PsdCompression::kRle);
  EXPECT_EQ(psdRowCompression(65027, 8, true, true), PsdCompression::kRaw);
  EXPECT_EQ(psdRowCompression(32513, 16, true, true), PsdCompression::kRle);
  EXPECT_EQ(psdRowCompression(32514, 16, true, true), PsdCompression::kRaw);
  EXPECT_EQ(psdRowCompression(65536, 8, true, false), PsdCompression::kRle);
  // 32-bit: 16256 px = 65024 bytes is the last row whose packed worst case fits a u16.
  EXPECT_EQ(psdRowCompression(16256, 32, true, true), PsdCompression::kRle);
  EXPECT_EQ(psdRowCompression(16257, 32, true, true), PsdCompression::kRaw);
  EXPECT_EQ(psdRowCompression(16383, 32, false, false), PsdCompression::kRaw);
  EXPECT_EQ(psdRowCompression(16384, 32, true, true), PsdCompression::kRaw);
  EXPECT_EQ(psdRowCompression(16384, 32, true, false), PsdCompression::kRle);
  EXPECT_EQ(psdRowCompression(20000, 32, false, false), PsdCompression::kRaw);
}

TEST(EncodeRow, BigEndianSamples) {
  const uint16_t s16[2] = {0x0102, 0xA0B0};
  EncodedRows raw{PsdCompression::kRaw, {}, {}, {}, 0, 0};
  encodePsdRow(s16, 2, 16, PsdCompression::kRaw, raw);
  EXPECT_EQ(raw.bytes, (std::vector<uint8_t>{1, 2, 0xA0, 0xB0}));
  const float f = 1.0f;  // 0x3F800000
  EncodedRows rle{PsdCompression::kRle, {}, {}, {}, 0, 0};
  encodePsdRow(&f, 1, 32, PsdCompression::kRle, rle);
  std::vector<uint8_t> out(4);
  ASSERT_EQ(rle.rowLengths.size(), 1u);
  ASSERT_TRUE(unpackBits(rle.bytes.data(), rle.bytes.size(), out.data(), 4));
  EXPECT_EQ(out, (std::vector<uint8_t>{0x3F, 0x80, 0, 0}));
}

TEST(DecodeRow, ReadsBackWhatEncodeRowWrote) {
  std::mt19937 rng(3);
  for (PsdCompression c : {PsdCompression::kRle, PsdCompression::kRaw}) {
    std::vector<uint8_t> b8(300);
    std::vector<uint16_t> b16(300);
    std::vector<float> b32(300);
    for (size_t i = 0; i < 300; ++i) {
      b8[i] = uint8_t(i < 100 ? 5 : rng());
      b16[i] = uint16_t(i < 100 ? 500 : rng());
      b32[i] = i < 100 ? 0.5f : float(rng() % 1000) / 7.0f;
    }
    EncodedRows rows;
    rows.compression = c;
    encodePsdRow(b8.data(), 300, 8, c, rows);
    encodePsdRow(b16.data(), 300, 16, c, rows);
    encodePsdRow(b32.data(), 300, 32, c, rows);
    const uint8_t* at = rows.bytes.data();
    std::vector<uint8_t> o8(300);
    std::vector<uint16_t> o16(300);
    std::vector<float> o32(300);
    ASSERT_TRUE(decodePsdRow(at, rows.rowLengths[0], 300, 8, c, o8.data()));
    at += rows.rowLengths[0];
    ASSERT_TRUE(decodePsdRow(at, rows.rowLengths[1], 300, 16, c, o16.data()));
    at += rows.rowLengths[1];
    ASSERT_TRUE(decodePsdRow(at, rows.rowLengths[2], 300, 32, c, o32.data()));
    EXPECT_EQ(o8, b8);
    EXPECT_EQ(o16, b16);
    EXPECT_EQ(o32, b32);
    // A row one byte short does not decode.
    EXPECT_FALSE(decodePsdRow(rows.bytes.data(), rows.rowLengths[0] - 1, 300, 8, c, o8.data()));
  }
}

TEST(Matte, OverWhite) {
  uint8_t c8[3] = {100, 0, 255};
  const uint8_t a8[3] = {255, 128, 0};
  matteRowOverWhite(c8, a8, 3, 8);
  EXPECT_EQ(c8[0], 100);
  EXPECT_EQ(c8[1], 127);  // 0 * 128/255 + 127/255 * 255
  EXPECT_EQ(c8[2], 255);
  float cf[1] = {0.2f};
  const float af[1] = {0.5f};
  matteRowOverWhite(cf, af, 1, 32);
  EXPECT_FLOAT_EQ(cf[0], 0.6f);
}

}  // namespace
}  // namespace slabfarm
