// JobAssembler (see job_assembler.h).
#include "job_assembler.h"

#include <algorithm>

#include "slabfarm/atomic_file.h"
#include "slabfarm/frame_assembly.h"
#include "slabfarm/psd_writer.h"
#include "slabfarm/relative_name.h"

namespace slabfarm::master {
namespace fs = std::filesystem;

Result<std::unique_ptr<JobAssembler>> JobAssembler::create(RenderSettings settings, std::string outputPattern,
                                                           std::vector<std::string> shaderPath) {
  settings.shaderPath = std::move(shaderPath);  // the master's own shaders, never the job's
  std::unique_ptr<JobAssembler> a(new JobAssembler());
  Result<std::unique_ptr<ShaderSet>> shaders = ShaderSet::load(settings);
  if (!shaders.ok()) return shaders.status();
  a->shaders_ = std::move(shaders).value();
  a->settings_ = std::move(settings);
  a->pattern_ = std::move(outputPattern);
  return a;
}

std::string JobAssembler::outputPath(int32_t frame) const {
  return frameOutputPath(pattern_, frame, settings_.frameLast > settings_.frameFirst);
}

// One encoded channel from its description and frame (the codec checked the frame's size
// against the row lengths' sum).
static Result<EncodedRows> channelFrom(const v1::EncodedChannel& c, zmq::message_t& frame, uint32_t rows,
                                       const std::string& what) {
  if (uint32_t(c.row_lengths_size()) != rows)
    return Status::invalidArgument(what + ": " + std::to_string(c.row_lengths_size()) + " rows, expected " +
                                   std::to_string(rows));
  if (c.compression() > uint32_t(PsdCompression::kRle))
    return Status::invalidArgument(what + ": compression " + std::to_string(c.compression()) + " unknown");
  EncodedRows out;
  out.compression = PsdCompression(c.compression());
  out.rowLengths.assign(c.row_lengths().begin(), c.row_lengths().end());
  const auto* p = static_cast<const uint8_t*>(frame.data());
  out.bytes.assign(p, p + frame.size());
  return out;
}

static Result<EncodedLayerChannels> layerFrom(const v1::EncodedLayer& l, std::vector<zmq::message_t>& payload,
                                              size_t& next, uint32_t rows, const std::string& what) {
  if (l.channels_size() != 4) return Status::invalidArgument(what + ": " + std::to_string(l.channels_size()) + " channels, expected 4");
  if (next + 4 > payload.size()) return Status::invalidArgument(what + ": payload frames missing");
  EncodedLayerChannels out;
  EncodedRows* channels[4] = {&out.alpha, &out.red, &out.green, &out.blue};
  for (int c = 0; c < 4; ++c) {
    Result<EncodedRows> r = channelFrom(l.channels(c), payload[next++], rows, what + " channel " + std::to_string(c));
    if (!r.ok()) return r.status();
    *channels[c] = std::move(r).value();
  }
  return out;
}

Result<ReceivedSlab> JobAssembler::decode(const v1::SlabResultHeader& h, std::vector<zmq::message_t>& payload,
                                          uint32_t expectedY0, uint32_t expectedY1) const {
  const std::string where = "job " + h.job_id() + " frame " + std::to_string(h.frame()) + " slab " +
                            std::to_string(h.slab_index());
  if (h.y0() != expectedY0 || h.y1() != expectedY1)
    return Status::invalidArgument(where + ": rows " + std::to_string(h.y0()) + "-" + std::to_string(h.y1()) +
                                   ", assigned " + std::to_string(expectedY0) + "-" + std::to_string(expectedY1));
  const uint32_t rows = expectedY1 - expectedY0;
  const auto& layers = registry().layers();
  ReceivedSlab out;
  out.frame = h.frame();
  out.slabIndex = h.slab_index();
  out.perspective = h.perspective();
  out.result.frame = h.frame();
  out.result.y0 = h.y0();
  out.result.y1 = h.y1();
  out.result.layers.resize(layers.size());
  std::vector<char> seen(layers.size(), 0);
  size_t next = 0;
  for (const v1::EncodedLayer& l : h.layers()) {
    const uint32_t li = l.registry_index();
    if (li >= layers.size() || !slabCarriesLayer(layers[li]) || seen[li])
      return Status::invalidArgument(where + ": layer index " + std::to_string(li) + " is not one of the job's slab layers (or repeated)");
    seen[li] = 1;
    Result<EncodedLayerChannels> c = layerFrom(l, payload, next, rows, where + " layer '" + layers[li].description.name + "'");
    if (!c.ok()) return c.status();
    out.result.layers[li] = std::move(c).value();
  }
  for (size_t li = 0; li < layers.size(); ++li)
    if (slabCarriesLayer(layers[li]) && !seen[li])
      return Status::invalidArgument(where + ": layer '" + layers[li].description.name + "' missing");
  if (!h.has_composite()) return Status::invalidArgument(where + ": no composite");
  Result<EncodedLayerChannels> comp = layerFrom(h.composite(), payload, next, rows, where + " composite");
  if (!comp.ok()) return comp.status();
  out.result.composite = std::move(comp).value();
  if (uint32_t(h.files_size()) > fileLimits_.maxFiles)
    return Status::invalidArgument(where + ": " + std::to_string(h.files_size()) + " shader files, at most " +
                                   std::to_string(fileLimits_.maxFiles));
  for (const v1::ShaderFile& f : h.files()) {
    // Plain file names only: shaders write beside the PSD (no folders, no "..", not absolute).
    if (Status st = checkRelativeName(f.relative_name()); !st.isOk())
      return Status::invalidArgument(where + ": shader file " + quotedName(f.relative_name()) + ": " + st.message());
    if (f.relative_name().find('/') != std::string::npos)
      return Status::invalidArgument(where + ": shader file " + quotedName(f.relative_name()) + ": must lie beside the PSD (no folders)");
    if (f.size() > fileLimits_.maxFileBytes)
      return Status::invalidArgument(where + ": shader file " + quotedName(f.relative_name()) + ": too large");
    if (next >= payload.size()) return Status::invalidArgument(where + ": payload frames missing");
    const zmq::message_t& m = payload[next++];
    out.files.push_back({f.relative_name(), std::string(static_cast<const char*>(m.data()), m.size())});
  }
  if (next != payload.size()) return Status::invalidArgument(where + ": " + std::to_string(payload.size() - next) + " extra payload frames");
  return out;
}

void JobAssembler::keep(ReceivedSlab slab) { frames_[slab.frame].push_back(std::move(slab)); }

// A shader file beside the output. The name was checked (one component); writing through
// AtomicFile (temporary name + rename) replaces whatever is there, a link included, instead of
// following it.
static Status writeShaderFile(const fs::path& folder, const ShaderFileData& f) {
  Result<std::unique_ptr<AtomicFile>> file = AtomicFile::create(folder / f.name);
  if (!file.ok()) return file.status();
  file.value()->write(f.bytes.data(), f.bytes.size());
  return file.value()->commit();
}

Result<std::string> JobAssembler::writeFrame(int32_t frame, const std::function<bool()>& cancelled,
                                             const std::function<void(const std::string&)>& log) {
  auto it = frames_.find(frame);
  if (it == frames_.end()) return Status::invalidArgument("frame " + std::to_string(frame) + ": no slabs kept");
  std::vector<ReceivedSlab> slabs = std::move(it->second);
  frames_.erase(it);
  const std::string path = outputPath(frame);
  const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  bool perspective = true;
  std::vector<SlabResult> results;
  for (ReceivedSlab& s : slabs) {
    perspective = s.perspective;
    for (const ShaderFileData& f : s.files)
      if (Status st = writeShaderFile(folder, f); !st.isOk()) return st.withContext("frame " + std::to_string(frame));
    results.push_back(std::move(s.result));
  }
  ProcFrame proc;
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  proc.psdPath = ec ? path : absolute.lexically_normal().string();
  proc.perspective = perspective;
  proc.cancelled = cancelled;
  std::string lastStatus;
  proc.status = [&](const std::string& status, uint32_t, uint32_t) {
    if (log && !status.empty() && status != lastStatus) log("frame " + std::to_string(frame) + ": " + status);
    lastStatus = status;
  };
  Result<std::vector<EncodedLayerChannels>> processed = shaders_->processFrame(proc);
  if (!processed.ok()) return processed.status().withContext("frame " + std::to_string(frame));
  Result<PsdDocument> doc = assembleFrame(registry(), settings_, std::move(results), std::move(processed).value());
  if (!doc.ok()) return doc.status().withContext("frame " + std::to_string(frame));
  PsdWriteOptions options;
  options.format = settings_.format;
  options.threads = settings_.threads;
  if (Status st = writePsd(doc.value(), path, options); !st.isOk()) return st;
  return path;
}

}  // namespace slabfarm::master
