// The PSD/PSB reader and layer extraction: hand-built files (every compression incl. ZIP
// made with zlib here, depth, PSD and PSB lengths, the Lr16 layout, groups), the writer's
// files read back (planes and pre-encoded rows), layer lookup, --extract's pixel rules, and
// robustness: every truncation (sampled on large files) and thousands of seeded corruptions
// give OK or a one-line error naming an offset, with every allocation bounded by the input.
#include "slabfarm/psd_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <optional>
#include <random>

#include "slabfarm/blend_mode.h"
#include "slabfarm/layer_extract.h"
#include "slabfarm/psd_row_codec.h"
#include "slabfarm/psd_writer.h"

// The largest single heap request made on this thread while tracking is on: the robustness
// tests use it to prove no buffer is sized from an unchecked field of a damaged file.
namespace {
thread_local bool tTrackAllocations = false;
thread_local size_t tLargestAllocation = 0;
}  // namespace

#ifdef __SANITIZE_THREAD__
// Under ThreadSanitizer (make tsan) the sanitizer's malloc hook sees the same requests: a
// replaced global operator new would send every library's allocations through this binary,
// where TSAN no longer tells them from ours (tests/tsan.supp).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void*, size_t),
                                                         void (*)(const volatile void*));
namespace {
void trackAllocation(const volatile void*, size_t n) {
  if (tTrackAllocations && n > tLargestAllocation) tLargestAllocation = n;
}
void ignoreFree(const volatile void*) {}
[[maybe_unused]] const int kAllocationHook = __sanitizer_install_malloc_and_free_hooks(trackAllocation, ignoreFree);
}  // namespace
#else
namespace {
// Out of line, so GCC does not pair the free() with a new-expression it sees inlined
// (-Wmismatched-new-delete): new below allocates with malloc, so free is the match.
[[gnu::noinline]] void releaseHeap(void* p) noexcept { std::free(p); }
}  // namespace

void* operator new(std::size_t n) {
  if (tTrackAllocations && n > tLargestAllocation) tLargestAllocation = n;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { releaseHeap(p); }
void operator delete(void* p, std::size_t) noexcept { releaseHeap(p); }
#endif

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

// ---- A byte builder for PSD files ---------------------------------------------------------

class Bytes {
 public:
  void u8(uint64_t v) { b_.push_back(uint8_t(v)); }
  void u16(uint64_t v) { be(v, 2); }
  void u32(uint64_t v) { be(v, 4); }
  void u64(uint64_t v) { be(v, 8); }
  void len(uint64_t v, bool wide) { be(v, wide ? 8 : 4); }
  void tag(const char (&s)[5]) { u32(fourCC(s)); }
  void append(const std::vector<uint8_t>& v) { b_.insert(b_.end(), v.begin(), v.end()); }
  // Zero bytes until the bytes since `from` are a multiple of `multiple`.
  void pad(size_t from, size_t multiple) { while ((b_.size() - from) % multiple) u8(0); }
  // Writes a length placeholder; finish() fills in the bytes written since.
  size_t begin(bool wide) { size_t at = b_.size(); len(0, wide); return at; }
  void finish(size_t at, bool wide) {
    uint64_t n = b_.size() - at - (wide ? 8 : 4);
    for (int i = 0; i < (wide ? 8 : 4); ++i) b_[at + size_t(i)] = uint8_t(n >> (8 * ((wide ? 7 : 3) - i)));
  }
  size_t size() const { return b_.size(); }
  std::vector<uint8_t> take() { return std::move(b_); }

 private:
  void be(uint64_t v, int n) { for (int i = n - 1; i >= 0; --i) b_.push_back(uint8_t(v >> (8 * i))); }
  std::vector<uint8_t> b_;
};

// Big-endian bytes of a test plane: sample i has value f(i), by depth.
std::vector<uint8_t> planeBytes(size_t count, int depth, uint32_t seed) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i < count; ++i) {
    uint32_t v = uint32_t(i * 7 + seed * 13 + (i % 5 == 0 ? 0 : i / 3));
    if (depth == 8) out.push_back(uint8_t(v));
    if (depth == 16) { out.push_back(uint8_t(v >> 3)); out.push_back(uint8_t(v * 41)); }
    if (depth == 32) {
      uint32_t bits = std::bit_cast<uint32_t>(float(v % 1000) / 999.0f);
      for (int k = 3; k >= 0; --k) out.push_back(uint8_t(bits >> (8 * k)));
    }
  }
  return out;
}

std::vector<uint8_t> zlibOf(const std::vector<uint8_t>& raw) {
  uLongf n = compressBound(uLong(raw.size()));
  std::vector<uint8_t> out(n);
  EXPECT_EQ(compress(out.data(), &n, raw.data(), uLong(raw.size())), Z_OK);
  out.resize(n);
  return out;
}

// psd.md §4 prediction, the encoding direction.
std::vector<uint8_t> predict(std::vector<uint8_t> b, size_t width, size_t rows, int depth) {
  for (size_t r = 0; r < rows; ++r) {
    if (depth == 8) {
      uint8_t* row = b.data() + r * width;
      for (size_t x = width; x-- > 1;) row[x] = uint8_t(row[x] - row[x - 1]);
    } else if (depth == 16) {
      uint8_t* row = b.data() + r * width * 2;
      for (size_t x = width; x-- > 1;) {
        uint16_t d = uint16_t(((row[2 * x] << 8) | row[2 * x + 1]) - ((row[2 * x - 2] << 8) | row[2 * x - 1]));
        row[2 * x] = uint8_t(d >> 8);
        row[2 * x + 1] = uint8_t(d);
      }
    } else {
      uint8_t* row = b.data() + r * width * 4;
      std::vector<uint8_t> split(width * 4);
      for (size_t x = 0; x < width; ++x)
        for (size_t k = 0; k < 4; ++k) split[k * width + x] = row[x * 4 + k];
      for (size_t i = width * 4; i-- > 1;) split[i] = uint8_t(split[i] - split[i - 1]);
      std::memcpy(row, split.data(), split.size());
    }
  }
  return b;
}

// Ways to spoil a ZIP channel while its lengths stay consistent, so only inflating sees it.
enum class ZipDamage {
  kNone,
  kNoChecksum,  // the stream loses its 4-byte Adler-32 trailer: every pixel byte is there
  kShortPlane,  // a complete stream of one row less than the plane
  kFlippedByte, // one bit flipped inside the deflate data
};

// Encodes rows x width samples of big-endian bytes the way the file stores them.
void encodeChannel(Bytes& out, const std::vector<uint8_t>& be, size_t width, size_t rows,
                   int depth, uint16_t compression, bool psb, ZipDamage damage = ZipDamage::kNone) {
  size_t rowBytes = width * size_t(depth / 8);
  if (compression == 0) out.append(be);
  if (compression == 1) {
    std::vector<uint8_t> packed;
    std::vector<size_t> counts;
    for (size_t r = 0; r < rows; ++r) counts.push_back(packBits(be.data() + r * rowBytes, rowBytes, packed));
    for (size_t c : counts) psb ? out.u32(c) : out.u16(c);
    out.append(packed);
  }
  if (compression < 2) return;
  std::vector<uint8_t> plane = compression == 3 ? predict(be, width, rows, depth) : be;
  if (damage == ZipDamage::kShortPlane) plane.resize(plane.size() - rowBytes);
  std::vector<uint8_t> z = zlibOf(plane);
  if (damage == ZipDamage::kNoChecksum) z.resize(z.size() - 4);
  if (damage == ZipDamage::kFlippedByte) z[z.size() / 2] ^= 0x10;
  out.append(z);
}

