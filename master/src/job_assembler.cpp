// JobAssembler (see job_assembler.h).
#include "job_assembler.h"

#include <filesystem>

#include "slabfarm/atomic_file.h"
#include "slabfarm/frame_writer.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

// A shader file beside the output, in the job's open folder. The name was checked (one
// component); writing through AtomicFile (temporary name + rename) replaces whatever is there,
// a link included, instead of following it.
Status writeShaderFile(const OutputFolder& folder, const SlabFile& f) {
  Result<std::unique_ptr<AtomicFile>> file = AtomicFile::create(OutputTarget(folder, f.name));
  if (!file.ok()) return file.status();
  file.value()->write(f.bytes.data(), f.bytes.size());
  return file.value()->commit();
}

// What the Proc phase's shaders see of the frame: the PSD's absolute path (shaderFullPSDName),
// the camera's projection, the status lines.
ProcFrame procFrameFor(int32_t frame, const std::string& path, bool perspective, const std::function<bool()>& cancelled,
                       const std::function<void(const std::string&)>& log) {
  ProcFrame proc;
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  proc.psdPath = ec ? path : absolute.lexically_normal().string();
  proc.perspective = perspective;
  proc.cancelled = cancelled;
  proc.status = procStatusLines(frame, log);
  return proc;
}

}  // namespace

Result<std::unique_ptr<JobAssembler>> JobAssembler::create(RenderSettings settings, ResolvedOutput output,
                                                           std::vector<std::string> shaderPath) {
  settings.shaderPath = std::move(shaderPath);  // the master's own shaders, never the job's
  std::unique_ptr<JobAssembler> a(new JobAssembler());
  Result<std::unique_ptr<ShaderSet>> shaders = ShaderSet::load(settings);
  if (!shaders.ok()) return shaders.status();
  a->shaders_ = std::move(shaders).value();
  a->settings_ = std::move(settings);
  a->output_ = std::move(output);
  return a;
}

std::string JobAssembler::outputName(int32_t frame) const {
  return frameOutputPath(output_.filePattern, frame, settings_.frameLast > settings_.frameFirst);
}

Result<SlabDelivery> JobAssembler::decode(const v1::SlabResultHeader& header, const std::vector<zmq::message_t>& payload,
                                          uint32_t expectedY0, uint32_t expectedY1) const {
  return decodeSlabResult(header, payload, registry(), expectedY0, expectedY1, fileLimits_);
}

void JobAssembler::keep(SlabDelivery slab) { frames_[slab.frame].push_back(std::move(slab)); }

std::vector<SlabDelivery> JobAssembler::takeFrame(int32_t frame) {
  auto it = frames_.find(frame);
  if (it == frames_.end()) return {};
  std::vector<SlabDelivery> slabs = std::move(it->second);
  frames_.erase(it);
  return slabs;
}

Result<std::string> JobAssembler::writeFrame(int32_t frame, std::vector<SlabDelivery> slabs,
                                             const std::function<bool()>& cancelled,
                                             const std::function<void(const std::string&)>& log,
                                             const fs::path& thumbnail) {
  if (slabs.empty()) return Status::invalidArgument("frame " + std::to_string(frame) + ": no slabs kept");
  const std::string path = outputPath(frame);
  const OutputFolder& folder = *output_.folder;
  bool perspective = true;
  std::vector<SlabResult> results;
  for (SlabDelivery& s : slabs) {
    perspective = s.perspective;
    for (const SlabFile& f : s.files)
      if (Status st = writeShaderFile(folder, f); !st.isOk()) return st.withContext("frame " + std::to_string(frame));
    results.push_back(std::move(s.result));
  }
  Result<std::vector<EncodedLayerChannels>> processed =
      shaders_->processFrame(procFrameFor(frame, path, perspective, cancelled, log));
  if (!processed.ok()) return processed.status().withContext("frame " + std::to_string(frame));
  FrameThumbnailRequest thumb{thumbnail};
  std::error_code ec;
  if (!thumbnail.empty()) fs::create_directories(thumbnail.parent_path(), ec);
  // The rows are read from the spool as they are written: a spool file gone (the job ended
  // meanwhile) fails the write, naming the frame.
  if (Status st = slabfarm::writeFrame(registry(), settings_, frame, std::move(results), std::move(processed).value(),
                                     OutputTarget(folder, outputName(frame)), thumbnail.empty() ? nullptr : &thumb);
      !st.isOk())
    return st.message().rfind("frame ", 0) == 0 ? st : st.withContext("frame " + std::to_string(frame));
  if (!thumbnail.empty() && !thumb.written.isOk() && log)
    log("frame " + std::to_string(frame) + ": no thumbnail: " + thumb.written.message());
  return path;
}

}  // namespace slabfarm::master
