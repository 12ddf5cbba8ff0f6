// Frame thumbnails (slabfarm/frame_thumbnail.h).
#include "slabfarm/frame_thumbnail.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "atomic_file_proxy.h"
#include "oiio_message.h"
#include "slabfarm/atomic_file.h"
#include "slabfarm/channel_row_reader.h"
#include "slabfarm/psd_row_codec.h"
#include "slabfarm/srgb.h"

namespace slabfarm {
namespace {

// Which thumbnail column (or row) source index i of n falls into, of m.
uint32_t binOf(uint32_t i, uint32_t n, uint32_t m) { return uint32_t(uint64_t(i) * m / n); }

}  // namespace

ThumbnailSize thumbnailSize(uint32_t width, uint32_t height, uint32_t longestSide) {
  const uint32_t longest = std::max(width, height);
  if (longest <= longestSide || longest == 0) return {width, height};
  auto scaled = [&](uint32_t side) {
    return std::max<uint32_t>(1, uint32_t((uint64_t(side) * longestSide + longest / 2) / longest));
  };
  return {scaled(width), scaled(height)};
}

Status writeFrameThumbnail(const PsdDocument& doc, LayerTransfer transfer, const OutputTarget& png,
                           uint32_t longestSide) {
  const std::string path = png.path().string();
  if (doc.width == 0 || doc.height == 0) return Status::invalidArgument(path + ": the frame has no pixels");
  const ThumbnailSize size = thumbnailSize(doc.width, doc.height, longestSide);
  // Encoded composite rows come matted already (psd_row_codec.h); planes and constants are
  // straight colour, matted here as the writer does.
  const bool matte = doc.compositeHasAlpha && doc.composite.red.kind() != ChannelData::Kind::kEncoded;
  std::array<ChannelRowReader, 3> colour{ChannelRowReader(doc.composite.red, doc.width, doc.depth),
                                         ChannelRowReader(doc.composite.green, doc.width, doc.depth),
                                         ChannelRowReader(doc.composite.blue, doc.width, doc.depth)};
  ChannelRowReader alpha(doc.composite.alpha, doc.width, doc.depth);
  const bool linear = doc.depth == 32 || transfer == LayerTransfer::kLinear;

  Result<std::unique_ptr<AtomicFile>> file = AtomicFile::create(png);
  if (!file.ok()) return file.status();
  AtomicFile& target = *file.value();
  AtomicFileProxy proxy(target);
  auto ioFailure = [&](const std::string& where, const std::string& why) {
    return target.failed() ? target.commit() : Status::ioError(path + ": " + where + ": " + oiioOneLine(why));
  };
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create("png", &proxy);
  if (!out) return ioFailure("OpenImageIO has no PNG writer", OIIO::geterror());
  OIIO::ImageSpec spec(int(size.width), int(size.height), 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  if (!out->open(path, spec)) return ioFailure("cannot open for writing", out->geterror());

  // Thumbnail column tx takes the source columns [firstColumn[tx], firstColumn[tx + 1]).
  std::vector<uint32_t> firstColumn(size.width + 1, doc.width);
  for (uint32_t x = doc.width; x-- > 0;) firstColumn[binOf(x, doc.width, size.width)] = x;
  // Only 32-bit samples can be infinite (a stored NaN is 0: quantize32).
  const bool checkFinite = doc.depth == 32;
  std::vector<float> samples(doc.width), alphaRow(doc.width);
  std::vector<double> sums(size_t(size.width) * 3);
  std::vector<uint8_t> thumbRow(size_t(size.width) * 3);
  auto rowFailed = [&](uint32_t y) {
    out->close();
    return Status::corrupt(path + ": the composite's row " + std::to_string(y) + " is missing or does not decode");
  };
  uint32_t y = 0;
  for (uint32_t ty = 0; ty < size.height; ++ty) {
    std::fill(sums.begin(), sums.end(), 0.0);
    uint32_t rows = 0;
    for (; y < doc.height && binOf(y, doc.height, size.height) == ty; ++y, ++rows) {
      if (matte && !alpha.next(alphaRow.data()).isOk()) return rowFailed(y);
      for (size_t c = 0; c < 3; ++c) {
        if (!colour[c].next(samples.data()).isOk()) return rowFailed(y);
        if (matte)
          for (uint32_t x = 0; x < doc.width; ++x) samples[x] = samples[x] * alphaRow[x] + (1.0f - alphaRow[x]);
        if (checkFinite)
          for (float& v : samples) v = std::isfinite(v) ? v : 0.0f;
        for (uint32_t tx = 0; tx < size.width; ++tx) {
          float rowSum = 0;  // at most a few thousand samples of 0..1: exact enough in float
          for (uint32_t x = firstColumn[tx]; x < firstColumn[tx + 1]; ++x) rowSum += samples[x];
          sums[size_t(tx) * 3 + c] += rowSum;
        }
      }
    }
    for (uint32_t tx = 0; tx < size.width; ++tx)
      for (size_t c = 0; c < 3; ++c) {
        const float mean = float(sums[size_t(tx) * 3 + c] / std::max(1u, (firstColumn[tx + 1] - firstColumn[tx]) * rows));
        thumbRow[size_t(tx) * 3 + c] = quantize8(linear ? srgbEncode(std::clamp(mean, 0.0f, 1.0f)) : mean);
      }
    if (!out->write_scanline(int(ty), 0, OIIO::TypeDesc::UINT8, thumbRow.data())) {
      const std::string why = out->geterror();
      out->close();
      return ioFailure("writing row " + std::to_string(ty), why);
    }
  }
  if (!out->close()) return ioFailure("finishing the file", out->geterror());
  out.reset();
  return target.commit();
}

}  // namespace slabfarm
