// The PSD/PSB walk: header, colour-mode data, image resources, layer-and-mask section
// (layer info, global mask, global tagged blocks incl. Lr16/Lr32) and the composite
// (docs/psd-format.md §1-§5); plus PsdFile, which maps the file for the walk and decoding.
#include "slabfarm/psd_reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

#include "psd_byte_cursor.h"
#include "psd_channel_decode.h"
#include "psd_layer_records.h"
#include "slabfarm/blend_mode.h"

namespace slabfarm {
namespace {

constexpr uint32_t kMaxPsdSide = 30000, kMaxPsbSide = 300000;

bool parseHeader(PsdByteCursor& c, PsdInfo& info) {
  PsdParseContext ctx(c.state(), "header");
  if (c.ok() && c.remaining() < 26) return c.fail("file is shorter than the 26-byte header");
  if (c.u32() != fourCC("8BPS")) return c.failAt(0, "signature is not 8BPS: not a PSD/PSB file");
  info.version = c.u16();
  if (info.version != 1 && info.version != 2) {
    return c.failAt(4, "version " + std::to_string(info.version) + " is neither 1 (PSD) nor 2 (PSB)");
  }
  c.skip(6, "reserved");
  info.channels = c.u16();
  if (info.channels < 1 || info.channels > 56) {
    return c.failAt(12, "channel count " + std::to_string(info.channels) + " is not 1..56");
  }
  info.height = c.u32();
  info.width = c.u32();
  uint32_t maxSide = info.psb() ? kMaxPsbSide : kMaxPsdSide;
  if (info.height < 1 || info.height > maxSide || info.width < 1 || info.width > maxSide) {
    return c.failAt(14, "size " + std::to_string(info.width) + " x " + std::to_string(info.height) +
                            " is outside 1.." + std::to_string(maxSide));
  }
  info.depth = c.u16();
  if (info.depth != 1 && info.depth != 8 && info.depth != 16 && info.depth != 32) {
    return c.failAt(22, "depth " + std::to_string(info.depth) + " is not 1, 8, 16 or 32");
  }
  info.colorMode = c.u16();
  if (psdColorModeName(info.colorMode) == "unknown") {
    return c.failAt(24, "colour mode " + std::to_string(info.colorMode) + " is unknown");
  }
  return c.ok();
}

// Global tagged blocks: 'Lr16'/'Lr32'/'Layr' hold a layer-info body; the rest is skipped.
void parseGlobalBlocks(PsdByteCursor& c, const PsdInfo& info, PsdLayerSource* source,
                       PsdLayerInfoBody* body) {
  while (c.ok() && c.remaining() >= 12) {
    uint64_t at = c.offset();
    uint32_t sig = c.u32();
    if (sig != fourCC("8BIM") && sig != fourCC("8B64")) {
      c.failAt(at, "global tagged block signature '" + fourCCString(sig) + "' is not 8BIM");
      return;
    }
    uint32_t key = c.u32();
    bool layers = key == fourCC("Lr16") || key == fourCC("Lr32") || key == fourCC("Layr");
    bool wide = layers || key == fourCC("LMsk") || key == fourCC("Mt16") ||
                key == fourCC("Mt32") || key == fourCC("Mtrn") || key == fourCC("Alph") ||
                key == fourCC("FMsk") || key == fourCC("lnk2") || key == fourCC("FEid") ||
                key == fourCC("FXid") || key == fourCC("PxSD");
    PsdParseContext ctx(c.state(), "global block '" + fourCCString(key) + "'");
    PsdByteCursor data = c.lengthWindow(info.psb() && wide, "block length");
    c.skipUpTo((4 - (data.end() - data.offset()) % 4) % 4);  // these blocks pad to 4
    if (layers && *source == PsdLayerSource::kNone && data.remaining() > 0) {
      PsdLayerInfoBody found;
      if (!parsePsdLayerInfoBody(data, info.psb(), info.depth, found)) return;
      if (!found.layers.empty()) {
        *source = key == fourCC("Lr16")   ? PsdLayerSource::kLr16
                  : key == fourCC("Lr32") ? PsdLayerSource::kLr32
                                          : PsdLayerSource::kLayr;
        *body = std::move(found);
      }
    }
  }
}

void parseLayerAndMask(PsdByteCursor& c, PsdInfo& info) {
  PsdParseContext ctx(c.state(), "layer and mask section");
  PsdByteCursor section = c.lengthWindow(info.psb(), "section length");
  if (!c.ok() || section.remaining() == 0) return;
  PsdLayerInfoBody body;
  PsdLayerSource source = PsdLayerSource::kNone;
  {
    PsdParseContext lctx(c.state(), "layer info");
    PsdByteCursor layerInfo = section.lengthWindow(info.psb(), "layer info length");
    if (layerInfo.remaining() > 0 && parsePsdLayerInfoBody(layerInfo, info.psb(), info.depth, body) &&
        !body.layers.empty()) {
      source = PsdLayerSource::kLayerInfo;
    }
  }
  if (!c.ok()) return;
  // Global layer mask info, unless a tagged block follows at once (psd-tools does the same).
  if (section.remaining() >= 4) {
    PsdByteCursor probe = section;
    uint32_t marker = probe.u32();
    if (marker != fourCC("8BIM") && marker != fourCC("8B64")) {
      PsdParseContext gctx(c.state(), "global layer mask info");
      section.lengthWindow(false, "length");
    }
  }
  parseGlobalBlocks(section, info, &source, &body);
  if (!c.ok()) return;
  buildPsdLayerTree(body.layers);
  info.layers = std::move(body.layers);
  info.layerSource = source;
  info.compositeHasAlpha = source != PsdLayerSource::kNone && body.negativeCount;
}

void parseComposite(PsdByteCursor& c, PsdInfo& info) {
  PsdParseContext ctx(c.state(), "composite image");
  info.compositeOffset = c.offset();
  info.compositeCompression = c.u16("compression");
  if (!c.ok()) return;
  if (info.compositeCompression > kPsdZipPrediction) {
    c.failAt(info.compositeOffset,
             "compression " + std::to_string(info.compositeCompression) + " is not 0..3");
    return;
  }
  // The merged image is laid out as one plane of channels x height rows (RLE counts first).
  checkPsdChannelPayload(c, info.compositeCompression, info.width,
                         uint64_t(info.height) * info.channels, info.depth, info.psb());
}

}  // namespace

std::string_view psdLayerKindName(PsdLayerKind kind) {
  switch (kind) {
    case PsdLayerKind::kPixel: return "pixel";
    case PsdLayerKind::kEmpty: return "empty";
    case PsdLayerKind::kGroup: return "group";
    case PsdLayerKind::kGroupEnd: return "group-end";
  }
  return "unknown";
}

std::string_view psdLayerSourceName(PsdLayerSource source) {
  switch (source) {
    case PsdLayerSource::kNone: return "none";
    case PsdLayerSource::kLayerInfo: return "layer-info";
    case PsdLayerSource::kLr16: return "Lr16";
    case PsdLayerSource::kLr32: return "Lr32";
    case PsdLayerSource::kLayr: return "Layr";
  }
  return "unknown";
}

std::string_view psdCompressionName(uint16_t code) {
  static constexpr std::string_view kNames[] = {"raw", "rle", "zip", "zip-prediction"};
  return code < 4 ? kNames[code] : "unknown";
}

std::string_view psdColorModeName(uint16_t mode) {
  static constexpr std::string_view kNames[] = {"bitmap",  "grey",    "indexed", "RGB", "CMYK",
                                                "unknown", "unknown", "multichannel",
                                                "duotone", "Lab"};
  return mode < 10 ? kNames[mode] : "unknown";
}

Result<PsdInfo> parsePsd(std::span<const uint8_t> bytes, const std::string& source) {
  try {
    PsdParseState state(source);
    PsdByteCursor c(bytes, 0, bytes.size(), state);
    PsdInfo info;
    info.source = source;
    info.fileSize = bytes.size();
    if (parseHeader(c, info)) {
      {
        PsdParseContext ctx(state, "colour mode data");
        c.lengthWindow(false, "length");
      }
      {
        PsdParseContext ctx(state, "image resources");
        c.lengthWindow(false, "length");
      }
      parseLayerAndMask(c, info);
      if (c.ok()) parseComposite(c, info);
    }
    if (!state.ok()) return state.status();
    return info;
  } catch (const std::bad_alloc&) {
    return Status::corrupt(source + ": out of memory while reading the layer records");
  }
}

struct PsdFile::Storage {
  std::vector<uint8_t> buffer;
  void* map = nullptr;
  size_t mapSize = 0;
  ~Storage() {
    if (map) munmap(map, mapSize);
  }
  std::span<const uint8_t> bytes() const {
    if (map) return {static_cast<const uint8_t*>(map), mapSize};
    return buffer;
  }
};

PsdFile::PsdFile(std::unique_ptr<Storage> storage, PsdInfo info)
    : storage_(std::move(storage)), info_(std::move(info)) {}
PsdFile::PsdFile(PsdFile&&) noexcept = default;
PsdFile& PsdFile::operator=(PsdFile&&) noexcept = default;
PsdFile::~PsdFile() = default;

std::span<const uint8_t> PsdFile::bytes() const { return storage_->bytes(); }

Result<PsdFile> PsdFile::open(const std::filesystem::path& path) {
  const std::string name = path.string();
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::ioError(name + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    int err = errno;
    ::close(fd);
    return Status::ioError(name + ": not a regular file" +
                           (err ? std::string(": ") + std::strerror(err) : ""));
  }
  auto storage = std::make_unique<Storage>();
  if (st.st_size > 0) {
    void* map = mmap(nullptr, size_t(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
    if (map == MAP_FAILED) {
      int err = errno;
      ::close(fd);
      return Status::ioError(name + ": cannot map: " + std::strerror(err));
    }
    storage->map = map;
    storage->mapSize = size_t(st.st_size);
  }
  ::close(fd);  // the map keeps the file
  Result<PsdInfo> info = parsePsd(storage->bytes(), name);
  if (!info.ok()) return info.status();
  return PsdFile(std::move(storage), std::move(info).value());
}

Result<PsdFile> PsdFile::fromBytes(std::vector<uint8_t> bytes, const std::string& source) {
  auto storage = std::make_unique<Storage>();
  storage->buffer = std::move(bytes);
  Result<PsdInfo> info = parsePsd(storage->bytes(), source);
  if (!info.ok()) return info.status();
  return PsdFile(std::move(storage), std::move(info).value());
}

}  // namespace slabfarm
