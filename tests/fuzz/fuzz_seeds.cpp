// fuzz_seeds OUT_DIR: writes the seed inputs our own encoders make, one folder per fuzz target
// (OUT_DIR/<target>/<name>), each checked to be accepted by the decoder it seeds: messages of
// every body (the proto tests' samples), slab results of the slab-result target's job, a scene
// bundle and its manifest (an OBJ scene with its .mtl and texture), job files and submits
// written by jobToml and setJobSubmitSettings. The seeds made from files (PSDs, glTF, OBJ, other
// Assimp formats) come from make_file_seeds.py. Run by hand when an encoder changes; the output
// is what tests/fuzz/corpus/ holds (docs/fuzzing.md). Errors: one line, exit status 1.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../proto/wire_samples.h"
#include "fuzz_frames.h"
#include "fuzz_job.h"
#include "slabfarm/bundle_manifest.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/job_toml.h"
#include "slabfarm/render_job.h"
#include "slabfarm/scene_bundle.h"
#include "slabfarm/slab_result_wire.h"

namespace fs = std::filesystem;
using namespace slabfarm;

namespace {

[[noreturn]] void fail(const std::string& why) {
  std::fprintf(stderr, "fuzz_seeds: error: %s\n", why.c_str());
  std::exit(1);
}

void put(const fs::path& file, const std::string& bytes) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) fail("cannot write " + file.string());
}

std::string text(const std::vector<uint8_t>& bytes) { return std::string(bytes.begin(), bytes.end()); }

std::string frameText(const zmq::message_t& frame) { return std::string(frame.data<char>(), frame.size()); }

void writeWireSeeds(const fs::path& dir) {
  std::vector<proto::WireMessage> messages = proto::testing::sampleMessages();
  for (size_t i = 0; i < messages.size(); ++i) {
    std::vector<std::string> frames;
    for (const zmq::message_t& f : proto::encode(std::move(messages[i]))) frames.push_back(frameText(f));
    put(dir / ("message-" + std::to_string(i)), fuzz::joinFrames(frames));
  }
}

EncodedRows rows(uint8_t tag, uint32_t count) {
  EncodedRows e;
  e.compression = PsdCompression::kRaw;
  for (uint32_t r = 0; r < count; ++r) {
    e.rowLengths.push_back(4);
    e.bytes.insert(e.bytes.end(), 4, uint8_t(tag + r));
  }
  return e;
}

// A result of fuzz_job.h's job: `carried` of its layers (registry indices), `files` files.
void writeSlabResultSeed(const fs::path& file, std::vector<uint32_t> carried, int files) {
  const uint32_t count = fuzz::kJobY1 - fuzz::kJobY0;
  v1::SlabAssignment a;
  a.set_job_id("j1");
  a.set_frame(2);
  a.set_slab_index(1);
  a.set_y0(fuzz::kJobY0);
  a.set_y1(fuzz::kJobY1);
  SlabDelivery d;
  d.result.frame = 2;
  d.result.y0 = fuzz::kJobY0;
  d.result.y1 = fuzz::kJobY1;
  d.result.layers.resize(3);
  for (uint32_t layer : carried) {
    const uint8_t tag = uint8_t(layer * 16);
    d.result.layers[layer] = {rows(tag, count), rows(tag + 1, count), rows(tag + 2, count), rows(tag + 3, count)};
  }
  d.result.composite = {rows(100, count), rows(101, count), rows(102, count), rows(103, count)};
  for (int i = 0; i < files; ++i) d.files.push_back({"ids." + std::to_string(i) + ".pgm", {'P', '5', '\n'}});
  proto::WireResult<proto::WireMessage> m = proto::decode(proto::encode(encodeSlabResult(a, std::move(d), carried)));
  if (!m.ok()) fail("slab result seed: " + m.error().message);
  const LayerRegistry registry = fuzz::jobRegistry();
  Result<SlabDelivery> back = decodeSlabResult(m.value().envelope.result(), m.value().payload, registry,
                                               fuzz::kJobY0, fuzz::kJobY1);
  if (!back.ok()) fail("slab result seed refused: " + back.status().message());
  std::vector<std::string> frames{m.value().envelope.result().SerializeAsString()};
  for (const zmq::message_t& f : m.value().payload) frames.push_back(frameText(f));
  put(file, fuzz::joinFrames(frames));
}