struct TLayer {
  std::string name;
  std::optional<std::u16string> luni = {};
  PixelRect rect = {};
  uint32_t blend = fourCC("norm");
  uint8_t opacity = 255, flags = 0x08, clipping = 0;
  int lsct = -1;
  uint32_t lsctKey = 0;
  uint32_t lyid = 0;
  uint16_t compression = 1;
  std::vector<int16_t> ids = {-1, 0, 1, 2};
  ZipDamage zipDamage = ZipDamage::kNone;  // applied to the first colour channel (id 0)
};

struct TDoc {
  uint16_t version = 1;
  uint32_t width = 6, height = 5;
  uint16_t depth = 8, channels = 4, mode = 3;
  bool negative = true;
  bool lr16 = false;  // layers in a global 'Lr16' block behind an empty layer info
  std::vector<TLayer> layers;
  uint16_t compositeCompression = 1;
};

std::vector<uint8_t> layerPlane(const TDoc& d, size_t layer, int16_t id) {
  const PixelRect& r = d.layers[layer].rect;
  return planeBytes(size_t(r.width() * r.height()), d.depth, uint32_t(layer * 10 + size_t(id + 1)));
}
std::vector<uint8_t> compositePlane(const TDoc& d, size_t c) {
  return planeBytes(size_t(d.width) * d.height, d.depth, uint32_t(100 + c));
}

void writeLayerBody(Bytes& b, const TDoc& d) {
  const bool psb = d.version == 2;
  int count = int(d.layers.size());
  b.u16(uint16_t(d.negative ? -count : count));
  std::vector<std::vector<std::vector<uint8_t>>> data(d.layers.size());
  for (size_t i = 0; i < d.layers.size(); ++i) {
    const TLayer& l = d.layers[i];
    b.u32(uint32_t(l.rect.top)); b.u32(uint32_t(l.rect.left));
    b.u32(uint32_t(l.rect.bottom)); b.u32(uint32_t(l.rect.right));
    b.u16(l.ids.size());
    for (int16_t id : l.ids) {
      Bytes ch;
      ch.u16(l.compression);
      if (!l.rect.empty())
        encodeChannel(ch, layerPlane(d, i, id), size_t(l.rect.width()), size_t(l.rect.height()),
                      d.depth, l.compression, psb, id == 0 ? l.zipDamage : ZipDamage::kNone);
      data[i].push_back(ch.take());
      b.u16(uint16_t(id));
      b.len(data[i].back().size(), psb);
    }
    b.tag("8BIM"); b.u32(l.blend); b.u8(l.opacity); b.u8(l.clipping); b.u8(l.flags); b.u8(0);
    size_t extra = b.begin(false);
    b.u32(0);  // no mask
    b.u32(0);  // no blending ranges
    size_t name = b.size();
    b.u8(l.name.size());
    for (char c : l.name) b.u8(uint8_t(c));
    b.pad(name, 4);
    if (l.luni) {
      b.tag("8BIM"); b.tag("luni");
      size_t at = b.begin(false);
      b.u32(l.luni->size());
      for (char16_t u : *l.luni) b.u16(u);
      b.pad(at + 4, 4);
      b.finish(at, false);
    }
    if (l.lsct >= 0) {
      b.tag("8BIM"); b.tag("lsct");
      size_t at = b.begin(false);
      b.u32(uint32_t(l.lsct));
      if (l.lsctKey) { b.tag("8BIM"); b.u32(l.lsctKey); }
      b.finish(at, false);
    }
    if (l.lyid) { b.tag("8BIM"); b.tag("lyid"); b.u32(4); b.u32(l.lyid); }
    b.finish(extra, false);
  }
  for (auto& channels : data)
    for (auto& ch : channels) b.append(ch);
}

std::vector<uint8_t> buildPsd(const TDoc& d) {
  const bool psb = d.version == 2;
  Bytes b;
  b.tag("8BPS"); b.u16(d.version); b.u32(0); b.u16(0);
  b.u16(d.channels); b.u32(d.height); b.u32(d.width); b.u16(d.depth); b.u16(d.mode);
  b.u32(0);  // colour-mode data
  b.u32(0);  // image resources
  size_t section = b.begin(psb);
  size_t info = b.begin(psb);
  if (!d.lr16 && !d.layers.empty()) { writeLayerBody(b, d); b.pad(info + (psb ? 8 : 4), 4); }
  b.finish(info, psb);
  b.u32(0);  // global layer mask info
  if (d.lr16) {
    b.tag("8BIM"); b.tag("Lr16");
    size_t at = b.begin(psb);  // an 8-byte key in PSB
    writeLayerBody(b, d);
    b.pad(at + (psb ? 8 : 4), 4);
    b.finish(at, psb);
  }
  b.finish(section, psb);
  b.u16(d.compositeCompression);
  std::vector<uint8_t> all;
  for (size_t c = 0; c < d.channels; ++c) {
    auto p = compositePlane(d, c);
    all.insert(all.end(), p.begin(), p.end());
  }
  encodeChannel(b, all, d.width, size_t(d.height) * d.channels, d.depth, d.compositeCompression, psb);
  return b.take();
}

// Big-endian sample bytes to native ones, for the writer's plane inputs.
std::vector<uint8_t> nativeOf(std::vector<uint8_t> b, int depth) {
  if (std::endian::native == std::endian::big) return b;
  for (size_t i = 0; i + 1 < b.size(); i += size_t(depth / 8)) std::reverse(b.begin() + ptrdiff_t(i), b.begin() + ptrdiff_t(i) + depth / 8);
  return b;
}

// Native expected values of a big-endian plane, compared with a decoded PsdPlane.
void expectPlane(const PsdPlane& p, const std::vector<uint8_t>& be, int depth) {
  size_t n = p.width() * p.height();
  ASSERT_EQ(p.depth, depth);
  for (size_t i = 0; i < n; ++i) {
    if (depth == 8) {
      ASSERT_EQ(p.u8[i], be[i]) << i;
    } else if (depth == 16) {
      ASSERT_EQ(p.u16[i], uint16_t((be[2 * i] << 8) | be[2 * i + 1])) << i;
    } else {
      uint32_t v = (uint32_t(be[4 * i]) << 24) | (uint32_t(be[4 * i + 1]) << 16) |
                   (uint32_t(be[4 * i + 2]) << 8) | be[4 * i + 3];
      ASSERT_EQ(std::bit_cast<uint32_t>(p.f32[i]), v) << i;
    }
  }
}

TDoc groupedDoc() {
  TDoc d;
  d.layers = {
      {.name = "base", .rect = {0, 0, 6, 5}, .lyid = 7},
      {.name = "</Layer group>", .lsct = 3},
      {.name = "inner end", .lsct = 3},
      {.name = "deep", .rect = {1, 1, 4, 3}, .blend = fourCC("mul "), .compression = 3},
      {.name = "inner", .lsct = 2, .lsctKey = fourCC("scrn")},
      {.name = "glow", .luni = u"gl\u00f6w \u6f22", .rect = {-2, 3, 2, 9}, .opacity = 128,
       .clipping = 1, .compression = 2},
      {.name = "outer", .rect = {}, .flags = 0x18, .lsct = 1, .lsctKey = fourCC("pass")},
      {.name = "top", .rect = {2, 2, 3, 3}, .flags = 0x0A, .compression = 0},
      {.name = "nothing"},
  };
  return d;
}

