// Layer extraction: finds a layer of a PSD/PSB by name or group path and writes its pixels
// (or the composite) as an RGBA image through OpenImageIO (docs/inspect.md).
//
// Names: "composite" selects the merged image; "#N" selects record N; otherwise a record
// matches by its "group/child" path (psdLayerPath) or, when no path matches, by its bare name.
// Several matches, or none, is an error listing what exists. The composite is un-matted from
// white (docs/psd-format.md §5); layer pixels are written as stored: straight alpha, no mask,
// no opacity, over the record's own rectangle; a record without channel -1 is opaque.
// Output: 8-bit files as 8-bit, 16-bit as 16-bit, 32-bit as float, except PNG, which gets
// 16 bits for 32-bit files. Alpha stays straight where the format says so (PNG, TIFF);
// OpenEXR, premultiplied by convention, gets premultiplied colour. The image is written
// beside the target and renamed into place, so a failure leaves no partial file.
// Reentrant; the PsdFile may be shared by concurrent calls.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "slabfarm/psd_reader.h"
#include "slabfarm/status.h"

namespace slabfarm {

constexpr std::string_view kCompositeLayerName = "composite";

// "outer/inner/name": the names of the enclosing groups and the record's own, joined by '/'.
std::string psdLayerPath(const PsdLayerInfo& layer);

// The record index `selector` names (group-end dividers never match).
Result<size_t> findPsdLayer(const PsdInfo& info, std::string_view selector);

// Writes the selected layer, or the composite for kCompositeLayerName, to `output`.
Status extractPsdLayer(const PsdFile& file, std::string_view selector,
                       const std::filesystem::path& output);

}  // namespace slabfarm
