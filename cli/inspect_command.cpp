// `slabfarm inspect FILE [--json] [--verify] [--extract NAME -o OUT]`: lists what a PSD/PSB
// holds (format, size, depth, composite, where the layers are, the layer tree) or writes one
// layer's pixels as an image (docs/inspect.md). Thin: the reading is psd_reader.h, the
// writing layer_extract.h.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "slabfarm/blend_mode.h"
#include "slabfarm/layer_extract.h"
#include "slabfarm/psd_reader.h"

namespace slabfarm::cli {
namespace {

nlohmann::ordered_json channelJson(const PsdChannelInfo& ch) {
  return {{"id", ch.id},
          {"compression", psdCompressionName(ch.compression)},
          {"length", ch.length},
          {"offset", ch.offset}};
}

nlohmann::ordered_json layerJson(const PsdLayerInfo& layer) {
  nlohmann::ordered_json channels = nlohmann::ordered_json::array();
  for (const PsdChannelInfo& ch : layer.channels) channels.push_back(channelJson(ch));
  nlohmann::ordered_json j = {
      {"index", layer.index},
      {"offset", layer.recordOffset},
      {"name", layer.name},
      {"path", psdLayerPath(layer)},
      {"kind", psdLayerKindName(layer.kind)},
      {"blend", fourCCString(layer.blendKey)},
      {"blendName", blendModeName(layer.blendKey)},
      {"recordBlend", fourCCString(layer.recordBlendKey)},
      {"opacity", layer.opacity},
      {"visible", !layer.hidden},
      {"clipping", layer.clipped},
      {"flags", layer.flags},
      {"bounds",
       {{"top", layer.rect.top},
        {"left", layer.rect.left},
        {"bottom", layer.rect.bottom},
        {"right", layer.rect.right}}},
      {"id", layer.layerId},
      {"groupPath", layer.groupPath},
      {"parent", layer.parent},
      {"depth", layer.groupPath.size()},
      {"channels", channels},
  };
  if (layer.pascalName != layer.name) j["pascalName"] = layer.pascalName;
  return j;
}

nlohmann::ordered_json documentJson(const PsdInfo& info) {
  nlohmann::ordered_json layers = nlohmann::ordered_json::array();
  for (const PsdLayerInfo& layer : info.layers) layers.push_back(layerJson(layer));
  return {{"file", info.source},
          {"fileSize", info.fileSize},
          {"format", info.psb() ? "PSB" : "PSD"},
          {"version", info.version},
          {"width", info.width},
          {"height", info.height},
          {"depth", info.depth},
          {"channels", info.channels},
          {"colorMode", psdColorModeName(info.colorMode)},
          {"compositeCompression", psdCompressionName(info.compositeCompression)},
          {"compositeHasAlpha", info.compositeHasAlpha},
          {"layerLayout", psdLayerSourceName(info.layerSource)},
          {"layers", layers}};
}

void printTable(const PsdInfo& info) {
  std::printf("%s: %s (version %u), %u x %u, %u-bit %s, %u channels\n", info.source.c_str(),
              info.psb() ? "PSB" : "PSD", unsigned(info.version), unsigned(info.width),
              unsigned(info.height), unsigned(info.depth),
              std::string(psdColorModeName(info.colorMode)).c_str(), unsigned(info.channels));
  std::printf("composite: %s, %s\n", std::string(psdCompressionName(info.compositeCompression)).c_str(),
              info.compositeHasAlpha ? "with alpha" : "no alpha");
  std::printf("layers: %zu records in %s\n", info.layers.size(),
              std::string(psdLayerSourceName(info.layerSource)).c_str());
  if (info.layers.empty()) return;
  std::printf("%5s  %-9s  %-5s  %7s  %-7s  %-4s  %8s %8s %8s %8s  %s\n", "#", "kind", "blend",
              "opacity", "visible", "clip", "left", "top", "right", "bottom",
              "name (top first, indented by group)");
  for (size_t k = info.layers.size(); k-- > 0;) {  // Photoshop's panel order: top first
    const PsdLayerInfo& l = info.layers[k];
    std::string indent(2 * l.groupPath.size(), ' ');
    std::printf("%5zu  %-9s  %-5s  %7u  %-7s  %-4s  %8d %8d %8d %8d  %s%s\n", l.index,
                std::string(psdLayerKindName(l.kind)).c_str(), fourCCString(l.blendKey).c_str(),
                unsigned(l.opacity), l.hidden ? "no" : "yes", l.clipped ? "yes" : "no",
                int(l.rect.left), int(l.rect.top), int(l.rect.right), int(l.rect.bottom),
                indent.c_str(), l.name.c_str());
  }
}

// Decodes every layer channel and the composite: finds damage inside pixel data (a PackBits
// row that does not unpack, a ZIP stream that fails its checksum) which the walk, checking
// sizes only, cannot see. One channel at a time, so memory stays at one plane.
Status verifyPixels(const PsdFile& file) {
  const PsdInfo& info = file.info();
  for (size_t i = 0; i < info.layers.size(); ++i) {
    for (size_t j = 0; j < info.layers[i].channels.size(); ++j) {
      Result<PsdPlane> plane = decodePsdLayerChannel(file, i, j);
      if (!plane.ok()) return plane.status();
    }
  }
  return decodePsdComposite(file).status();
}

}  // namespace

void addInspectCommand(CLI::App& app, CommandRun& run) {
  struct Options {
    std::string input;
    bool json = false;
    bool verify = false;
    std::string extract;
    std::string output;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("inspect", "list the layers, groups and modes of a PSD/PSB");
  cmd->add_option("file", o->input, "the .psd/.psb to read")->required();
  CLI::Option* json = cmd->add_flag("--json", o->json, "print JSON instead of a table");
  cmd->add_flag("--verify", o->verify,
                "also decode every channel and the composite (finds damaged pixel data)");
  CLI::Option* extract = cmd->add_option(
      "--extract", o->extract, "write this layer (name, group/child path, #index or 'composite')");
  extract->excludes(json);
  cmd->add_option("-o,--output", o->output, "image file for --extract (format by extension)")
      ->needs(extract);
  extract->needs(cmd->get_option("--output"));
  cmd->callback([o, &run] {
    run = [o] {
      Result<PsdFile> file = PsdFile::open(o->input);
      if (!file.ok()) return reportError(file.status());
      if (o->verify) {
        Status s = verifyPixels(file.value());
        if (!s.isOk()) return reportError(s);
      }
      if (!o->extract.empty()) {
        Status s = extractPsdLayer(file.value(), o->extract, o->output);
        return s.isOk() ? 0 : reportError(s);
      }
      if (o->json) {
        // Names come from files: replace invalid UTF-8 rather than throw.
        std::cout << documentJson(file.value().info())
                         .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
                  << "\n";
      } else {
        printTable(file.value().info());
      }
      return 0;
    };
  });
}

}  // namespace slabfarm::cli
