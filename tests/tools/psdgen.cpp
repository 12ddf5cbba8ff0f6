// psdgen: writes a PSD/PSB from a JSON description, for the conformance tests in Python
// (tests/conformance/psd_doc.py builds the JSON; see Doc.spec there).
//
//   psdgen SPEC.json OUT.psd
//
// SPEC.json keys (file names are relative to the folder of SPEC.json):
//   width, height (required), depth 8|16|32 (8),
//   format "auto"|"psd"|"psb" ("auto"), layout "photoshop"|"in-section" ("photoshop"),
//   rle (true), oiio24_safe (true)                       -> PsdWriteOptions
//   composite: {has_alpha (true), pixels FILE | constant [r,g,b,a], input, block_rows}
//   layers: bottom-most first, each a layer or a group:
//     layer: {name, rect [left, top, right, bottom], pixels FILE | constant [r,g,b,a],
//             blend (a name or key, "norm"), opacity 0..255 (255), hidden, clipped, id (0),
//             input "plane"|"encoded" ("plane"), block_rows (7)}
//     group: {group: true, name, children [...], blend ("pass"), opacity, hidden, closed, id}
// A pixel FILE holds four planes R, G, B, A of native-endian samples at the document depth,
// each the rectangle's (the composite: the canvas') width x height. "input": "encoded" makes
// psdgen pre-encode the rows in blocks of block_rows (the worker path: psd_row_codec.h)
// instead of handing the planes over; composite colour rows are matted over white first, as
// the writer requires of encoded composite rows. Errors: one line on stderr, exit status 1.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <list>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slabfarm/psd_row_codec.h"
#include "slabfarm/psd_writer.h"

using nlohmann::json;
using namespace slabfarm;

