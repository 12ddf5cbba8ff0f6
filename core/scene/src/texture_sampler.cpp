// TextureSampler over OpenImageIO 2.4's TextureSystem (docs/textures.md gives the decisions).
#include "slabfarm/texture_sampler.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <string_view>

#include "slabfarm/srgb.h"

namespace slabfarm {

namespace {

using namespace std::string_view_literals;

// One scene texture as the TextureSystem knows it. handle == nullptr: unreadable (opaque white).
struct Entry {
  OIIO::TextureSystem::TextureHandle* handle = nullptr;
  int channels = 0;   // channels looked up: 1..4 (grey, grey+alpha, rgb, rgba)
  bool srgb = false;  // integer texels: sRGB-encoded colour; float texels: linear
};

// Encoded bytes of an embedded texture and the reader the ImageCache decodes them through. The
// cache may close and reopen the "file" at any time, so both live as long as the TextureSystem.
struct EmbeddedSource {
  std::vector<std::uint8_t> bytes;
  std::unique_ptr<OIIO::Filesystem::IOMemReader> reader;
};

constexpr Vec4 kWhite{1, 1, 1, 1};

bool startsWith(const std::vector<std::uint8_t>& b, std::string_view magic, std::size_t at = 0) {
  if (b.size() < at + magic.size()) return false;
  return std::equal(magic.begin(), magic.end(), b.begin() + static_cast<std::ptrdiff_t>(at),
                    [](char m, std::uint8_t c) { return static_cast<std::uint8_t>(m) == c; });
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The file extension OIIO picks its reader by (it finds formats by name, not content): the
// bytes' signature when it is unambiguous, else the MIME type, else the texture name's
// extension; "" when none of them says.
std::string embeddedExtension(const Texture& t) {
  const std::vector<std::uint8_t>& b = t.encoded;
  if (startsWith(b, "\x89PNG\r\n\x1a\n"sv)) return "png";
  if (startsWith(b, "\xff\xd8\xff"sv)) return "jpg";
  if (startsWith(b, "GIF8"sv)) return "gif";
  if (startsWith(b, "RIFF"sv) && startsWith(b, "WEBP"sv, 8)) return "webp";
  if (startsWith(b, "v/1\x01"sv)) return "exr";
  if (startsWith(b, "#?"sv)) return "hdr";
  if (startsWith(b, "II*\0"sv) || startsWith(b, "MM\0*"sv)) return "tif";
  if (startsWith(b, "DDS "sv)) return "dds";
  if (startsWith(b, "8BPS"sv)) return "psd";
  if (startsWith(b, "BM"sv)) return "bmp";
  std::string mime = lower(t.mimeType);
  if (mime.rfind("image/", 0) == 0) {
    mime.erase(0, 6);
    if (mime.rfind("x-", 0) == 0) mime.erase(0, 2);
    if (mime == "jpeg") mime = "jpg";
    if (mime == "targa") mime = "tga";
    if (!mime.empty()) return mime;
  }
  const std::size_t dot = t.name.find_last_of('.');
  if (dot != std::string::npos && dot + 1 < t.name.size() &&
      t.name.find('/', dot) == std::string::npos)
    return lower(t.name.substr(dot + 1));
  return "";
}

// The pending OIIO messages as one line. Several calls may have queued the same complaint
// ("Could not open file X" and "Invalid image file X: Could not open file X"): a line contained
// in another is dropped. Libraries below OIIO sometimes only reach its global error.
std::string oiioError(OIIO::TextureSystem& ts) {
  std::vector<std::string> lines;
  for (const std::string& text : {ts.geterror(), ts.imagecache()->geterror(), OIIO::geterror()}) {
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      std::string line = text.substr(start, end - start);
      while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
      if (!line.empty()) lines.push_back(std::move(line));
      start = end + 1;
    }
  }
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    bool covered = false;
    for (std::size_t j = 0; j < lines.size() && !covered; ++j)
      covered = j != i && lines[j].find(lines[i]) != std::string::npos &&
                (lines[j].size() > lines[i].size() || j < i);
    if (!covered) out += (out.empty() ? "" : "; ") + lines[i];
  }
  return out.empty() ? "unreadable image" : out;
}

float finiteOr0(float x) { return std::isfinite(x) ? x : 0.0f; }

}  // namespace

