// writeExr: a 32-bit PsdDocument as one multi-layer OpenEXR (slabfarm/exr_writer.h).
#include "slabfarm/exr_writer.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <map>
#include <memory>

#include "atomic_file_proxy.h"
#include "oiio_message.h"
#include "slabfarm/atomic_file.h"
#include "slabfarm/channel_row_reader.h"

namespace slabfarm {
namespace {

constexpr uint32_t kStripRows = 16;  // ZIP compresses 16 scanlines per block

const ChannelData& componentOf(const RgbaChannels& c, PsdComponent component) {
  switch (component) {
    case PsdComponent::kRed: return c.red;
    case PsdComponent::kGreen: return c.green;
    case PsdComponent::kBlue: return c.blue;
    case PsdComponent::kAlpha: break;
  }
  return c.alpha;
}

// Every pixel layer of the tree by id (groups hold their children).
void layersById(const std::vector<PsdLayer>& layers, std::map<uint32_t, const PsdLayer*>& out) {
  for (const PsdLayer& l : layers) {
    if (l.isGroup) layersById(l.children, out);
    else out[l.id] = &l;
  }
}

// The spec of the file: the layout's channels, scanlines, ZIP, nothing run-dependent.
OIIO::ImageSpec exrSpec(const PsdDocument& doc, const std::vector<ExrLayerChannels>& layout) {
  OIIO::ImageSpec spec(int(doc.width), int(doc.height), 0, OIIO::TypeDesc::HALF);
  spec.channelnames.clear();
  for (const ExrLayerChannels& l : layout) {
    for (const ExrChannel& c : l.channels) {
      spec.channelnames.push_back(c.name);
      spec.channelformats.push_back(c.type == ExrSampleType::kHalf ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    }
  }
  spec.nchannels = int(spec.channelnames.size());
  auto at = std::find(spec.channelnames.begin(), spec.channelnames.end(), "A");
  spec.alpha_channel = at == spec.channelnames.end() ? -1 : int(at - spec.channelnames.begin());
  spec.z_channel = -1;
  spec.attribute("compression", kExrCompression);
  spec.attribute("openexr:lineOrder", "increasingY");
  // OpenImageIO stamps the time of writing as capDate unless told a DateTime; an empty one keeps
  // the bytes a function of the pixels (readers show no date).
  spec.attribute("DateTime", "");
  return spec;
}

}  // namespace

Status writeExr(const PsdDocument& doc, const std::vector<ExrLayerChannels>& layout, const OutputTarget& output) {
  const std::string path = output.path().string();
  auto fail = [&path](const std::string& why) { return Status::invalidArgument(path + ": " + why); };
  if (doc.depth != 32) return fail("an EXR is written from a 32-bit document, not " + std::to_string(doc.depth));
  if (doc.width == 0 || doc.height == 0) return fail("empty canvas");
  std::map<uint32_t, const PsdLayer*> byId;
  layersById(doc.layers, byId);
  // One reader per channel, in the layout's order (the order of the spec's channels).
  std::vector<ChannelRowReader> readers;
  for (const ExrLayerChannels& l : layout) {
    const RgbaChannels* channels = &doc.composite;
    if (!l.composite) {
      auto it = byId.find(l.layerId);
      if (it == byId.end()) return fail("layer id " + std::to_string(l.layerId) + " is not in the document");
      const PsdLayer& p = *it->second;
      if (p.rect.left != 0 || p.rect.top != 0 || p.rect.width() != doc.width || p.rect.height() != doc.height)
        return fail("layer '" + p.name + "' does not cover the canvas");
      channels = &p.channels;
    }
    for (const ExrChannel& c : l.channels) readers.emplace_back(componentOf(*channels, c.component), doc.width, 32);
  }
  if (readers.empty()) return fail("no channels");

  Result<std::unique_ptr<AtomicFile>> file = AtomicFile::create(output);
  if (!file.ok()) return file.status();
  AtomicFile& target = *file.value();
  AtomicFileProxy proxy(target);
  // A failure of the file itself (disk full) is the better reason than the writer's echo of it;
  // commit() of a failed file only removes the temporary and returns that reason.
  auto ioFailure = [&](const std::string& where, const std::string& why) {
    return target.failed() ? target.commit() : Status::ioError(path + ": " + where + ": " + oiioOneLine(why));
  };
  const OIIO::ImageSpec spec = exrSpec(doc, layout);
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create("exr", &proxy);
  if (!out) return ioFailure("OpenImageIO has no EXR writer", OIIO::geterror());
  if (!out->open(path, spec)) return ioFailure("cannot open for writing", out->geterror());

  const size_t nch = readers.size();
  std::vector<float> strip(size_t(kStripRows) * doc.width * nch);
  std::vector<float> channelRow(doc.width);
  for (uint32_t y0 = 0; y0 < doc.height; y0 += kStripRows) {
    const uint32_t y1 = std::min(doc.height, y0 + kStripRows);
    for (uint32_t y = y0; y < y1; ++y) {
      float* row = strip.data() + size_t(y - y0) * doc.width * nch;
      for (size_t c = 0; c < nch; ++c) {
        if (!readers[c].next(channelRow.data()).isOk()) {
          out->close();
          return Status::corrupt(path + ": channel " + spec.channelnames[c] + ": row " + std::to_string(y) +
                                 " is missing or does not decode");
        }
        for (uint32_t x = 0; x < doc.width; ++x) row[size_t(x) * nch + c] = channelRow[x];
      }
    }
    if (!out->write_scanlines(int(y0), int(y1), 0, OIIO::TypeDesc::FLOAT, strip.data())) {
      const std::string why = out->geterror();
      out->close();
      return ioFailure("writing rows " + std::to_string(y0) + ".." + std::to_string(y1 - 1), why);
    }
  }
  if (!out->close()) return ioFailure("finishing the file", out->geterror());
  out.reset();
  return target.commit();
}

}  // namespace slabfarm