Result<PsdFile> open(const TDoc& d, const std::string& name = "x.psd") {
  return PsdFile::fromBytes(buildPsd(d), name);
}

// ---- Structure ----------------------------------------------------------------------------

TEST(PsdReaderTest, ReadsHeaderRecordsAndTree) {
  Result<PsdFile> f = open(groupedDoc());
  ASSERT_TRUE(f.ok()) << f.status().message();
  const PsdInfo& info = f.value().info();
  EXPECT_EQ(info.version, 1);
  EXPECT_EQ(info.width, 6u);
  EXPECT_EQ(info.height, 5u);
  EXPECT_EQ(info.depth, 8);
  EXPECT_EQ(info.channels, 4);
  EXPECT_EQ(info.colorMode, 3);
  EXPECT_TRUE(info.compositeHasAlpha);
  EXPECT_EQ(info.compositeCompression, 1);
  EXPECT_EQ(info.layerSource, PsdLayerSource::kLayerInfo);
  ASSERT_EQ(info.layers.size(), 9u);
  const auto& L = info.layers;
  EXPECT_EQ(L[0].layerId, 7u);
  EXPECT_EQ(L[5].name, "gl\u00f6w \u6f22");  // 'luni' wins over the Pascal name
  EXPECT_EQ(L[5].pascalName, "glow");
  EXPECT_EQ(L[5].opacity, 128);
  EXPECT_TRUE(L[5].clipped);
  EXPECT_EQ(L[5].rect.left, -2);  // rectangles may leave the canvas
  EXPECT_EQ(L[5].rect.bottom, 9);
  EXPECT_TRUE(L[7].hidden);
  EXPECT_EQ(L[3].blendKey, fourCC("mul "));
  EXPECT_EQ(L[6].blendKey, kBlendPassThrough);  // from 'lsct', the record says 'norm'
  EXPECT_EQ(L[6].recordBlendKey, kBlendNormal);
  EXPECT_EQ(L[4].blendKey, fourCC("scrn"));
  EXPECT_EQ(L[6].kind, PsdLayerKind::kGroup);
  EXPECT_EQ(L[4].kind, PsdLayerKind::kGroup);
  EXPECT_EQ(L[1].kind, PsdLayerKind::kGroupEnd);
  EXPECT_EQ(L[8].kind, PsdLayerKind::kEmpty);
  EXPECT_EQ(L[3].kind, PsdLayerKind::kPixel);
  EXPECT_EQ(L[3].groupPath, (std::vector<std::string>{"outer", "inner"}));
  EXPECT_EQ(L[3].parent, 4);
  EXPECT_EQ(L[5].groupPath, std::vector<std::string>{"outer"});
  EXPECT_EQ(L[4].parent, 6);
  EXPECT_TRUE(L[0].groupPath.empty());
  EXPECT_TRUE(L[7].groupPath.empty());
  EXPECT_EQ(psdLayerPath(L[3]), "outer/inner/deep");
  ASSERT_EQ(L[3].channels.size(), 4u);
  EXPECT_EQ(L[3].channels[1].id, 0);
  EXPECT_EQ(L[3].channels[1].compression, 3);
}

// layer_extract.h: a full group path wins over a bare name, so a top-level "deep" is
// reachable as "deep" beside "outer/inner/deep"; only equal paths or, failing a path, equal
// bare names are ambiguous.
TEST(PsdReaderTest, FindsLayersByPathNameAndIndex) {
  TDoc d = groupedDoc();
  d.layers.push_back({.name = "deep", .rect = {0, 0, 1, 1}});  // #9, top level
  d.layers.push_back({.name = "top", .rect = {0, 0, 1, 1}});   // #10, same path as #7
  Result<PsdFile> f = open(d);
  ASSERT_TRUE(f.ok()) << f.status().message();
  const PsdInfo& info = f.value().info();
  EXPECT_EQ(findPsdLayer(info, "outer/inner/deep").value(), 3u);
  EXPECT_EQ(findPsdLayer(info, "deep").value(), 9u);
  EXPECT_EQ(findPsdLayer(info, "inner").value(), 4u);  // a bare name when no path matches
  EXPECT_EQ(findPsdLayer(info, "outer/gl\u00f6w \u6f22").value(), 5u);  // 'luni' names
  EXPECT_EQ(findPsdLayer(info, "#9").value(), 9u);
  EXPECT_EQ(findPsdLayer(info, "#0").value(), 0u);

  Status same = findPsdLayer(info, "top").status();
  EXPECT_EQ(same.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(same.message(), "x.psd: layer name 'top' is ambiguous: 'top' (#7), 'top' (#10); "
                            "give the group path or #index");
  for (const char* bad : {"#1", "#2", "#11", "#x", "#", "#-1", "nope", "outer/deep"}) {
    Status s = findPsdLayer(info, bad).status();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << bad;
  }
  std::string missing = findPsdLayer(info, "nope").status().message();
  EXPECT_NE(missing.find("'outer/gl\u00f6w \u6f22' (#5)"), std::string::npos) << missing;
  EXPECT_EQ(missing.find("</Layer group>"), std::string::npos) << missing;  // dividers hidden
  EXPECT_NE(missing.find("or 'composite'"), std::string::npos) << missing;

  // The same bare name in two groups, neither a full path: ambiguous, the paths resolve it.
  TDoc g;
  g.layers = {{.name = "</Layer group>", .lsct = 3}, {.name = "x", .rect = {0, 0, 1, 1}},
              {.name = "g1", .lsct = 1},           {.name = "</Layer group>", .lsct = 3},
              {.name = "x", .rect = {0, 0, 1, 1}}, {.name = "g2", .lsct = 1}};
  Result<PsdFile> gf = open(g);
  ASSERT_TRUE(gf.ok()) << gf.status().message();
  EXPECT_NE(findPsdLayer(gf.value().info(), "x").status().message().find(
                "ambiguous: 'g1/x' (#1), 'g2/x' (#4)"),
            std::string::npos)
      << findPsdLayer(gf.value().info(), "x").status().message();
  EXPECT_EQ(findPsdLayer(gf.value().info(), "g1/x").value(), 1u);
  EXPECT_EQ(findPsdLayer(gf.value().info(), "g2").value(), 5u);

  TDoc none;
  Result<PsdFile> nf = open(none);
  ASSERT_TRUE(nf.ok()) << nf.status().message();
  EXPECT_NE(findPsdLayer(nf.value().info(), "a").status().message().find("has no layers"),
            std::string::npos);
}

TEST(PsdReaderTest, DecodesEveryCompressionDepthAndVersion) {
  for (uint16_t version : {1, 2})
    for (uint16_t depth : {8, 16, 32})
      for (uint16_t comp : {0, 1, 2, 3}) {
        SCOPED_TRACE("version " + std::to_string(version) + " depth " + std::to_string(depth) +
                     " compression " + std::to_string(comp));
        TDoc d;
        d.version = version;
        d.depth = depth;
        d.width = 37;  // odd widths catch row-stride mistakes
        d.height = 9;
        d.compositeCompression = comp;
        d.layers = {{.name = "a", .rect = {3, -4, 10, 29}, .compression = comp},
                    {.name = "b", .rect = {0, 0, 37, 9}, .compression = comp}};
        Result<PsdFile> f = open(d);
        ASSERT_TRUE(f.ok()) << f.status().message();
        for (size_t i = 0; i < 2; ++i) {
          Result<std::vector<PsdPlane>> planes = decodePsdLayer(f.value(), i);
          ASSERT_TRUE(planes.ok()) << planes.status().message();
          ASSERT_EQ(planes.value().size(), 4u);
          for (const PsdPlane& p : planes.value()) expectPlane(p, layerPlane(d, i, p.channelId), depth);
        }
        Result<std::vector<PsdPlane>> comp0 = decodePsdComposite(f.value());
        ASSERT_TRUE(comp0.ok()) << comp0.status().message();
        for (size_t c = 0; c < 4; ++c) expectPlane(comp0.value()[c], compositePlane(d, c), depth);
      }
}

TEST(PsdReaderTest, ReadsLr16BlockBehindEmptyLayerInfo) {
  for (uint16_t version : {1, 2}) {
    TDoc d = groupedDoc();
    d.version = version;
    d.depth = 16;
    d.lr16 = true;
    Result<PsdFile> f = open(d);
    ASSERT_TRUE(f.ok()) << f.status().message();
    const PsdInfo& info = f.value().info();
    EXPECT_EQ(info.layerSource, PsdLayerSource::kLr16);
    EXPECT_TRUE(info.compositeHasAlpha);  // the negative count sits inside the block
    ASSERT_EQ(info.layers.size(), 9u);
    EXPECT_EQ(psdLayerPath(info.layers[3]), "outer/inner/deep");
    Result<PsdPlane> p = decodePsdLayerChannel(f.value(), 5, 2);
    ASSERT_TRUE(p.ok()) << p.status().message();
    expectPlane(p.value(), layerPlane(d, 5, 1), 16);
  }
}

TEST(PsdReaderTest, OpaqueDocumentAndNoLayers) {
  TDoc d;
  d.channels = 3;
  d.negative = false;
  d.layers = {{.name = "only", .rect = {0, 0, 2, 2}}};
  Result<PsdFile> f = open(d);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_FALSE(f.value().info().compositeHasAlpha);
  d.layers.clear();
  f = open(d);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f.value().info().layerSource, PsdLayerSource::kNone);
  EXPECT_TRUE(f.value().info().layers.empty());
}

