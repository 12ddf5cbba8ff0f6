// Layer selection by name/path and RGBA image output through OpenImageIO.
#include "slabfarm/layer_extract.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <memory>
#include <new>
#include <system_error>
#include <type_traits>
#include <vector>

namespace slabfarm {
namespace {

constexpr size_t kListedNames = 20;  // enough to spot the right one, short enough to read

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// OIIO messages may span lines; ours are one line.
std::string oneLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (char& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return s;
}

std::string listOf(const PsdInfo& info, const std::vector<size_t>& indices) {
  std::string out;
  for (size_t k = 0; k < indices.size() && k < kListedNames; ++k) {
    const PsdLayerInfo& layer = info.layers[indices[k]];
    out += (k ? ", " : "") + quoted(psdLayerPath(layer)) + " (#" + std::to_string(layer.index) + ")";
  }
  if (indices.size() > kListedNames)
    out += " and " + std::to_string(indices.size() - kListedNames) + " more";
  return out;
}

// How samples turn into output pixels.
struct PixelRules {
  bool unmatte = false;      // the composite: colour was stored blended over white
  bool premultiply = false;  // the output format holds associated alpha only (OpenEXR)
};

// Interleaved RGBA of one depth; T is uint8_t, uint16_t or float.
template <class T>
std::vector<T> interleave(const PsdPlane* colour[3], const PsdPlane* alpha, size_t count,
                          PixelRules rules) {
  const float maxValue = std::is_same_v<T, float> ? 1.0f : float(std::numeric_limits<T>::max());
  auto sample = [](const PsdPlane* p, size_t i) -> float {
    if constexpr (std::is_same_v<T, uint8_t>) return p->u8[i];
    else if constexpr (std::is_same_v<T, uint16_t>) return p->u16[i];
    else return p->f32[i];
  };
  std::vector<T> out(count * 4);
  for (size_t i = 0; i < count; ++i) {
    float a = alpha ? sample(alpha, i) : maxValue;
    float an = a / maxValue;
    for (int c = 0; c < 3; ++c) {
      float v = colour[c] ? sample(colour[c], i) : 0.0f;
      if (rules.unmatte) {  // stored = c * a + (1 - a) * max, in units of max
        v = an > 0 ? (v - (1.0f - an) * maxValue) / an : 0.0f;
      }
      if (rules.premultiply) v *= an;
      if constexpr (!std::is_same_v<T, float>) v = std::clamp(std::round(v), 0.0f, maxValue);
      out[i * 4 + size_t(c)] = T(v);
    }
    out[i * 4 + 3] = T(a);
  }
  return out;
}

// An image file being written: OIIO's writer for the name, and the pixel type it gets.
struct ImageTarget {
  std::unique_ptr<OIIO::ImageOutput> out;
  OIIO::TypeDesc fileType;  // what the file stores
  bool associatedAlpha = false;
};

Result<ImageTarget> openTarget(const std::filesystem::path& output, int depth) {
  using namespace OIIO;
  const std::string name = output.string();
  ImageTarget t;
  t.out = ImageOutput::create(name);
  if (!t.out) {
    std::string why = oneLine(OIIO::geterror());
    return Status::invalidArgument(name + ": no image format for this file name" +
                                   (why.empty() ? "" : " (" + why + ")"));
  }
  const std::string format = t.out->format_name();
  t.fileType = depth == 8 ? TypeDesc::UINT8 : depth == 16 ? TypeDesc::UINT16 : TypeDesc::FLOAT;
  // OIIO's PNG writer would narrow float to 8 bits; 16 keeps what PNG can hold.
  if (t.fileType == TypeDesc::FLOAT && format == "png") t.fileType = TypeDesc::UINT16;
  t.associatedAlpha = format == "openexr";  // EXR readers all assume premultiplied colour
  return t;
}

Status writeImage(ImageTarget& t, const std::filesystem::path& output, uint32_t width,
                  uint32_t height, OIIO::TypeDesc given, const void* pixels) {
  using namespace OIIO;
  const std::string name = output.string();
  // Same folder and extension (OIIO picks the format by it), hidden while incomplete.
  std::filesystem::path temp = output.parent_path() /
                               ("." + output.filename().string() + ".part" +
                                output.extension().string());
  ImageSpec spec(int(width), int(height), 4, t.fileType);
  spec.channelnames = {"R", "G", "B", "A"};
  spec.alpha_channel = 3;
  // Our samples are straight: tell writers that can store that (PNG, TIFF) to keep them so.
  if (!t.associatedAlpha) spec.attribute("oiio:UnassociatedAlpha", 1);
  bool ok = t.out->open(temp.string(), spec) && t.out->write_image(given, pixels) &&
            t.out->close();
  std::error_code ec;
  if (!ok) {
    std::string error = oneLine(t.out->geterror());
    std::filesystem::remove(temp, ec);
    return Status::ioError(name + ": " + (error.empty() ? "cannot write" : error));
  }
  std::filesystem::rename(temp, output, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    return Status::ioError(name + ": cannot rename into place: " + ec.message());
  }
  return Status();
}

// Colour planes by mode: RGB 0/1/2, grey 0 for all three.
Status colourPlanes(const PsdInfo& info, const std::vector<PsdPlane>& planes,
                    const PsdPlane* colour[3]) {
  if (info.colorMode != 3 && info.colorMode != 1 && info.colorMode != 0) {
    return Status::unsupported(info.source + ": cannot extract pixels of a " +
                               std::string(psdColorModeName(info.colorMode)) + " document");
  }
  int16_t ids[3] = {0, 1, 2};
  if (info.colorMode != 3) ids[1] = ids[2] = 0;
  for (int c = 0; c < 3; ++c) {
    colour[c] = nullptr;
    for (const PsdPlane& p : planes)
      if (p.channelId == ids[c]) colour[c] = &p;
  }
  return Status();
}

Status writePlanes(const PsdInfo& info, const std::vector<PsdPlane>& planes,
                   const PsdPlane* alpha, bool unmatte, uint32_t width, uint32_t height,
                   const std::filesystem::path& output) {
  const PsdPlane* colour[3];
  Status s = colourPlanes(info, planes, colour);
  if (!s.isOk()) return s;
  int depth = info.depth == 1 ? 8 : info.depth;
  Result<ImageTarget> target = openTarget(output, depth);
  if (!target.ok()) return target.status();
  PixelRules rules{.unmatte = unmatte, .premultiply = target.value().associatedAlpha};
  size_t count = size_t(width) * height;
  if (depth == 8) {
    auto rgba = interleave<uint8_t>(colour, alpha, count, rules);
    return writeImage(target.value(), output, width, height, OIIO::TypeDesc::UINT8, rgba.data());
  }
  if (depth == 16) {
    auto rgba = interleave<uint16_t>(colour, alpha, count, rules);
    return writeImage(target.value(), output, width, height, OIIO::TypeDesc::UINT16, rgba.data());
  }
  auto rgba = interleave<float>(colour, alpha, count, rules);
  return writeImage(target.value(), output, width, height, OIIO::TypeDesc::FLOAT, rgba.data());
}

Status extractComposite(const PsdFile& file, const std::filesystem::path& output) {
  const PsdInfo& info = file.info();
  Result<std::vector<PsdPlane>> planes = decodePsdComposite(file);
  if (!planes.ok()) return planes.status();
  size_t colourCount = info.colorMode == 3 ? 3 : 1;
  const PsdPlane* alpha = nullptr;
  if (info.compositeHasAlpha && planes.value().size() > colourCount) {
    alpha = &planes.value()[colourCount];
  }
  return writePlanes(info, planes.value(), alpha, alpha != nullptr, info.width, info.height, output);
}

}  // namespace

std::string psdLayerPath(const PsdLayerInfo& layer) {
  std::string path;
  for (const std::string& g : layer.groupPath) path += g + "/";
  return path + layer.name;
}

Result<size_t> findPsdLayer(const PsdInfo& info, std::string_view selector) {
  std::vector<size_t> all, byPath, byName;
  for (const PsdLayerInfo& layer : info.layers) {
    if (layer.kind == PsdLayerKind::kGroupEnd) continue;
    all.push_back(layer.index);
    if (psdLayerPath(layer) == selector) byPath.push_back(layer.index);
    if (layer.name == selector) byName.push_back(layer.index);
  }
  if (selector.size() > 1 && selector[0] == '#') {
    size_t index = 0;
    auto [end, ec] = std::from_chars(selector.data() + 1, selector.data() + selector.size(), index);
    if (ec == std::errc() && end == selector.data() + selector.size() &&
        index < info.layers.size() && info.layers[index].kind != PsdLayerKind::kGroupEnd) {
      return index;
    }
  }
  const std::vector<size_t>& hits = byPath.empty() ? byName : byPath;
  if (hits.size() == 1) return hits[0];
  std::string wanted = quoted(std::string(selector));
  if (hits.size() > 1) {
    return Status::invalidArgument(info.source + ": layer name " + wanted + " is ambiguous: " +
                                   listOf(info, hits) + "; give the group path or #index");
  }
  if (all.empty()) {
    return Status::invalidArgument(info.source + ": no layer " + wanted +
                                   ": the file has no layers (only 'composite')");
  }
  return Status::invalidArgument(info.source + ": no layer " + wanted + "; layers are " +
                                 listOf(info, all) + ", or 'composite'");
}

Status extractPsdLayer(const PsdFile& file, std::string_view selector,
                       const std::filesystem::path& output) {
  const PsdInfo& info = file.info();
  try {
    if (selector == kCompositeLayerName) return extractComposite(file, output);
    Result<size_t> found = findPsdLayer(info, selector);
    if (!found.ok()) return found.status();
    const PsdLayerInfo& layer = info.layers[found.value()];
    std::string label = info.source + ": layer " + quoted(psdLayerPath(layer));
    if (layer.kind == PsdLayerKind::kGroup) return Status::invalidArgument(label + " is a group");
    if (layer.kind != PsdLayerKind::kPixel) return Status::invalidArgument(label + " has no pixels");
    // Only the colour and alpha channels: masks are not part of the layer's own pixels.
    std::vector<PsdPlane> planes;
    const PsdPlane* alpha = nullptr;
    for (size_t j = 0; j < layer.channels.size(); ++j) {
      if (layer.channels[j].id < -1 || layer.channels[j].id > 2) continue;
      Result<PsdPlane> plane = decodePsdLayerChannel(file, layer.index, j);
      if (!plane.ok()) return plane.status();
      planes.push_back(std::move(plane).value());
    }
    for (const PsdPlane& p : planes)
      if (p.channelId == -1) alpha = &p;
    return writePlanes(info, planes, alpha, false, uint32_t(layer.rect.width()),
                       uint32_t(layer.rect.height()), output);
  } catch (const std::bad_alloc&) {
    return Status::ioError(info.source + ": out of memory extracting " + std::string(selector));
  }
}

}  // namespace slabfarm
