// Frame thumbnails: a small 8-bit sRGB PNG of a frame's composite (the merged image the PSD
// stores), for the master's web monitor (docs/monitor.md). Made from the document the frame
// writer just wrote, reading its composite back row by row (ChannelRowReader: rows streamed
// from the spool stay there), so the cost is one pass over the composite and the memory one
// source row plus one thumbnail row, whatever the frame's size.
// The downscale is a box filter: every source pixel falls into exactly one thumbnail pixel,
// which is the plain mean of its pixels — in the stored encoding for sRGB documents, in linear
// light for linear ones (then sRGB-encoded), so the thumbnail looks like the PSD in a viewer.
// Thread contract: pure functions of their arguments (writeFrameThumbnail writes the one file
// it is given, through AtomicFile: the PNG appears complete or not at all).
#pragma once

#include <cstdint>

#include "slabfarm/layer_encoding.h"
#include "slabfarm/output_folder.h"
#include "slabfarm/psd_document.h"
#include "slabfarm/status.h"

namespace slabfarm {

inline constexpr uint32_t kThumbnailLongestSide = 256;

struct ThumbnailSize {
  uint32_t width = 0, height = 0;
};

// The thumbnail of a width x height frame: the longest side brought to `longestSide`, the
// other in proportion (at least 1); frames already that small keep their size (no upscaling).
ThumbnailSize thumbnailSize(uint32_t width, uint32_t height, uint32_t longestSide = kThumbnailLongestSide);

// Writes the thumbnail of doc's composite (RGB; a composite with alpha is matted over white as
// the PSD stores it) as an 8-bit RGB PNG. `transfer`: how doc's colour samples are encoded
// (documentTransfer of the job's settings). Errors name the target.
Status writeFrameThumbnail(const PsdDocument& doc, LayerTransfer transfer, const OutputTarget& png,
                           uint32_t longestSide = kThumbnailLongestSide);

}  // namespace slabfarm