// ---- Errors -------------------------------------------------------------------------------

TEST(PsdReaderTest, NamesFileOffsetAndRecordInErrors) {
  TDoc d;
  d.layers = {{.name = "a", .rect = {0, 0, 1, 1}}};
  std::vector<uint8_t> bytes = buildPsd(d);
  // Header 26 + colour 4 + resources 4 + section length 4 + info length 4 + count 2 + rect 16.
  const size_t at = 60;
  bytes[at] = 9000 >> 8;
  bytes[at + 1] = 9000 & 0xFF;
  Result<PsdInfo> r = parsePsd(bytes, "x.psd");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCorrupt);
  EXPECT_EQ(r.status().message(), "x.psd: offset 60: layer record 0: channel count 9000 exceeds 56");

  EXPECT_NE(parsePsd(std::vector<uint8_t>(30, 'x'), "y.psd").status().message().find("not 8BPS"),
            std::string::npos);
  EXPECT_EQ(PsdFile::open("/nonexistent/z.psd").status().code(), StatusCode::kIoError);
}

// Pascal names without 'luni' are MacRoman (Photoshop's code page), unless they are valid
// UTF-8; 'luni' wins whenever present.
TEST(PsdReaderTest, ReadsPascalNamesAsMacRomanAndPrefersLuni) {
  TDoc d;
  d.layers = {
      {.name = "\x83paule"},                                    // MacRoman É
      {.name = "\x85lfarbe \xDB"},                              // MacRoman Ö, €
      {.name = "\xD2q\xD3\xCA\xF0"},                            // curly quotes, NBSP, logo
      {.name = "gl\xC3\xB6w"},                                  // valid UTF-8: kept
      {.name = "?", .luni = u"\u65E5\u672C"},                   // psd-tools' Pascal for 日本
      {.name = "\x8E", .luni = std::u16string(u"ab\0", 3)},    // a trailing NUL is dropped
      {.name = "x", .luni = u"\U0001F3A8"},                     // a surrogate pair
  };
  Result<PsdFile> f = open(d);
  ASSERT_TRUE(f.ok()) << f.status().message();
  const auto& L = f.value().info().layers;
  ASSERT_EQ(L.size(), 7u);
  EXPECT_EQ(L[0].name, "\u00C9paule");
  EXPECT_EQ(L[1].name, "\u00D6lfarbe \u20AC");
  EXPECT_EQ(L[2].name, "\u201Cq\u201D\u00A0\uF8FF");
  EXPECT_EQ(L[3].name, "gl\u00F6w");
  EXPECT_EQ(L[0].pascalName, L[0].name);
  EXPECT_EQ(L[4].name, "\u65E5\u672C");
  EXPECT_EQ(L[4].pascalName, "?");
  EXPECT_EQ(L[5].name, "ab");
  EXPECT_EQ(L[5].pascalName, "\u00E9");
  EXPECT_EQ(L[6].name, "\U0001F3A8");
}

// docs/psd-format.md §3.5: an unpaired surrogate in 'luni' is an error at its unit, not
// U+FFFD and not the Pascal name.
TEST(PsdReaderTest, UnpairedSurrogateInLuniIsAnError) {
  const std::u16string bad[] = {u"\xD83C" u"a", u"a\xDC00", u"ab\xD800", u"\xDC00\xD800"};
  const size_t unit[] = {0, 1, 2, 0};
  const char* hex[] = {"D83C", "DC00", "D800", "DC00"};
  for (size_t k = 0; k < 4; ++k) {
    TDoc d;
    d.layers = {{.name = "ok", .luni = u"fine"}, {.name = "a", .luni = bad[k]}};
    std::vector<uint8_t> bytes = buildPsd(d);
    const std::string tag = "8BIMluni";
    auto first = std::search(bytes.begin(), bytes.end(), tag.begin(), tag.end());
    auto second = std::search(first + 1, bytes.end(), tag.begin(), tag.end());
    ASSERT_NE(second, bytes.end());
    const size_t at = size_t(second - bytes.begin()) + 8 + 4 + 4 + 2 * unit[k];  // tag, length, count
    Result<PsdInfo> r = parsePsd(bytes, "x.psd");
    ASSERT_FALSE(r.ok()) << k;
    EXPECT_EQ(r.status().code(), StatusCode::kCorrupt);
    EXPECT_EQ(r.status().message(), "x.psd: offset " + std::to_string(at) +
                                        ": layer record 1: 'luni': name unit " +
                                        std::to_string(unit[k]) + " (0x" + hex[k] +
                                        ") is an unpaired UTF-16 surrogate");
  }
}

