// writePsd: writes a PsdDocument as a layered RGB PSD or PSB file.
//
// The profile of docs/psd-format.md §7: every record carries channels -1/0/1/2, an ASCII Pascal
// name plus 'luni' and 'lyid' ('lsct' on group records); channels RLE with a raw fallback for
// rows the format or OpenImageIO 2.4 cannot take; composite white-matted with a negative layer
// count when it has alpha; image resources 1005 and 1057 only. 16/32-bit layers go in
// Photoshop's 'Lr16'/'Lr32' block by default, or in the layer-info section on request.
// The file is written to a temporary name beside the target and renamed on success: a failure
// leaves no file behind and returns a one-line error naming the path.
// Reentrant: separate calls may run on separate threads; the document must not change meanwhile.
#pragma once

#include <filesystem>

#include "slabfarm/output_folder.h"
#include "slabfarm/psd_document.h"
#include "slabfarm/status.h"

namespace slabfarm {

enum class PsdFormat { kAutomatic, kPsd, kPsb };
enum class PsdLayerLayout {
  kPhotoshop,  // 16/32 bit: layers in the 'Lr16'/'Lr32' tagged block (Photoshop, psd-tools)
  kInSection,  // 16/32 bit: layers in the layer-info section (OpenImageIO 2.4, Krita-style)
};

struct PsdWriteOptions {
  PsdFormat format = PsdFormat::kAutomatic;  // automatic: PSB when a side exceeds 30000 px
  PsdLayerLayout layout = PsdLayerLayout::kPhotoshop;
  bool oiio24Safe = true;  // PSB too: raw where a packed row could pass 65535 B (OIIO 2.4)
  bool rle = true;         // false: raw channels everywhere
  // Threads encoding plane channels ahead of the file (0 = one per core). The bytes written
  // do not depend on it; memory grows by about one encoded channel per thread.
  unsigned threads = 0;
};

constexpr uint32_t kPsdMaxSide = 30000;
constexpr uint32_t kPsbMaxSide = 300000;

// Whether the document is written as PSB; an error when a PSD was asked for a side > 30000.
Result<bool> psdUsesPsb(uint32_t width, uint32_t height, PsdFormat format);

// The compression pre-encoded channel rows of a layer rowSamples wide must use.
PsdCompression psdChannelCompression(int64_t rowSamples, int depth, bool psb,
                                     const PsdWriteOptions& options);

Status writePsd(const PsdDocument& document, const OutputTarget& path,
                const PsdWriteOptions& options = {});

}  // namespace slabfarm