void writeBundleSeeds(const fs::path& bundleDir, const fs::path& manifestDir, const fs::path& scratch) {
  fs::create_directories(scratch / "tex");
  put(scratch / "cube.obj",
      "mtllib cube.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\n"
      "usemtl wood\nf 1/1 2/2 3/3\nf 1/1 3/3 4/2\n");
  put(scratch / "cube.mtl", "newmtl wood\nKd 0.8 0.6 0.4\nmap_Kd tex/wood.ppm\n");
  put(scratch / "tex/wood.ppm", "P3\n1 1\n255\n200 150 100\n");
  Result<SceneBundle> bundle = makeSceneBundle(scratch / "cube.obj");
  if (!bundle.ok()) fail("scene bundle seed: " + bundle.status().message());
  if (!readBundleIndex(bundle.value().bytes).ok()) fail("scene bundle seed refused");
  put(bundleDir / "obj-mtl-texture", text(bundle.value().bytes));
  Result<SceneManifest> manifest = makeSceneManifest(scratch / "cube.obj");
  if (!manifest.ok()) fail("manifest seed: " + manifest.status().message());
  if (!decodeManifest(manifest.value().bytes).ok()) fail("manifest seed refused");
  put(manifestDir / "obj-mtl-texture", text(manifest.value().bytes));
}

RenderSettings someSettings() {
  RenderSettings s;
  s.shaders.push_back({"glow", {{"radius", "6"}, {"threshold", "0.7"}}});
  s.shaders.push_back({"idfile", {}});
  return s;
}

void writeSettingsSeeds(const fs::path& tomlDir, const fs::path& wireDir) {
  int n = 0;
  for (const RenderSettings& s : {RenderSettings{}, someSettings()}) {
    Result<std::string> toml = jobToml(s);
    if (!toml.ok()) fail("job toml seed: " + toml.status().message());
    if (!parseRenderJob(toml.value(), "seed").ok()) fail("job toml seed refused");
    put(tomlDir / ("written-" + std::to_string(n)), toml.value());
    v1::JobSubmit submit;
    submit.set_output_pattern("out/shot_####.psd");
    setJobSubmitSettings(submit, s);
    if (!jobSubmitSettings(submit).ok()) fail("job submit seed refused");
    put(wireDir / ("submit-" + std::to_string(n)), submit.SerializeAsString());
    v1::JobSubmit old;  // a client before `settings`: the job file's text
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // job_toml: what old peers send
    old.set_job_toml(toml.value());
#pragma GCC diagnostic pop
    if (!jobSubmitSettings(old).ok()) fail("old job submit seed refused");
    put(wireDir / ("submit-toml-" + std::to_string(n)), old.SerializeAsString());
    ++n;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) fail("usage: fuzz_seeds OUT_DIR");
  const fs::path out = argv[1];
  writeWireSeeds(out / "wire");
  writeSlabResultSeed(out / "slab_result" / "two-layers-two-files", {0, 2}, 2);
  writeSlabResultSeed(out / "slab_result" / "no-files", {0, 2}, 0);
  const fs::path scratch = fs::temp_directory_path() / ("slabfarm-fuzz-seeds-" + std::to_string(getpid()));
  writeBundleSeeds(out / "scene_bundle", out / "bundle_manifest", scratch);
  fs::remove_all(scratch);
  writeSettingsSeeds(out / "job_toml", out / "job_settings_wire");
  return 0;
}