TEST(PsdReaderTest, HugeRectangleWithTinyDataIsRejectedBeforeAllocating) {
  for (uint16_t comp : {0, 1, 2}) {
    TDoc d;
    d.layers = {{.name = "a", .rect = {0, 0, 1, 1}, .compression = comp}};
    std::vector<uint8_t> bytes = buildPsd(d);
    // bottom, right = 2^30: the payload of a 1 x 1 plane cannot hold it.
    for (size_t at : {52, 56}) { bytes[at] = 0x40; bytes[at + 3] = 0; }
    Result<PsdInfo> r = parsePsd(bytes, "big.psd");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("offset"), std::string::npos) << r.status().message();
  }
}

TEST(PsdReaderTest, DamagedZipDataFailsOnDecodeWithAnOffset) {
  struct Case {
    ZipDamage damage;
    const char* text;
  };
  for (uint16_t comp : {2, 3})
    for (int depth : {8, 16, 32})
      for (Case c : {Case{ZipDamage::kNoChecksum, "ZIP data is cut off after"},
                     Case{ZipDamage::kShortPlane, "ZIP stream ends after"},
                     Case{ZipDamage::kFlippedByte, "ZIP data is corrupt"}}) {
        SCOPED_TRACE("compression " + std::to_string(comp) + " depth " + std::to_string(depth) +
                     " damage " + std::to_string(int(c.damage)));
        TDoc d;
        d.depth = uint16_t(depth);
        d.layers = {{.name = "z", .rect = {1, 0, 6, 5}, .compression = comp, .zipDamage = c.damage}};
        // The walk checks sizes only, so the file opens; inflating channel 1 (id 0) fails.
        Result<PsdFile> f = open(d, "z.psd");
        ASSERT_TRUE(f.ok()) << f.status().message();
        const PsdChannelInfo& ch = f.value().info().layers[0].channels[1];
        Result<PsdPlane> p = decodePsdLayerChannel(f.value(), 0, 1);
        ASSERT_FALSE(p.ok());
        EXPECT_EQ(p.status().code(), StatusCode::kCorrupt);
        const std::string m = p.status().message();
        EXPECT_EQ(m.rfind("z.psd: offset ", 0), 0u) << m;
        EXPECT_NE(m.find("layer record 0 channel 1 (id 0): " + std::string(c.text)),
                  std::string::npos)
            << m;
        // The offset lies inside that channel's data.
        uint64_t at = std::stoull(m.substr(std::string("z.psd: offset ").size()));
        EXPECT_GE(at, ch.offset + 2) << m;
        EXPECT_LE(at, ch.offset + ch.length) << m;
        // The undamaged channels still decode.
        EXPECT_TRUE(decodePsdLayerChannel(f.value(), 0, 2).ok());
      }
}

// Parses and decodes everything; any failure must be one line with an offset, and no single
// allocation may exceed what the bytes can expand to (ZIP ~1100:1, the worst codec).
void expectOkOrOffsetError(const std::vector<uint8_t>& bytes, const std::string& what) {
  tLargestAllocation = 0;
  tTrackAllocations = true;
  Result<PsdFile> f = PsdFile::fromBytes(bytes, "f.psd");
  std::vector<Status> failures;
  if (!f.ok()) failures.push_back(f.status());
  for (size_t i = 0; f.ok() && i < f.value().info().layers.size(); ++i) {
    Result<std::vector<PsdPlane>> p = decodePsdLayer(f.value(), i);
    if (!p.ok()) failures.push_back(p.status());
  }
  if (f.ok()) {
    Result<std::vector<PsdPlane>> c = decodePsdComposite(f.value());
    if (!c.ok()) failures.push_back(c.status());
  }
  tTrackAllocations = false;
  EXPECT_LE(tLargestAllocation, 1200 * bytes.size() + 65536) << what;
  for (const Status& s : failures) {
    ASSERT_EQ(s.message().rfind("f.psd: offset ", 0), 0u) << what << ": " << s.message();
    ASSERT_EQ(s.message().find('\n'), std::string::npos) << what << ": " << s.message();
  }
}

std::vector<uint8_t> readFile(const fs::path& path) {
  std::vector<uint8_t> bytes(size_t(fs::file_size(path)));
  FILE* f = std::fopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr);
  if (f) {
    EXPECT_EQ(std::fread(bytes.data(), 1, bytes.size(), f), bytes.size());
    std::fclose(f);
  }
  return bytes;
}

// A file of our own writer: resources, 'luni', 'lyid', groups, the Lr32 block in a PSB.
std::vector<uint8_t> writerFile(int depth, PsdFormat format, PsdLayerLayout layout) {
  const fs::path path = fs::temp_directory_path() /
                        ("psd_reader_seed_" + std::to_string(::getpid()) + ".psd");
  const uint32_t w = 9, h = 4;
  std::vector<uint8_t> native = nativeOf(planeBytes(size_t(w) * h, depth, 3), depth);
  PsdDocument doc;
  doc.width = w;
  doc.height = h;
  doc.depth = depth;
  PsdLayer a{.name = "a", .rect = {0, 0, int32_t(w), int32_t(h)}};
  a.channels.red = ChannelData::plane(native.data());
  a.channels.alpha = ChannelData::plane(native.data());
  doc.layers = {PsdLayer::group("g \u00fc", {a}), PsdLayer{.name = "e"}};
  doc.composite.green = ChannelData::plane(native.data());
  doc.composite.alpha = ChannelData::constant(0.5f);
  EXPECT_TRUE(writePsd(doc, path, {.format = format, .layout = layout}).isOk());
  std::vector<uint8_t> bytes = readFile(path);
  fs::remove(path);
  return bytes;
}

std::vector<std::vector<uint8_t>> fuzzSeeds() {
  TDoc a = groupedDoc();
  TDoc b = groupedDoc();
  b.version = 2;
  b.depth = 16;
  b.lr16 = true;
  b.compositeCompression = 0;
  TDoc c = groupedDoc();
  c.depth = 32;
  c.compositeCompression = 3;
  return {buildPsd(a), buildPsd(b), buildPsd(c),
          writerFile(8, PsdFormat::kPsd, PsdLayerLayout::kPhotoshop),
          writerFile(32, PsdFormat::kPsb, PsdLayerLayout::kPhotoshop),
          writerFile(16, PsdFormat::kPsd, PsdLayerLayout::kInSection)};
}

// Every cut of a small file, or on a larger one every cut in the first 1024 bytes (headers
// and records) and 1024 spread over the rest.
std::vector<size_t> truncationPoints(size_t size) {
  std::vector<size_t> points;
  for (size_t n = 0; n < size && n < 1024; ++n) points.push_back(n);
  if (size > 2048) {
    for (size_t k = 0; k < 1024; ++k) points.push_back(1024 + (size - 1024) * k / 1024);
  } else {
    for (size_t n = 1024; n < size; ++n) points.push_back(n);
  }
  return points;
}

TEST(PsdReaderTest, EveryTruncationFailsWithAnOffset) {
  for (const std::vector<uint8_t>& full : fuzzSeeds()) {
    ASSERT_TRUE(parsePsd(full, "f.psd").ok());
    for (size_t n : truncationPoints(full.size())) {
      // The composite runs to the end, so every cut is seen by the walk, or (inside a ZIP
      // composite, which the walk does not inflate) by decoding it.
      std::vector<uint8_t> cut(full.begin(), full.begin() + ptrdiff_t(n));
      Result<PsdFile> f = PsdFile::fromBytes(cut, "f.psd");
      Status s = f.ok() ? decodePsdComposite(f.value()).status() : f.status();
      ASSERT_FALSE(s.isOk()) << "truncated to " << n << " of " << full.size();
      ASSERT_EQ(s.message().rfind("f.psd: offset ", 0), 0u) << s.message();
      expectOkOrOffsetError(cut, "truncated to " + std::to_string(n));
      if (HasFatalFailure()) return;
    }
  }
}

