// The slab-result layout (slabfarm/slab_result_wire.h): what the worker encodes is what the
// master decodes, byte for byte, after a pass through the wire codec; a failure carries its
// first line; and every refusal of a result that does not fit the job, with its exact line.
#include "slabfarm/slab_result_wire.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "slabfarm/psd_row_codec.h"

namespace slabfarm {
namespace {

constexpr uint32_t kY0 = 8, kY1 = 11;  // three rows

// A job's registry: two slab layers around one that travels no rows (a Proc layer).
LayerRegistry jobRegistry() {
  LayerRegistry r;
  LayerDescription d;
  d.name = "Diffuse";
  EXPECT_TRUE(r.create(d).ok());
  d.name = "Glow";
  d.flags = kLayerFlagLayer | kLayerFlagProcess;
  EXPECT_TRUE(r.create(d).ok());
  d.name = "Depth";
  d.flags = kLayerFlagLayer;
  EXPECT_TRUE(r.create(d).ok());
  return r;
}

// Rows whose bytes tell the channel apart: row r of channel `tag` is r + 1 bytes of tag + r.
EncodedRows rows(uint8_t tag, uint32_t count = kY1 - kY0) {
  EncodedRows e;
  e.compression = tag % 2 ? PsdCompression::kRle : PsdCompression::kRaw;
  for (uint32_t r = 0; r < count; ++r) {
    e.rowLengths.push_back(r + 1);
    e.bytes.insert(e.bytes.end(), r + 1, uint8_t(tag + r));
  }
  return e;
}

EncodedLayerChannels channels(uint8_t tag) {
  return {rows(tag), rows(uint8_t(tag + 1)), rows(uint8_t(tag + 2)), rows(uint8_t(tag + 3))};
}

v1::SlabAssignment assignment() {
  v1::SlabAssignment a;
  a.set_job_id("j7");
  a.set_frame(3);
  a.set_slab_index(2);
  a.set_y0(kY0);
  a.set_y1(kY1);
  a.set_attempt(4);
  return a;
}

SlabDelivery delivery() {
  SlabDelivery d;
  d.result.frame = 3;
  d.result.y0 = kY0;
  d.result.y1 = kY1;
  d.result.layers.resize(3);
  d.result.layers[0] = channels(10);
  d.result.layers[2] = channels(30);
  d.result.composite = channels(50);
  d.result.statistics.rays = {1, 2, 3, 4};
  d.perspective = false;
  d.files.push_back({"shot_0003.ids.00008.pgm", {'P', '5'}});
  d.files.push_back({"empty.txt", {}});
  return d;
}

// Encoded, through the codec as a peer receives it.
proto::WireMessage sent(SlabDelivery d = delivery(), std::vector<uint32_t> carried = {0, 2}) {
  proto::WireMessage m = encodeSlabResult(assignment(), std::move(d), carried);
  proto::WireResult<proto::WireMessage> back = proto::decode(proto::encode(std::move(m)));
  EXPECT_TRUE(back.ok()) << (back.ok() ? "" : back.error().message);
  return std::move(back).value();
}

std::string refusal(const proto::WireMessage& m, const SlabFileLimits& limits = {}) {
  Result<SlabDelivery> r = decodeSlabResult(m.envelope.result(), m.payload, jobRegistry(), kY0, kY1, limits);
  return r.ok() ? "accepted" : r.status().message();
}

void expectSame(const EncodedLayerChannels& a, const EncodedLayerChannels& b) {
  for (auto [x, y] : {std::pair{&a.alpha, &b.alpha}, {&a.red, &b.red}, {&a.green, &b.green}, {&a.blue, &b.blue}}) {
    EXPECT_EQ(x->compression, y->compression);
    EXPECT_EQ(x->rowLengths, y->rowLengths);
    EXPECT_EQ(x->bytes, y->bytes);
  }
}

TEST(SlabResultWireTest, WhatTheWorkerEncodesTheMasterDecodes) {
  const proto::WireMessage m = sent();
  const v1::SlabResultHeader& h = m.envelope.result();
  EXPECT_TRUE(h.ok());
  EXPECT_EQ(h.job_id(), "j7");
  EXPECT_EQ(h.attempt(), 4u);
  ASSERT_EQ(h.layers_size(), 2);
  EXPECT_EQ(h.layers(0).registry_index(), 0u);
  EXPECT_EQ(h.layers(1).registry_index(), 2u);
  EXPECT_EQ(h.statistics().rays_size(), 4);
  EXPECT_EQ(m.payload.size(), 2u * 4 + 4 + 2);  // two layers, the composite, two files

  Result<SlabDelivery> got = decodeSlabResult(h, m.payload, jobRegistry(), kY0, kY1);
  ASSERT_TRUE(got.ok()) << got.status().message();
  const SlabDelivery want = delivery();
  EXPECT_EQ(got.value().frame, 3);
  EXPECT_EQ(got.value().slabIndex, 2u);
  EXPECT_FALSE(got.value().perspective);
  EXPECT_EQ(got.value().result.y0, kY0);
  EXPECT_EQ(got.value().result.y1, kY1);
  ASSERT_EQ(got.value().result.layers.size(), 3u);
  expectSame(got.value().result.layers[0], want.result.layers[0]);
  EXPECT_TRUE(got.value().result.layers[1].red.bytes.empty());  // the Proc layer travels no rows
  expectSame(got.value().result.layers[2], want.result.layers[2]);
  expectSame(got.value().result.composite, want.result.composite);
  ASSERT_EQ(got.value().files.size(), 2u);
  EXPECT_EQ(got.value().files[0].name, "shot_0003.ids.00008.pgm");
  EXPECT_EQ(got.value().files[0].bytes, (std::vector<uint8_t>{'P', '5'}));
  EXPECT_TRUE(got.value().files[1].bytes.empty());
}

// `count` rows of `length` bytes each (raw rows, or RLE rows of a flat area).
EncodedRows uniformRows(uint8_t tag, uint32_t length, uint32_t count = kY1 - kY0) {
  EncodedRows e;
  e.compression = PsdCompression::kRle;
  e.rowLengths.assign(count, length);
  e.bytes.assign(size_t(length) * count, tag);
  return e;
}

// A channel whose rows all have one length sends it once (uniform_row_length, no per-row
// table); the others keep row_lengths; the master gets the same rows either way.
TEST(SlabResultWireTest, UniformRowsTravelAsOneLength) {
  SlabDelivery d = delivery();
  d.result.layers[0].red = uniformRows(7, 5);
  d.result.composite.alpha = uniformRows(8, 2);
  const proto::WireMessage m = sent(std::move(d));
  const v1::SlabResultHeader& h = m.envelope.result();
  const v1::EncodedChannel& red = h.layers(0).channels(1);
  EXPECT_TRUE(red.has_uniform_row_length());
  EXPECT_EQ(red.uniform_row_length(), 5u);
  EXPECT_EQ(red.row_lengths_size(), 0);
  EXPECT_TRUE(h.composite().channels(0).has_uniform_row_length());
  EXPECT_FALSE(h.layers(0).channels(0).has_uniform_row_length());  // rows of 1, 2, 3 bytes
  EXPECT_EQ(h.layers(0).channels(0).row_lengths_size(), 3);
  Result<SlabDelivery> got = decodeSlabResult(h, m.payload, jobRegistry(), kY0, kY1);
  ASSERT_TRUE(got.ok()) << got.status().message();
  SlabDelivery want = delivery();
  want.result.layers[0].red = uniformRows(7, 5);
  want.result.composite.alpha = uniformRows(8, 2);
  expectSame(got.value().result.layers[0], want.result.layers[0]);
  expectSame(got.value().result.composite, want.result.composite);
}

// A sender from before uniform_row_length lists every row, equal or not: still accepted, same rows.
TEST(SlabResultWireTest, AnOldSendersTableOfEqualRowsIsAccepted) {
  SlabDelivery d = delivery();
  d.result.layers[2].blue = uniformRows(9, 4);
  proto::WireMessage m = encodeSlabResult(assignment(), std::move(d), {0, 2});
  v1::EncodedChannel* blue = m.envelope.mutable_result()->mutable_layers(1)->mutable_channels(3);
  blue->clear_uniform_row_length();
  for (int r = 0; r < 3; ++r) blue->add_row_lengths(4);
  proto::WireResult<proto::WireMessage> back = proto::decode(proto::encode(std::move(m)));
  ASSERT_TRUE(back.ok()) << back.error().message;
  Result<SlabDelivery> got = decodeSlabResult(back.value().envelope.result(), back.value().payload, jobRegistry(), kY0, kY1);
  ASSERT_TRUE(got.ok()) << got.status().message();
  EXPECT_EQ(got.value().result.layers[2].blue.rowLengths, (std::vector<uint32_t>{4, 4, 4}));
  EXPECT_EQ(got.value().result.layers[2].blue.bytes, std::vector<uint8_t>(12, 9));
}

// Checked without the codec too (a result read back from the spool): one form of row lengths
// only, and a frame of exactly the bytes they say.
TEST(SlabResultWireTest, UniformRowLengthsAreCheckedAgainstTheFrame) {
  SlabDelivery d = delivery();
  d.result.layers[0].red = uniformRows(7, 5);
  proto::WireMessage m = sent(std::move(d));
  m.envelope.mutable_result()->mutable_layers(0)->mutable_channels(1)->set_uniform_row_length(6);
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2 layer 'Diffuse' channel 1: 15 bytes, its row lengths say 18");
  m.envelope.mutable_result()->mutable_layers(0)->mutable_channels(1)->add_row_lengths(5);
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2 layer 'Diffuse' channel 1: more than one of row_lengths, "
                       "uniform_row_length, packbits_row_bytes");
}

// Three PackBits rows of `width` bytes: a flat one, one of distinct bytes, one mixed.
EncodedRows packBitsRows(size_t width) {
  EncodedRows e;
  e.compression = PsdCompression::kRle;
  for (int r = 0; r < 3; ++r) {
    std::vector<uint8_t> row(width, 7);
    for (size_t x = 0; x < width; ++x)
      if (r == 1 || (r == 2 && x % 5 == 0)) row[x] = uint8_t(x * 3 + 1);
    e.rowLengths.push_back(uint32_t(packBits(row.data(), row.size(), e.bytes)));
  }
  return e;
}

// RLE rows of different lengths send their decoded size (the master walks the PackBits codes
// to each row's end) instead of a table, and arrive with the same lengths and bytes.
TEST(SlabResultWireTest, PackBitsRowsTravelAsTheirDecodedSize) {
  SlabDelivery d = delivery();
  d.result.layers[2].alpha = packBitsRows(300);
  const proto::WireMessage m = sent(std::move(d));
  const v1::EncodedChannel& alpha = m.envelope.result().layers(1).channels(0);
  EXPECT_EQ(alpha.packbits_row_bytes(), 300u);
  EXPECT_EQ(alpha.row_lengths_size(), 0);
  EXPECT_FALSE(alpha.has_uniform_row_length());
  Result<SlabDelivery> got = decodeSlabResult(m.envelope.result(), m.payload, jobRegistry(), kY0, kY1);
  ASSERT_TRUE(got.ok()) << got.status().message();
  EXPECT_EQ(got.value().result.layers[2].alpha.rowLengths, packBitsRows(300).rowLengths);
  EXPECT_EQ(got.value().result.layers[2].alpha.bytes, packBitsRows(300).bytes);
  // Rows that are not PackBits of one decoded size keep their table (rows() are not PackBits).
  EXPECT_EQ(m.envelope.result().layers(1).channels(1).row_lengths_size(), 3);
}

// The walk is a check: rows of another decoded size, bytes after the last row, PackBits sizes
// on raw rows are refused.
TEST(SlabResultWireTest, PackBitsRowsMustDecodeToTheirSizeExactly) {
  SlabDelivery d = delivery();
  d.result.layers[2].alpha = packBitsRows(300);
  const proto::WireMessage good = sent(std::move(d));
  auto with = [&](const std::function<void(proto::WireMessage&)>& change) {
    proto::WireMessage m{good.envelope, {}};
    for (const zmq::message_t& f : good.payload) m.payload.emplace_back(f.data(), f.size());
    change(m);
    return refusal(m);
  };
  auto alpha = [](proto::WireMessage& m) { return m.envelope.mutable_result()->mutable_layers(1)->mutable_channels(0); };
  EXPECT_EQ(with([&](proto::WireMessage& m) { alpha(m)->set_packbits_row_bytes(299); }),
            "job j7 frame 3 slab 2 layer 'Depth' channel 0: row 0 is not one PackBits row of 299 bytes");
  EXPECT_EQ(with([&](proto::WireMessage& m) { alpha(m)->set_packbits_row_bytes(301); }),
            "job j7 frame 3 slab 2 layer 'Depth' channel 0: row 0 is not one PackBits row of 301 bytes");
  const size_t bytes = good.payload[4].size();
  EXPECT_EQ(with([&](proto::WireMessage& m) {
              std::string more(static_cast<const char*>(m.payload[4].data()), m.payload[4].size());
              more += '\x01';
              m.payload[4] = zmq::message_t(more.data(), more.size());
            }),
            "job j7 frame 3 slab 2 layer 'Depth' channel 0: " + std::to_string(bytes + 1) +
                " bytes, its row lengths say " + std::to_string(bytes));
  EXPECT_EQ(with([&](proto::WireMessage& m) { alpha(m)->set_compression(uint32_t(PsdCompression::kRaw)); }),
            "job j7 frame 3 slab 2 layer 'Depth' channel 0: packbits_row_bytes on rows that are not RLE");
}

TEST(SlabResultWireTest, AFailureCarriesItsFirstLineAndNoPayload) {
  const proto::WireMessage m = encodeSlabFailure(assignment(), "shader 'glow': this worker has no glow.so\nmore", true);
  const v1::SlabResultHeader& h = m.envelope.result();
  EXPECT_FALSE(h.ok());
  EXPECT_TRUE(h.refused());
  EXPECT_EQ(h.error(), "shader 'glow': this worker has no glow.so");
  EXPECT_EQ(h.frame(), 3);
  EXPECT_EQ(h.y1(), kY1);
  EXPECT_TRUE(m.payload.empty());
  // The same slab named by a result that could not be sent.
  const proto::WireMessage again = encodeSlabFailure(sent().envelope.result(), "could not be sent", false);
  EXPECT_EQ(again.envelope.result().job_id(), "j7");
  EXPECT_EQ(again.envelope.result().slab_index(), 2u);
  EXPECT_EQ(again.envelope.result().attempt(), 4u);
  EXPECT_EQ(again.envelope.result().y0(), kY0);
  EXPECT_FALSE(again.envelope.result().refused());
  EXPECT_EQ(again.envelope.result().error(), "could not be sent");
}

TEST(SlabResultWireTest, RowsOtherThanAssignedAreRefused) {
  const proto::WireMessage m = sent();
  Result<SlabDelivery> r = decodeSlabResult(m.envelope.result(), m.payload, jobRegistry(), kY0, kY1 + 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "job j7 frame 3 slab 2: rows 8-11, assigned 8-12");
}

TEST(SlabResultWireTest, LayersMustBeTheJobsSlabLayersOnceEach) {
  EXPECT_EQ(refusal(sent(delivery(), {0})), "job j7 frame 3 slab 2: layer 'Depth' missing");
  EXPECT_EQ(refusal(sent(delivery(), {0, 1, 2})),
            "job j7 frame 3 slab 2: layer index 1 is not one of the job's slab layers (or repeated)");
  proto::WireMessage m = sent();
  m.envelope.mutable_result()->mutable_layers(1)->set_registry_index(0);
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2: layer index 0 is not one of the job's slab layers (or repeated)");
  m = sent();
  m.envelope.mutable_result()->mutable_layers(1)->set_registry_index(9);
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2: layer index 9 is not one of the job's slab layers (or repeated)");
}

TEST(SlabResultWireTest, ChannelsMustHaveTheSlabsRowsAndAKnownCompression) {
  SlabDelivery short1 = delivery();
  short1.result.layers[2].green = rows(32, 2);
  EXPECT_EQ(refusal(sent(std::move(short1))), "job j7 frame 3 slab 2 layer 'Depth' channel 2: 2 rows, expected 3");
  proto::WireMessage m = sent();
  m.envelope.mutable_result()->mutable_composite()->mutable_channels(0)->set_compression(7);
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2 composite channel 0: compression 7 unknown");
  m = sent();
  m.envelope.mutable_result()->mutable_layers(0)->mutable_channels()->RemoveLast();
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2 layer 'Diffuse': 3 channels, expected 4");
  m = sent();
  m.envelope.mutable_result()->clear_composite();
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2: no composite");
}

TEST(SlabResultWireTest, PayloadFramesMustMatchTheHeader) {
  proto::WireMessage m = sent();
  m.payload.resize(6);
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2 layer 'Depth': payload frames missing");
  m = sent();
  m.payload.resize(8);
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2 composite: payload frames missing");
  m = sent();
  m.payload.pop_back();
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2: payload frames missing");
  m = sent();
  m.payload.emplace_back(3);
  m.payload.emplace_back(3);
  EXPECT_EQ(refusal(m), "job j7 frame 3 slab 2: 2 extra payload frames");
}

TEST(SlabResultWireTest, ShaderFilesArePlainNamesWithinTheLimits) {
  const std::pair<std::string, std::string> bad[] = {
      {"/tmp/x", "job j7 frame 3 slab 2: shader file '/tmp/x': name '/tmp/x': absolute"},
      {"../x", "job j7 frame 3 slab 2: shader file '../x': name '../x': a '..' component"},
      {"sub/x", "job j7 frame 3 slab 2: shader file 'sub/x': must lie beside the PSD (no folders)"},
  };
  for (const auto& [name, line] : bad) {
    SlabDelivery d = delivery();
    d.files[0].name = name;
    EXPECT_EQ(refusal(sent(std::move(d))), line);
  }
  SlabFileLimits limits;
  limits.maxFileBytes = 1;
  EXPECT_EQ(refusal(sent(), limits), "job j7 frame 3 slab 2: shader file 'shot_0003.ids.00008.pgm': too large");
  limits = {};
  limits.maxFiles = 1;
  EXPECT_EQ(refusal(sent(), limits), "job j7 frame 3 slab 2: 2 shader files, at most 1");
}

}  // namespace
}  // namespace slabfarm
