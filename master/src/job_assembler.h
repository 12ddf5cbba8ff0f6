// JobAssembler: one job on the master apart from its scheduling — its settings and shaders (a
// ShaderSet: the same InitLayers as on the workers, for the layer registry and the Proc phase),
// the slab results accepted for each frame, and the writing of a complete frame: the files the
// workers' shaders wrote go beside the output, then the Proc phase, then the PSD (core's
// writeFrame: temporary name + rename). Every file is created through the output folder the
// job holds open beneath its output root (output_root.h), never by path. Results arrive as the wire's header and raw frames;
// decode() checks them against the job (farm's decodeSlabResult: rows, layers, sizes, file
// names) before anything is kept.
//
// The kept slabs' rows are references into their spool files (streamSlabRowsFrom): the frame
// write reads them from there as it writes the PSD/EXR, so a frame's memory does not grow with
// its layers (docs/master.md, "The socket loop").
// Ownership: owns its ShaderSet, the kept slabs and the output folder's descriptor. Thread contract: the owner's thread (the
// master's socket loop) for everything but writeFrame(); writeFrame() runs on the master's
// frame writer thread (frame_writer_queue.h), one call at a time, concurrently with the
// owner's decode/keep/takeFrame/dropFrame/outputPath: it touches only the slabs it was given,
// the settings and registry (not changed after create()) and the shaders, which nothing else
// uses after create() except finish(). REQUIRES: finish() only once no writeFrame() is in
// flight (the loop waits for the job's writes before it ends the job).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "output_root.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/shader_set.h"
#include "slabfarm/slab_result_wire.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::master {

class JobAssembler {
 public:
  // Loads the job's shaders from `shaderPath` (the master's own) and runs their InitLayers.
  static Result<std::unique_ptr<JobAssembler>> create(RenderSettings settings, ResolvedOutput output,
                                                      std::vector<std::string> shaderPath);

  const RenderSettings& settings() const { return settings_; }
  const LayerRegistry& registry() const { return shaders_->registry(); }
  const std::vector<std::unique_ptr<LayerShader>>& shaders() const { return shaders_->shaders(); }
  // The output's folder (absolute) and frame `frame`'s file name in it; outputPath: both.
  const std::filesystem::path& outputFolder() const { return output_.folder->path(); }
  std::string outputName(int32_t frame) const;
  std::string outputPath(int32_t frame) const { return (outputFolder() / outputName(frame)).string(); }

  // A worker's result as core types, or why it does not fit this job (one line).
  Result<SlabDelivery> decode(const v1::SlabResultHeader& header, const std::vector<zmq::message_t>& payload,
                              uint32_t expectedY0, uint32_t expectedY1) const;
  void keep(SlabDelivery slab);

  // The kept slabs of `frame`, taken out so that writing them shares nothing with keep();
  // empty when none were kept.
  std::vector<SlabDelivery> takeFrame(int32_t frame);
  // Writes frame `frame` from its slabs (takeFrame's): shader files, Proc phase, PSD. Returns
  // the path. With `thumbnail` not empty, the frame's thumbnail goes there too (its folder is
  // created; thumbnail_spool.h): a thumbnail that fails is logged, the frame stands. See
  // the thread contract above.
  Result<std::string> writeFrame(int32_t frame, std::vector<SlabDelivery> slabs, const std::function<bool()>& cancelled,
                                 const std::function<void(const std::string&)>& log,
                                 const std::filesystem::path& thumbnail = {});
  void dropFrame(int32_t frame) { frames_.erase(frame); }
  // Cleanup of the job's shaders (the job is over).
  Status finish() { return shaders_->finish(); }

 private:
  JobAssembler() = default;
  RenderSettings settings_;
  ResolvedOutput output_;
  std::unique_ptr<ShaderSet> shaders_;
  std::map<int32_t, std::vector<SlabDelivery>> frames_;
  SlabFileLimits fileLimits_;
};

}  // namespace slabfarm::master