// The allocation bound of expectOkOrOffsetError is only worth something if the hook is live.
TEST(PsdReaderTest, AllocationTrackerSeesLibraryAllocations) {
  TDoc d;
  d.width = 200;
  d.height = 100;
  Result<PsdFile> f = open(d);
  ASSERT_TRUE(f.ok()) << f.status().message();
  tLargestAllocation = 0;
  tTrackAllocations = true;
  Result<std::vector<PsdPlane>> planes = decodePsdComposite(f.value());
  tTrackAllocations = false;
  ASSERT_TRUE(planes.ok()) << planes.status().message();
  EXPECT_GE(tLargestAllocation, size_t(200 * 100));  // one 8-bit plane
}

TEST(PsdReaderTest, TruncationPointsAreSampledOnLargeFiles) {
  EXPECT_EQ(truncationPoints(10).size(), 10u);
  std::vector<size_t> big = truncationPoints(1 << 20);
  EXPECT_EQ(big.size(), 2048u);
  EXPECT_TRUE(std::is_sorted(big.begin(), big.end()));
  EXPECT_LT(big.back(), size_t(1) << 20);
}

TEST(PsdReaderTest, SeededCorruptionsNeverCrash) {
  std::mt19937 rng(20240611);
  for (const std::vector<uint8_t>& seed : fuzzSeeds()) {
    std::uniform_int_distribution<size_t> pos(0, seed.size() - 1);
    for (int trial = 0; trial < 1500; ++trial) {
      std::vector<uint8_t> bytes = seed;
      int edits = trial < 1000 ? 1 : 2 + int(rng() % 6);
      for (int e = 0; e < edits; ++e) {
        size_t at = pos(rng);
        // Mix bit flips, random bytes and the extremes that break counts and lengths.
        uint32_t kind = rng() % 4;
        bytes[at] = kind == 0 ? uint8_t(bytes[at] ^ (1u << (rng() % 8)))
                    : kind == 1 ? uint8_t(rng()) : kind == 2 ? 0xFF : 0x00;
      }
      expectOkOrOffsetError(bytes, "trial " + std::to_string(trial));
      if (HasFatalFailure()) return;
    }
  }
}

// Every single-bit flip of the header and of the first layer record's fixed fields: the
// places where one bit turns a count or a length into a huge number.
TEST(PsdReaderTest, EveryBitFlipOfHeaderAndFirstRecord) {
  TDoc d;
  d.layers = {{.name = "a", .rect = {0, 0, 3, 2}}, {.name = "b", .rect = {1, 1, 2, 2}}};
  const std::vector<uint8_t> seed = buildPsd(d);
  size_t flips = 0, failures = 0;
  for (size_t at = 0; at < 76; ++at)  // header 26, lengths 12, count 2, rect 16, channels 20
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> bytes = seed;
      bytes[at] ^= uint8_t(1u << bit);
      ++flips;
      Result<PsdInfo> r = parsePsd(bytes, "f.psd");
      if (!r.ok()) ++failures;
      expectOkOrOffsetError(bytes, "byte " + std::to_string(at) + " bit " + std::to_string(bit));
      if (HasFatalFailure()) return;
    }
  // Most of these bytes are structural: the walk must notice most flips (not all: the
  // reserved bytes, a different but valid rectangle or colour mode read fine).
  EXPECT_GT(failures, flips / 2) << failures << " of " << flips;
}

// ---- The writer's files read back -------------------------------------------------------

