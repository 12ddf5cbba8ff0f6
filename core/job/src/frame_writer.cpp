// writeFrame and procStatusLines (slabfarm/frame_writer.h).
#include "slabfarm/frame_writer.h"

#include <memory>

#include "slabfarm/exr_channel_layout.h"
#include "slabfarm/exr_writer.h"
#include "slabfarm/frame_assembly.h"
#include "slabfarm/frame_thumbnail.h"
#include "slabfarm/psd_writer.h"

namespace slabfarm {

Status writeFrame(const LayerRegistry& layers, const RenderSettings& settings, int32_t frame,
                  std::vector<SlabResult> slabs, std::vector<EncodedLayerChannels> processed,
                  const OutputTarget& path, FrameThumbnailRequest* thumbnail) {
  Result<PsdDocument> doc = assembleFrame(layers, settings, std::move(slabs), std::move(processed));
  if (!doc.ok()) return doc.status().withContext("frame " + std::to_string(frame));
  // An EXR frame is the same document (at 32 bits) read out into channels (docs/exr-output.md).
  Status written;
  if (settings.format == OutputFormat::kExr) {
    written = writeExr(doc.value(), exrChannelLayout(layers), path);
  } else {
    PsdWriteOptions options;
    options.format = psdFormatOf(settings.format);
    options.threads = settings.threads;
    written = writePsd(doc.value(), path, options);
  }
  // After the frame, from the same document: its composite's rows are read once more (from the
  // spool on the master), the frame's file is never read back.
  if (written.isOk() && thumbnail)
    thumbnail->written = writeFrameThumbnail(doc.value(), documentTransfer(settings), thumbnail->png);
  return written;
}

ProcStatus procStatusLines(int32_t frame, std::function<void(const std::string& line)> log) {
  if (!log) return {};
  auto last = std::make_shared<std::string>();  // the callback is copied; its memory is shared
  return [frame, log = std::move(log), last](const std::string& status, uint32_t, uint32_t) {
    if (!status.empty() && status != *last) log("frame " + std::to_string(frame) + ": " + status);
    *last = status;
  };
}

}  // namespace slabfarm