struct TextureSampler::Impl {
  OIIO::TextureSystem* ts = nullptr;
  std::vector<Entry> entries;  // indexed like Scene::textures
  std::vector<std::unique_ptr<EmbeddedSource>> embedded;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  // The TextureSystem goes first: its cache may still hold the embedded readers.
  ~Impl() {
    if (ts) OIIO::TextureSystem::destroy(ts);
  }

  const Entry* entry(int32_t texture) const {
    if (texture < 0 || static_cast<std::size_t>(texture) >= entries.size()) return nullptr;
    const Entry& e = entries[static_cast<std::size_t>(texture)];
    return e.handle ? &e : nullptr;
  }

  // Bilinear within a MIP level (a zero footprint returns texel values exactly at texel
  // centres, unlike OIIO's default B-spline bicubic, which blurs them); OIIO's default
  // anisotropic trilinear MIP selection from the derivatives.
  Vec4 lookup(const Entry& e, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy,
              OIIO::TextureOpt::Wrap twrap) const {
    OIIO::TextureOpt opt;
    opt.swrap = OIIO::TextureOpt::WrapPeriodic;
    opt.twrap = twrap;
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    float r[4] = {1, 1, 1, 1};
    if (!ts->texture(e.handle, nullptr, opt, s, t, dsdx, dtdx, dsdy, dtdy, e.channels, r)) {
      ts->geterror();  // clears this thread's message; the texture opened fine at creation
      return kWhite;
    }
    Vec4 c;
    switch (e.channels) {
      case 1: c = {r[0], r[0], r[0], 1}; break;
      case 2: c = {r[0], r[0], r[0], r[1]}; break;
      case 3: c = {r[0], r[1], r[2], 1}; break;
      default: c = {r[0], r[1], r[2], r[3]}; break;
    }
    if (e.srgb) {  // after filtering (docs/textures.md); alpha is linear coverage
      c.x = srgbDecode(c.x);
      c.y = srgbDecode(c.y);
      c.z = srgbDecode(c.z);
    }
    return c;
  }

  // Registers texture `index` and checks it opens; returns the reason when it does not.
  std::string open(std::size_t index, const Texture& t) {
    OIIO::ustring name;
    if (!t.encoded.empty()) {
      const std::string ext = embeddedExtension(t);
      if (ext.empty()) return "embedded image of unknown format (no known signature or MIME type)";
      // A unique name per scene texture; the extension selects OIIO's reader.
      std::string n = "embedded:" + std::to_string(index) + ":" + t.name;
      const std::string dotExt = "." + ext;
      if (n.size() <= dotExt.size() || lower(n.substr(n.size() - dotExt.size())) != dotExt) n += dotExt;
      name = OIIO::ustring(n);
      auto src = std::make_unique<EmbeddedSource>();
      src->bytes = t.encoded;
      src->reader = std::make_unique<OIIO::Filesystem::IOMemReader>(src->bytes.data(),
                                                                     src->bytes.size());
      void* proxy = src->reader.get();
      OIIO::ImageSpec config;
      config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
      embedded.push_back(std::move(src));
      if (!ts->imagecache()->add_file(name, nullptr, &config)) return oiioError(*ts);
    } else if (!t.path.empty()) {
      name = OIIO::ustring(t.path.string());
    } else {
      return "no file and no embedded image";
    }
    OIIO::TextureSystem::TextureHandle* h = ts->get_texture_handle(name);
    OIIO::ImageSpec spec;
    if (!h || !ts->good(h) || !ts->get_imagespec(h, nullptr, 0, spec)) return oiioError(*ts);
    if (spec.nchannels < 1) return "image has no channels";
    Entry& e = entries[index];
    e.handle = h;
    e.channels = std::min(spec.nchannels, 4);
    // The file's texel type, not the cache's: glTF colour textures are sRGB whatever their
    // metadata says; float formats (EXR, HDR) hold linear values.
    const OIIO::TypeDesc::BASETYPE bt = static_cast<OIIO::TypeDesc::BASETYPE>(spec.format.basetype);
    e.srgb = bt == OIIO::TypeDesc::UINT8 || bt == OIIO::TypeDesc::UINT16;
    return "";
  }
};

