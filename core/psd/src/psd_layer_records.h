// Private to the PSD reader: the layer-info body (count, records, channel data) and the
// group tree built over its records. Used for both the layer-info section and the body of
// an 'Lr16'/'Lr32'/'Layr' global tagged block, which share one layout. Not thread-safe per
// parse (shares the cursor's PsdParseState).
#pragma once

#include <cstdint>
#include <vector>

#include "psd_byte_cursor.h"
#include "slabfarm/psd_reader.h"

namespace slabfarm {

struct PsdLayerInfoBody {
  bool negativeCount = false;  // the merged image has transparency
  std::vector<PsdLayerInfo> layers;
};

// Parses a body from `cursor` (a window over exactly the body; trailing pad is ignored).
// Checks every channel's payload size against its rectangle (psd_channel_decode.h).
// Returns false after the cursor's state records the failure.
bool parsePsdLayerInfoBody(PsdByteCursor& cursor, bool psb, int depth, PsdLayerInfoBody& out);

// Fills kind, parent and groupPath: walks from the last record down, a folder record
// (section type 1/2) opens a group, a divider (type 3) closes the innermost one.
void buildPsdLayerTree(std::vector<PsdLayerInfo>& layers);

// The rectangle channel `id` of `layer` covers (masks have their own).
PixelRect psdChannelRect(const PsdLayerInfo& layer, int16_t id);

}  // namespace slabfarm