namespace {

struct Context {
  std::string folder;
  int depth = 8;
  bool psb = false;
  PsdWriteOptions options;
  std::list<std::vector<uint8_t>> buffers;  // keeps every plane alive until the write
};

[[noreturn]] void die(const std::string& message) {
  std::fprintf(stderr, "psdgen: error: %s\n", message.c_str());
  std::exit(1);
}

std::vector<uint8_t>& readFile(Context& ctx, const std::string& name, size_t expected) {
  std::ifstream in(ctx.folder + "/" + name, std::ios::binary);
  if (!in) die("cannot open " + name);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  if (bytes.size() != expected)
    die(name + ": " + std::to_string(bytes.size()) + " bytes, expected " + std::to_string(expected));
  return ctx.buffers.emplace_back(std::move(bytes));
}

ChannelData encodeChannel(const Context& ctx, const uint8_t* plane, size_t w, size_t h, size_t blockRows) {
  const PsdCompression c = psdChannelCompression(int64_t(w), ctx.depth, ctx.psb, ctx.options);
  const size_t rowBytes = w * size_t(psdBytesPerSample(ctx.depth));
  std::vector<EncodedRows> blocks;
  for (size_t y = 0; y < h; ++y) {
    if (y % blockRows == 0) {
      blocks.emplace_back();
      blocks.back().compression = c;
    }
    encodePsdRow(plane + y * rowBytes, w, ctx.depth, c, blocks.back());
  }
  return ChannelData::encoded(std::move(blocks));
}

// composite: colour rows are matted over white before encoding (psd_row_codec.h), when the
// document has alpha.
RgbaChannels channels(Context& ctx, const json& j, size_t w, size_t h, bool composite = false) {
  RgbaChannels ch;
  ChannelData* order[4] = {&ch.red, &ch.green, &ch.blue, &ch.alpha};
  if (j.contains("pixels")) {
    const size_t planeBytes = w * h * size_t(psdBytesPerSample(ctx.depth));
    std::vector<uint8_t>& all = readFile(ctx, j["pixels"].get<std::string>(), 4 * planeBytes);
    const bool encoded = j.value("input", std::string("plane")) == "encoded";
    const size_t blockRows = j.value("block_rows", size_t(7));
    if (blockRows == 0) die("\"block_rows\" must be at least 1");
    if (encoded && composite && j.value("has_alpha", true)) {
      const size_t rowBytes = w * size_t(psdBytesPerSample(ctx.depth));
      const uint8_t* alpha = all.data() + 3 * planeBytes;
      for (int i = 0; i < 3; ++i)
        for (size_t y = 0; y < h; ++y)
          matteRowOverWhite(all.data() + size_t(i) * planeBytes + y * rowBytes, alpha + y * rowBytes,
                            w, ctx.depth);
    }
    for (int i = 0; i < 4; ++i) {
      const uint8_t* plane = all.data() + size_t(i) * planeBytes;
      *order[i] = encoded ? encodeChannel(ctx, plane, w, h, blockRows) : ChannelData::plane(plane);
    }
  } else {
    std::vector<float> v = j.value("constant", std::vector<float>{0, 0, 0, 1});
    if (v.size() != 4) die("\"constant\" needs 4 values");
    for (int i = 0; i < 4; ++i) *order[i] = ChannelData::constant(v[size_t(i)]);
  }
  return ch;
}

PsdLayer layer(Context& ctx, const json& j) {
  PsdLayer l;
  l.name = j.value("name", std::string());
  const bool group = j.value("group", false);
  const std::string blend = j.value("blend", std::string(group ? "pass" : "norm"));
  std::optional<uint32_t> key = parseBlendMode(blend);
  if (!key) die("unknown blend mode '" + blend + "'");
  l.blendKey = *key;
  l.opacity = uint8_t(j.value("opacity", 255));
  l.hidden = j.value("hidden", false);
  l.clipped = j.value("clipped", false);
  l.id = j.value("id", 0u);
  if (group) {
    l.isGroup = true;
    l.groupClosed = j.value("closed", false);
    for (const json& c : j.value("children", json::array())) l.children.push_back(layer(ctx, c));
    return l;
  }
  std::vector<int32_t> r = j.value("rect", std::vector<int32_t>{0, 0, 0, 0});
  if (r.size() != 4) die("\"rect\" needs [left, top, right, bottom]");
  l.rect = PixelRect{r[0], r[1], r[2], r[3]};
  if (!l.rect.empty()) l.channels = channels(ctx, j, size_t(l.rect.width()), size_t(l.rect.height()));
  return l;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) die("usage: psdgen SPEC.json OUT.psd");
  std::ifstream in(argv[1]);
  if (!in) die(std::string("cannot open ") + argv[1]);
  json spec;
  try {
    spec = json::parse(in);
  } catch (const std::exception& e) {
    die(std::string(argv[1]) + ": " + e.what());
  }
  Context ctx;
  std::string path = argv[1];
  ctx.folder = path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/'));
  try {
    PsdDocument doc;
    doc.width = spec.at("width").get<uint32_t>();
    doc.height = spec.at("height").get<uint32_t>();
    doc.depth = ctx.depth = spec.value("depth", 8);
    const std::string format = spec.value("format", std::string("auto"));
    ctx.options.format = format == "psd" ? PsdFormat::kPsd : format == "psb" ? PsdFormat::kPsb : PsdFormat::kAutomatic;
    ctx.options.layout = spec.value("layout", std::string("photoshop")) == "in-section"
                             ? PsdLayerLayout::kInSection : PsdLayerLayout::kPhotoshop;
    ctx.options.rle = spec.value("rle", true);
    ctx.options.oiio24Safe = spec.value("oiio24_safe", true);
    Result<bool> psb = psdUsesPsb(doc.width, doc.height, ctx.options.format);
    ctx.psb = psb.ok() && psb.value();
    json comp = spec.value("composite", json::object());
    doc.compositeHasAlpha = comp.value("has_alpha", true);
    doc.composite = channels(ctx, comp, doc.width, doc.height, true);
    for (const json& l : spec.value("layers", json::array())) doc.layers.push_back(layer(ctx, l));
    Status s = writePsd(doc, argv[2], ctx.options);
    if (!s.isOk()) die(s.message());
  } catch (const json::exception& e) {
    die(std::string(argv[1]) + ": " + e.what());
  }
  return 0;
}