TEST(PsdReaderTest, ReadsWhatTheWriterWrites) {
  const fs::path dir = fs::temp_directory_path() / ("psd_reader_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (int depth : {8, 16, 32})
    for (PsdFormat format : {PsdFormat::kPsd, PsdFormat::kPsb})
      for (PsdLayerLayout layout : {PsdLayerLayout::kPhotoshop, PsdLayerLayout::kInSection})
        for (bool rle : {true, false}) {
          SCOPED_TRACE("depth " + std::to_string(depth) + (format == PsdFormat::kPsb ? " psb" : " psd") +
                       (layout == PsdLayerLayout::kInSection ? " in-section" : " photoshop") +
                       (rle ? " rle" : " raw"));
          const uint32_t w = 21, h = 11;
          std::vector<std::vector<uint8_t>> native;
          for (uint32_t k = 0; k < 3; ++k) native.push_back(nativeOf(planeBytes(size_t(w) * h, depth, k), depth));
          PsdDocument doc;
          doc.width = w;
          doc.height = h;
          doc.depth = depth;
          PsdLayer a{.name = "a", .blendKey = fourCC("scrn"), .opacity = 77, .rect = {2, 1, 2 + int32_t(w), 1 + int32_t(h)}};
          a.channels.red = ChannelData::plane(native[0].data());
          a.channels.green = ChannelData::plane(native[1].data());
          a.channels.blue = ChannelData::plane(native[2].data());
          PsdLayer b{.name = "b \u00fc", .hidden = true, .clipped = true, .rect = {0, 0, 3, 3}};
          PsdLayer e{.name = "e"};
          doc.layers = {PsdLayer::group("g", {a, PsdLayer::group("h", {b})}), e};
          const fs::path path = dir / "w.psd";
          ASSERT_TRUE(writePsd(doc, path, {.format = format, .layout = layout, .rle = rle}).isOk());
          Result<PsdFile> f = PsdFile::open(path);
          ASSERT_TRUE(f.ok()) << f.status().message();
          const PsdInfo& info = f.value().info();
          EXPECT_EQ(info.psb(), format == PsdFormat::kPsb);
          EXPECT_EQ(info.depth, depth);
          EXPECT_EQ(info.layerSource, depth == 8 || layout == PsdLayerLayout::kInSection
                                          ? PsdLayerSource::kLayerInfo
                                          : depth == 16 ? PsdLayerSource::kLr16 : PsdLayerSource::kLr32);
          std::vector<std::string> paths;
          for (const PsdLayerInfo& l : info.layers)
            paths.push_back(std::string(psdLayerKindName(l.kind)) + ":" + psdLayerPath(l));
          EXPECT_EQ(paths, (std::vector<std::string>{"group-end:g/</Layer group>", "pixel:g/a",
                                                     "group-end:g/h/</Layer group>", "pixel:g/h/b \u00fc",
                                                     "group:g/h", "group:g", "empty:e"}));
          ASSERT_EQ(info.layers.size(), 7u);
          const PsdLayerInfo& la = info.layers[1];
          EXPECT_EQ(la.blendKey, fourCC("scrn"));
          EXPECT_EQ(la.opacity, 77);
          EXPECT_EQ(la.rect.left, 2);
          EXPECT_EQ(la.rect.bottom, 1 + int32_t(h));
          EXPECT_TRUE(info.layers[3].hidden);
          EXPECT_TRUE(info.layers[3].clipped);
          EXPECT_EQ(info.layers[5].blendKey, kBlendPassThrough);
          EXPECT_NE(la.layerId, 0u);
          Result<std::vector<PsdPlane>> planes = decodePsdLayer(f.value(), 1);
          ASSERT_TRUE(planes.ok()) << planes.status().message();
          for (const PsdPlane& p : planes.value()) {
            if (p.channelId < 0) { EXPECT_EQ(p.normalized(0), 1.0f); continue; }
            expectPlane(p, planeBytes(size_t(w) * h, depth, uint32_t(p.channelId)), depth);
          }
          Result<std::vector<PsdPlane>> comp = decodePsdComposite(f.value());
          ASSERT_TRUE(comp.ok()) << comp.status().message();
          EXPECT_EQ(comp.value().size(), info.channels);
          expectOkOrOffsetError(std::vector<uint8_t>(f.value().bytes().begin(), f.value().bytes().end()), "writer");
        }
  fs::remove_all(dir);
}

// Workers hand the master encoded slab rows (docs/farm.md): a layer made of two blocks of
// pre-encoded rows must read back as the plane they came from, RLE and raw, every depth.
TEST(PsdReaderTest, ReadsPreEncodedRows) {
  const fs::path dir = fs::temp_directory_path() / ("psd_reader_enc_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (int depth : {8, 16, 32})
    for (PsdFormat format : {PsdFormat::kPsd, PsdFormat::kPsb})
      for (bool rle : {true, false}) {
        SCOPED_TRACE("depth " + std::to_string(depth) + (format == PsdFormat::kPsb ? " psb" : " psd") +
                     (rle ? " rle" : " raw"));
        const uint32_t w = 13, h = 7, split = 3;  // blocks of rows 0..2 and 3..6, as two slabs
        const PsdWriteOptions options{.format = format, .rle = rle};
        const PsdCompression compression =
            psdChannelCompression(w, depth, format == PsdFormat::kPsb, options);
        std::vector<std::vector<uint8_t>> native;
        for (uint32_t k = 0; k < 4; ++k)
          native.push_back(nativeOf(planeBytes(size_t(w) * h, depth, 20 + k), depth));
        auto encoded = [&](const std::vector<uint8_t>& plane) {
          std::vector<EncodedRows> blocks(2);
          const size_t rowBytes = size_t(w) * size_t(depth / 8);
          for (uint32_t y = 0; y < h; ++y) {
            EncodedRows& b = blocks[y < split ? 0 : 1];
            b.compression = compression;
            encodePsdRow(plane.data() + y * rowBytes, w, depth, compression, b);
          }
          return ChannelData::encoded(std::move(blocks));
        };
        PsdDocument doc;
        doc.width = w;
        doc.height = h;
        doc.depth = depth;
        PsdLayer l{.name = "slabs", .rect = {0, 0, int32_t(w), int32_t(h)}};
        l.channels.alpha = encoded(native[0]);
        l.channels.red = encoded(native[1]);
        l.channels.green = encoded(native[2]);
        l.channels.blue = encoded(native[3]);
        doc.layers = {std::move(l)};
        const fs::path path = dir / "enc.psd";
        Status written = writePsd(doc, path, options);
        ASSERT_TRUE(written.isOk()) << written.message();
        Result<PsdFile> f = PsdFile::open(path);
        ASSERT_TRUE(f.ok()) << f.status().message();
        const PsdLayerInfo& info = f.value().info().layers.at(0);
        for (const PsdChannelInfo& ch : info.channels) EXPECT_EQ(ch.compression, rle ? 1 : 0);
        Result<std::vector<PsdPlane>> planes = decodePsdLayer(f.value(), 0);
        ASSERT_TRUE(planes.ok()) << planes.status().message();
        for (const PsdPlane& p : planes.value())
          expectPlane(p, planeBytes(size_t(w) * h, depth, uint32_t(20 + p.channelId + 1)), depth);
      }
  fs::remove_all(dir);
}

// ---- --extract ----------------------------------------------------------------------------

struct ReadBack {
  OIIO::TypeDesc format;
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // as stored, scaled to 0..1 by OIIO for integer formats
};

// Reads an image the way a straight-alpha consumer would (no premultiplication on read).
ReadBack readBack(const fs::path& path) {
  ReadBack r;
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path.string(), &config);
  EXPECT_TRUE(in) << path << ": " << OIIO::geterror();
  if (!in) return r;
  const OIIO::ImageSpec& spec = in->spec();
  r.format = spec.format;
  r.width = spec.width;
  r.height = spec.height;
  r.channels = spec.nchannels;
  r.pixels.resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data()));
  in->close();
  return r;
}

// A document whose composite and layer hold the same straight RGBA: alpha 1, 128/255 and 0
// along x, colour ramps. Returns the written path; `src` gets the RGBA samples as 0..1.
fs::path writeExtractDoc(const fs::path& dir, int depth, std::vector<float>* src,
                         std::vector<std::vector<uint8_t>>* keep) {
  const uint32_t w = 6, h = 2;
  const float alphas[] = {1.0f, 128.0f / 255.0f, 0.0f};
  src->assign(size_t(w) * h * 4, 0.0f);
  std::vector<std::vector<float>> planes(4, std::vector<float>(size_t(w) * h));
  for (uint32_t i = 0; i < w * h; ++i) {
    for (int c = 0; c < 3; ++c)
      planes[size_t(c)][i] = float((i * 37 + uint32_t(c) * 71) % 256) / 255.0f;
    planes[3][i] = alphas[i % 3];
    for (int c = 0; c < 4; ++c) (*src)[i * 4 + size_t(c)] = planes[size_t(c)][i];
  }
  keep->clear();
  for (const std::vector<float>& p : planes) {  // samples of the document's depth, native
    std::vector<uint8_t> bytes;
    for (float v : p) {
      if (depth == 8) bytes.push_back(uint8_t(std::lround(v * 255.0f)));
      if (depth == 16) {
        uint16_t u = uint16_t(std::lround(v * 65535.0f));
        bytes.insert(bytes.end(), reinterpret_cast<uint8_t*>(&u), reinterpret_cast<uint8_t*>(&u) + 2);
      }
      if (depth == 32) {
        bytes.insert(bytes.end(), reinterpret_cast<uint8_t*>(&v), reinterpret_cast<uint8_t*>(&v) + 4);
      }
    }
    keep->push_back(std::move(bytes));
  }
  for (size_t i = 0; i < src->size(); ++i) {  // what the depth can hold
    if (depth == 8) (*src)[i] = std::round((*src)[i] * 255.0f) / 255.0f;
    if (depth == 16) (*src)[i] = std::round((*src)[i] * 65535.0f) / 65535.0f;
  }
  auto channels = [&](RgbaChannels& ch) {
    ch.red = ChannelData::plane((*keep)[0].data());
    ch.green = ChannelData::plane((*keep)[1].data());
    ch.blue = ChannelData::plane((*keep)[2].data());
    ch.alpha = ChannelData::plane((*keep)[3].data());
  };
  PsdDocument doc;
  doc.width = w;
  doc.height = h;
  doc.depth = depth;
  PsdLayer l{.name = "l", .opacity = 100, .rect = {-1, 3, -1 + int32_t(w), 3 + int32_t(h)}};
  channels(l.channels);
  doc.layers = {PsdLayer::group("g", {l})};
  channels(doc.composite);
  const fs::path path = dir / ("x" + std::to_string(depth) + ".psd");
  EXPECT_TRUE(writePsd(doc, path).isOk());
  return path;
}