TextureSampler::TextureSampler() : impl_(std::make_unique<Impl>()) {}
TextureSampler::~TextureSampler() = default;

Result<std::unique_ptr<TextureSampler>> TextureSampler::create(const Scene& scene) {
  std::unique_ptr<TextureSampler> s(new TextureSampler());
  Impl& im = *s->impl_;
  // Not the shared TextureSystem: each sampler has its own cache and options.
  im.ts = OIIO::TextureSystem::create(false);
  if (!im.ts) return Status::unsupported("OpenImageIO: cannot create a TextureSystem");
  im.ts->attribute("automip", 1);              // PNG/JPEG have no MIP levels; build them on demand
  im.ts->attribute("autotile", 0);             // an untiled file is one tile (PNG cannot seek rows)
  im.ts->attribute("max_memory_MB", 1024.0f);  // tile cache; a limit, not an allocation
  im.ts->attribute("unassociatedalpha", 1);    // glTF colour is straight, not premultiplied
  im.ts->attribute("gray_to_rgb", 0);          // we expand grey ourselves (grey+alpha too)
  im.entries.resize(scene.textures.size());
  for (std::size_t i = 0; i < scene.textures.size(); ++i) {
    const Texture& t = scene.textures[i];
    std::string reason;
    try {
      reason = im.open(i, t);
    } catch (const std::exception& ex) {  // e.g. bad_alloc copying the bytes; never thrown on
      reason = ex.what();
    }
    if (reason.empty()) continue;
    im.entries[i] = Entry{};
    const std::string label = !t.name.empty() ? t.name : !t.path.empty() ? t.path.string() : "unnamed";
    s->warnings_.push_back("texture " + std::to_string(i) + " '" + label + "': " + reason +
                           " (sampled as white)");
  }
  return s;
}

Vec4 TextureSampler::sample(int32_t texture, Vec2 uv, Vec2 duvdx, Vec2 duvdy) const {
  const Entry* e = impl_->entry(texture);
  if (!e || !std::isfinite(uv.x) || !std::isfinite(uv.y)) return kWhite;
  // Reduced to [0, 1) first so huge coordinates cannot overflow OIIO's integer texel maths;
  // the periodic wrap still filters across the edge.
  const float s = uv.x - std::floor(uv.x);
  const float t = uv.y - std::floor(uv.y);
  return impl_->lookup(*e, s, t, finiteOr0(duvdx.x), finiteOr0(duvdx.y), finiteOr0(duvdy.x),
                       finiteOr0(duvdy.y), OIIO::TextureOpt::WrapPeriodic);
}

Vec3 TextureSampler::environment(int32_t texture, Vec3 direction) const {
  const Entry* e = impl_->entry(texture);
  if (!e || !isFinite(direction)) return {1, 1, 1};
  // OIIO's environment() (y-up lat-long) runs u the other way round (+X at s = 0.25, ours at
  // u = 0.75): look the lat-long image up as a plain texture at environmentUv. Clamp in t: the poles are the top and bottom rows and
  // must not blend with each other.
  const Vec2 uv = environmentUv(direction);
  const Vec4 c = impl_->lookup(*e, uv.x, uv.y, 0, 0, 0, 0, OIIO::TextureOpt::WrapClamp);
  return {c.x, c.y, c.z};
}

}  // namespace slabfarm
