// writeExr: a frame's 32-bit PSD document written as one multi-layer scanline OpenEXR through
// OpenImageIO (docs/exr-output.md): the channels of exrChannelLayout, each decoded from the
// document's channel rows, half or float, ZIP compression, nothing in the header that changes
// between runs — so the same document always gives the same bytes, in process and on the
// farm's master.
//
// Written like writePsd: under a temporary name beside the target (AtomicFile, through an
// OpenImageIO IOProxy), synced and renamed on success; a failure leaves no file and returns one
// line naming the path and the place. Memory beyond the document: one strip of rows of every
// channel (16 rows, ZIP's block).
// Reentrant: separate calls may run on separate threads; the document must not change meanwhile.
#pragma once

#include <string>
#include <vector>

#include "slabfarm/exr_channel_layout.h"
#include "slabfarm/output_folder.h"
#include "slabfarm/psd_document.h"
#include "slabfarm/status.h"

namespace slabfarm {

// The compression every frame's EXR gets: fixed, so its bytes are a function of the pixels.
inline constexpr const char* kExrCompression = "zip";

// Writes `document` (REQUIRES depth 32: the samples are floats) as `layout` says to `path`.
// Errors: a layer of the layout missing from the document, rows that do not decode, and
// OpenImageIO's failures, each as "PATH: ...".
Status writeExr(const PsdDocument& document, const std::vector<ExrLayerChannels>& layout,
                const OutputTarget& target);

}  // namespace slabfarm