TEST(PsdReaderTest, ExtractsLayersStraightAndTheCompositeUnmatted) {
  const fs::path dir = fs::temp_directory_path() / ("psd_reader_x_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct Case {
    int depth;
    const char* ext;
    OIIO::TypeDesc::BASETYPE stored;
  };
  for (Case c : {Case{8, ".png", OIIO::TypeDesc::UINT8}, Case{16, ".png", OIIO::TypeDesc::UINT16},
                 Case{16, ".tif", OIIO::TypeDesc::UINT16}, Case{32, ".tif", OIIO::TypeDesc::FLOAT},
                 Case{32, ".png", OIIO::TypeDesc::UINT16}}) {
    SCOPED_TRACE("depth " + std::to_string(c.depth) + " to " + c.ext);
    std::vector<float> src;
    std::vector<std::vector<uint8_t>> keep;
    Result<PsdFile> f = PsdFile::open(writeExtractDoc(dir, c.depth, &src, &keep));
    ASSERT_TRUE(f.ok()) << f.status().message();
    // PNG at 32 bits holds 16-bit steps; float formats keep the floats.
    const float step = c.stored == OIIO::TypeDesc::UINT8 ? 1 / 255.0f
                       : c.stored == OIIO::TypeDesc::UINT16 ? 1 / 65535.0f : 0.0f;
    for (const char* selector : {"g/l", "composite"}) {
      SCOPED_TRACE(selector);
      const bool composite = selector == std::string("composite");
      const fs::path out = dir / (std::string(composite ? "comp" : "layer") + c.ext);
      Status s = extractPsdLayer(f.value(), selector, out);
      ASSERT_TRUE(s.isOk()) << s.message();
      ReadBack r = readBack(out);
      EXPECT_EQ(r.format.basetype, c.stored);
      ASSERT_EQ(r.width, 6);  // the layer's own rectangle, even where it leaves the canvas
      ASSERT_EQ(r.height, 2);
      ASSERT_EQ(r.channels, 4);
      for (size_t i = 0; i < 12; ++i) {
        const float a = src[i * 4 + 3];
        EXPECT_NEAR(r.pixels[i * 4 + 3], a, step / 2) << i;  // alpha exactly as stored
        for (size_t k = 0; k < 3; ++k) {
          float want = src[i * 4 + k];
          // Layers are straight, so exact. The composite was matted over white at the file's
          // depth; un-matting divides that rounding by alpha (a zero alpha leaves 0).
          float tol = step / 2 + 1e-6f;
          if (composite && a == 0) want = 0;
          const float fileStep = c.depth == 8 ? 1 / 255.0f : c.depth == 16 ? 1 / 65535.0f : 1e-6f;
          if (composite && a > 0 && a < 1) tol += fileStep / a;
          EXPECT_NEAR(r.pixels[i * 4 + k], want, tol) << "pixel " << i << " channel " << k;
        }
      }
    }
  }
  fs::remove_all(dir);
}

// Foreign files: a record without a transparency channel is opaque; a grey document's one
// colour channel fills R, G and B.
TEST(PsdReaderTest, ExtractsOpaqueAndGreyLayers) {
  const fs::path dir = fs::temp_directory_path() / ("psd_reader_xg_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (bool grey : {false, true}) {
    SCOPED_TRACE(grey ? "grey" : "rgb");
    TDoc d;
    d.mode = grey ? 1 : 3;
    d.channels = grey ? 2 : 4;
    d.layers = {{.name = "o", .rect = {0, 0, 4, 3},
                 .ids = grey ? std::vector<int16_t>{-1, 0} : std::vector<int16_t>{0, 1, 2}}};
    Result<PsdFile> f = open(d, "g.psd");
    ASSERT_TRUE(f.ok()) << f.status().message();
    ASSERT_TRUE(extractPsdLayer(f.value(), "o", dir / "o.png").isOk());
    ReadBack r = readBack(dir / "o.png");
    ASSERT_EQ(r.pixels.size(), size_t(4 * 3 * 4));
    std::vector<uint8_t> alpha = layerPlane(d, 0, -1);
    for (size_t i = 0; i < 12; ++i) {
      for (size_t k = 0; k < 3; ++k) {
        uint8_t want = layerPlane(d, 0, grey ? 0 : int16_t(k))[i];
        EXPECT_EQ(std::lround(r.pixels[i * 4 + k] * 255), want) << i << " " << k;
      }
      EXPECT_EQ(std::lround(r.pixels[i * 4 + 3] * 255), grey ? alpha[i] : 255) << i;
    }
  }
  fs::remove_all(dir);
}

TEST(PsdReaderTest, ExtractToExrIsPremultiplied) {
  const fs::path dir = fs::temp_directory_path() / ("psd_reader_exr_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<float> src;
  std::vector<std::vector<uint8_t>> keep;
  Result<PsdFile> f = PsdFile::open(writeExtractDoc(dir, 32, &src, &keep));
  ASSERT_TRUE(f.ok()) << f.status().message();
  ASSERT_TRUE(extractPsdLayer(f.value(), "l", dir / "l.exr").isOk());
  ReadBack r = readBack(dir / "l.exr");
  EXPECT_EQ(r.format.basetype, OIIO::TypeDesc::FLOAT);
  ASSERT_EQ(r.pixels.size(), src.size());
  for (size_t i = 0; i < 12; ++i)
    for (size_t k = 0; k < 4; ++k) {
      float want = k == 3 ? src[i * 4 + 3] : src[i * 4 + k] * src[i * 4 + 3];
      EXPECT_FLOAT_EQ(r.pixels[i * 4 + k], want) << i << " " << k;
    }
  fs::remove_all(dir);
}

TEST(PsdReaderTest, ExtractErrorsNameTheFileAndLeaveNothing) {
  const fs::path dir = fs::temp_directory_path() / ("psd_reader_xe_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<float> src;
  std::vector<std::vector<uint8_t>> keep;
  const fs::path psd = writeExtractDoc(dir, 8, &src, &keep);
  Result<PsdFile> f = PsdFile::open(psd);
  ASSERT_TRUE(f.ok()) << f.status().message();
  Status group = extractPsdLayer(f.value(), "g", dir / "g.png");
  EXPECT_EQ(group.message(), psd.string() + ": layer 'g' is a group");
  Status missing = extractPsdLayer(f.value(), "nope", dir / "n.png");
  EXPECT_EQ(missing.code(), StatusCode::kInvalidArgument);
  Status format = extractPsdLayer(f.value(), "l", dir / "l.unknown-format");
  EXPECT_EQ(format.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(format.message().rfind((dir / "l.unknown-format").string() + ": no image format", 0), 0u)
      << format.message();
  EXPECT_EQ(format.message().find('\n'), std::string::npos);
  Status folder = extractPsdLayer(f.value(), "l", dir / "no" / "such" / "l.png");
  EXPECT_EQ(folder.code(), StatusCode::kIoError) << folder.message();
  EXPECT_EQ(folder.message().find('\n'), std::string::npos);
  // Only the source document is left: no partial or temporary image.
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path() != psd;
  EXPECT_EQ(files, 0u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace slabfarm
