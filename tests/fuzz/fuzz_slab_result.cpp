// Fuzz target: decodeSlabResult (farm/slab_result_wire.h), the master's check of a worker's
// `result` against its job. Input: frames (fuzz_frames.h), the first a serialized
// SlabResultHeader (what Envelope.result holds once decode() passed), the others the payload
// frames. The job: three layers, the middle one a Proc layer that travels no rows; the
// assignment rows 8..11 (the seeds are results of that job: fuzz_seeds.cpp).
#include "fuzz_frames.h"
#include "fuzz_job.h"
#include "fuzz_quiet_protobuf.h"
#include "slabfarm/slab_result_wire.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slabfarm;
  static const LayerRegistry registry = fuzz::jobRegistry();
  std::vector<std::string_view> frames = fuzz::splitFrames(data, size);
  if (frames.empty()) return 0;
  v1::SlabResultHeader header;
  if (!header.ParseFromArray(frames[0].data(), int(frames[0].size()))) return 0;
  frames.erase(frames.begin());
  const std::vector<zmq::message_t> payload = fuzz::zmqFrames(frames);
  (void)decodeSlabResult(header, payload, registry, fuzz::kJobY0, fuzz::kJobY1);
  return 0;
}
