// writePsd: the layered PSD/PSB writer (docs/psd-format.md §7 profile; see psd_writer.h).
//
// The file is streamed: records are written with placeholder lengths that are patched once
// the channel data behind them is out. Plane channels are encoded ahead on the thread pool
// (psd_channel_encoder.h) and written in file order; other channels stream row by row.
#include "slabfarm/psd_writer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "psd_channel_encoder.h"
#include "slabfarm/atomic_file.h"
#include "slabfarm/psd_row_codec.h"
#include "slabfarm/thread_pool.h"
#include "slabfarm/utf8.h"

namespace slabfarm {
namespace {

constexpr int kMaxRecords = 32767;  // the layer count is an i16

enum class RecordKind { kPixels, kGroupEnd, kGroupFolder };

struct Record {
  const PsdLayer* layer;
  RecordKind kind;
  uint32_t id;
  std::u16string unicodeName;
};

class PsdFileWriter {
 public:
  PsdFileWriter(const PsdDocument& doc, const PsdWriteOptions& options, bool psb, AtomicFile& out)
      : doc_(doc), options_(options), psb_(psb), out_(out), bps_(psdBytesPerSample(doc.depth)) {}

  Status write() {
    if (Status s = collectRecords(); !s.isOk()) return s;
    queue_ = std::make_unique<ChannelEncodeQueue>(planeJobs(), encodeThreads());
    writeHeader();
    out_.u32(0);  // colour-mode data: none for RGB (the 32-bit HDR block is not written)
    writeResources();
    writeLayerAndMaskSection();
    writeComposite();
    return Status();
  }

 private:
  std::string where() const { return out_.target().string(); }
  void fail(const std::string& what) { out_.fail(Status::invalidArgument(where() + ": " + what)); }
  void lengthField(uint64_t v) { psb_ ? out_.u64(v) : out_.u32(uint32_t(v)); }
  void patchLength(uint64_t at, uint64_t v) { psb_ ? out_.patchU64(at, v) : out_.patchU32(at, uint32_t(v)); }
  void padTo4(uint64_t start) {
    while ((out_.tell() - start) % 4) out_.u8(0);
  }

  PsdCompression compressionFor(int64_t width) const {
    if (!options_.rle) return PsdCompression::kRaw;
    return psdRowCompression(width, doc_.depth, psb_, options_.oiio24Safe);
  }

  unsigned encodeThreads() const { return resolveThreadCount(options_.threads); }

  // Every plane channel in the order the file holds them: layer channels record by record,
  // then the composite's. writeChannel and writeComposite take them back in this order.
  std::vector<ChannelEncodeJob> planeJobs() const {
    std::vector<ChannelEncodeJob> jobs;
    auto add = [&](const ChannelData& c, const ChannelData* matte, size_t w, size_t h) {
      if (c.kind() == ChannelData::Kind::kPlane && c.planeSamples())
        jobs.push_back({&c, matte, w, h, doc_.depth, compressionFor(int64_t(w))});
    };
    for (const Record& r : records_) {
      const PsdLayer& l = *r.layer;
      if (r.kind != RecordKind::kPixels || l.rect.empty()) continue;
      const size_t w = size_t(l.rect.width()), h = size_t(l.rect.height());
      for (const ChannelData* c : {&l.channels.alpha, &l.channels.red, &l.channels.green,
                                   &l.channels.blue})
        add(*c, nullptr, w, h);
    }
    const RgbaChannels& c = doc_.composite;
    const bool matte = doc_.compositeHasAlpha;
    // Matting needs the alpha as samples; writeComposite refuses an encoded one.
    if (matte && c.alpha.kind() == ChannelData::Kind::kEncoded) return jobs;
    for (const ChannelData* colour : {&c.red, &c.green, &c.blue})
      add(*colour, matte ? &c.alpha : nullptr, doc_.width, doc_.height);
    if (matte) add(c.alpha, nullptr, doc_.width, doc_.height);
    return jobs;
  }

  // The encoded rows of the next queued plane, which must be `data`'s.
  std::optional<EncodedRows> takeQueued(const ChannelData& data) {
    const ChannelEncodeJob* job = queue_->peek();
    if (!job || job->channel != &data) {
      fail("internal error: plane channels taken out of order");
      return std::nullopt;
    }
    return queue_->take();
  }

  // Flattens the tree into file order (bottom first), assigning 'lyid's.
  Status collectRecords() {
    std::set<uint32_t> used;
    Status s = collectIds(doc_.layers, used);
    if (!s.isOk()) return s;
    uint32_t next = 1;
    auto fresh = [&](uint32_t wanted) {
      if (wanted) return wanted;
      while (used.count(next)) ++next;
      used.insert(next);
      return next;
    };
    return flatten(doc_.layers, fresh);
  }

  Status collectIds(const std::vector<PsdLayer>& layers, std::set<uint32_t>& used) {
    for (const PsdLayer& l : layers) {
      if (l.id && !used.insert(l.id).second)
        return Status::invalidArgument(where() + ": layer '" + l.name + "': duplicate layer id " +
                                       std::to_string(l.id));
      if (Status s = collectIds(l.children, used); !s.isOk()) return s;
    }
    return Status();
  }

  template <class Fresh>
  Status flatten(const std::vector<PsdLayer>& layers, Fresh& fresh) {
    for (const PsdLayer& l : layers) {
      std::optional<std::u16string> name = utf8ToUtf16(l.name);
      if (!name) return Status::invalidArgument(where() + ": a layer name is not valid UTF-8");
      const std::string label = where() + ": layer '" + l.name + "': ";
      if (!isBlendKey(l.blendKey) || (l.blendKey == kBlendPassThrough && !l.isGroup))
        return Status::invalidArgument(label + "blend key '" + fourCCString(l.blendKey) +
                                       "' is not a Photoshop blend mode" +
                                       (l.isGroup ? "" : " for a layer"));
      if (l.isGroup) {
        records_.push_back({&l, RecordKind::kGroupEnd, fresh(0), u"</Layer group>"});
        if (Status s = flatten(l.children, fresh); !s.isOk()) return s;
        records_.push_back({&l, RecordKind::kGroupFolder, fresh(l.id), *name});
      } else {
        const uint32_t maxSide = psb_ ? kPsbMaxSide : kPsdMaxSide;
        if (!l.rect.empty() && (l.rect.width() > maxSide || l.rect.height() > maxSide))
          return Status::invalidArgument(label + "rectangle exceeds " + std::to_string(maxSide) +
                                         " px");
        records_.push_back({&l, RecordKind::kPixels, fresh(l.id), *name});
      }
      if (records_.size() > size_t(kMaxRecords))
        return Status::invalidArgument(where() + ": more than 32767 layer records");
    }
    return Status();
  }

  void writeHeader() {
    out_.write("8BPS", 4);
    out_.u16(psb_ ? 2 : 1);
    out_.zeros(6);
    out_.u16(doc_.compositeHasAlpha ? 4 : 3);
    out_.u32(doc_.height);
    out_.u32(doc_.width);
    out_.u16(uint16_t(doc_.depth));
    out_.u16(3);  // RGB
  }

  static void unicodeString(AtomicFile& out, const std::u16string& s) {
    out.u32(uint32_t(s.size()));
    for (char16_t c : s) out.u16(uint16_t(c));
  }

  void writeResources() {
    const uint64_t lengthAt = out_.tell();
    out_.u32(0);
    // 1005 resolution: 16.16 fixed px/inch, units 1/1 (OIIO 2.4 refuses other unit pairs).
    const uint32_t res = uint32_t(std::lround(doc_.resolutionDpi * 65536.0));
    out_.write("8BIM", 4);
    out_.u16(1005);
    out_.u16(0);  // empty name, padded
    out_.u32(16);
    for (int axis = 0; axis < 2; ++axis) {
      out_.u32(res);
      out_.u16(1);
      out_.u16(1);
    }
    // 1057 version info: the composite is real merged data.
    const std::u16string app = u"slabfarm";
    out_.write("8BIM", 4);
    out_.u16(1057);
    out_.u16(0);
    const uint32_t size = 4 + 1 + 2 * (4 + 2 * uint32_t(app.size())) + 4;
    out_.u32(size);
    out_.u32(1);
    out_.u8(1);
    unicodeString(out_, app);
    unicodeString(out_, app);
    out_.u32(1);
    if (size % 2) out_.u8(0);
    // 1039 ICC profile: how the samples are encoded, so editors need not guess.
    if (!doc_.iccProfile.empty()) {
      out_.write("8BIM", 4);
      out_.u16(1039);
      out_.u16(0);
      out_.u32(uint32_t(doc_.iccProfile.size()));
      out_.write(doc_.iccProfile.data(), doc_.iccProfile.size());
      if (doc_.iccProfile.size() % 2) out_.u8(0);
    }
    out_.patchU32(lengthAt, uint32_t(out_.tell() - lengthAt - 4));
  }

  void writeLayerAndMaskSection() {
    const uint64_t sectionAt = out_.tell();
    lengthField(0);
    const bool inTaggedBlock = doc_.depth != 8 && options_.layout == PsdLayerLayout::kPhotoshop;
    if (records_.empty() || inTaggedBlock) {
      lengthField(0);  // empty layer info: ImageMagick rejects a count of 0 with a body
      out_.u32(0);     // global layer mask info
      if (!records_.empty()) {
        out_.write("8BIM", 4);
        out_.write(doc_.depth == 16 ? "Lr16" : "Lr32", 4);
        const uint64_t blockAt = out_.tell();
        lengthField(0);
        writeLayerInfoBody();
        padTo4(blockAt + (psb_ ? 8 : 4));
        patchLength(blockAt, out_.tell() - blockAt - (psb_ ? 8 : 4));
      }
    } else {
      const uint64_t infoAt = out_.tell();
      lengthField(0);
      writeLayerInfoBody();
      padTo4(infoAt + (psb_ ? 8 : 4));
      patchLength(infoAt, out_.tell() - infoAt - (psb_ ? 8 : 4));
      out_.u32(0);  // global layer mask info
    }
    padTo4(sectionAt + (psb_ ? 8 : 4));
    patchLength(sectionAt, out_.tell() - sectionAt - (psb_ ? 8 : 4));
  }

  // Layer count, records, then every record's channel data.
  void writeLayerInfoBody() {
    const int16_t count = int16_t(records_.size());
    out_.u16(uint16_t(doc_.compositeHasAlpha ? -count : count));
    std::vector<uint64_t> channelLengthAt;
    for (const Record& r : records_) writeRecord(r, channelLengthAt);
    size_t field = 0;
    for (const Record& r : records_) {
      const PsdLayer& l = *r.layer;
      const bool pixels = r.kind == RecordKind::kPixels && !l.rect.empty();
      const ChannelData* channels[4] = {&l.channels.alpha, &l.channels.red, &l.channels.green,
                                        &l.channels.blue};
      for (int c = 0; c < 4; ++c) {
        const uint64_t start = out_.tell();
        if (pixels) {
          writeChannel(*channels[c], size_t(l.rect.width()), size_t(l.rect.height()),
                       "layer '" + l.name + "' channel " + std::to_string(c - 1));
        } else {
          out_.u16(uint16_t(PsdCompression::kRaw));
        }
        patchLength(channelLengthAt[field++], out_.tell() - start);
      }
    }
  }

  void writeRecord(const Record& r, std::vector<uint64_t>& channelLengthAt) {
    const PsdLayer& l = *r.layer;
    const bool pixels = r.kind == RecordKind::kPixels && !l.rect.empty();
    const PixelRect rect = pixels ? l.rect : PixelRect{};
    out_.u32(uint32_t(rect.top));
    out_.u32(uint32_t(rect.left));
    out_.u32(uint32_t(rect.bottom));
    out_.u32(uint32_t(rect.right));
    out_.u16(4);
    for (int id = -1; id <= 2; ++id) {
      out_.u16(uint16_t(int16_t(id)));
      channelLengthAt.push_back(out_.tell());
      lengthField(0);
    }
    const bool folder = r.kind == RecordKind::kGroupFolder;
    out_.write("8BIM", 4);
    // Photoshop keeps a group's pass-through in 'lsct' and 'norm' in the record.
    uint32_t key = r.kind == RecordKind::kGroupEnd  ? kBlendNormal
                   : l.blendKey == kBlendPassThrough ? kBlendNormal
                                                     : l.blendKey;
    out_.u32(key);
    out_.u8(r.kind == RecordKind::kGroupEnd ? 255 : l.opacity);
    out_.u8(r.kind == RecordKind::kPixels && l.clipped ? 1 : 0);
    uint8_t flags = r.kind == RecordKind::kPixels ? 0x08 : 0x18;
    if (r.kind != RecordKind::kGroupEnd && l.hidden) flags |= 0x02;
    out_.u8(flags);
    out_.u8(0);
    const uint64_t extraAt = out_.tell();
    out_.u32(0);
    out_.u32(0);   // no layer mask
    out_.u32(40);  // blending ranges: composite + 4 channels, all "everything blends"
    for (int i = 0; i < 10; ++i) out_.u32(0x0000FFFF);
    const std::string ascii =
        r.kind == RecordKind::kGroupEnd ? "</Layer group>" : asciiFallback(l.name, 255);
    out_.u8(uint8_t(ascii.size()));
    out_.write(ascii.data(), ascii.size());
    for (size_t n = 1 + ascii.size(); n % 4; ++n) out_.u8(0);
    // 'luni': UTF-16 name, padded to 4 with the pad counted in the length.
    const uint32_t luniBytes = 4 + 2 * uint32_t(r.unicodeName.size());
    const uint32_t luniPadded = (luniBytes + 3) & ~3u;
    out_.write("8BIMluni", 8);
    out_.u32(luniPadded);
    unicodeString(out_, r.unicodeName);
    out_.zeros(luniPadded - luniBytes);
    if (r.kind != RecordKind::kPixels) {
      out_.write("8BIMlsct", 8);
      if (folder) {
        out_.u32(12);
        out_.u32(l.groupClosed ? 2 : 1);
        out_.write("8BIM", 4);
        out_.u32(l.blendKey);
      } else {
        out_.u32(4);
        out_.u32(3);  // bounding section divider
      }
    }
    out_.write("8BIMlyid", 8);
    out_.u32(4);
    out_.u32(r.id);
    out_.patchU32(extraAt, uint32_t(out_.tell() - extraAt - 4));
  }

  // One channel of a layer: compression word, row counts (RLE), rows.
  void writeChannel(const ChannelData& data, size_t width, size_t height, const std::string& what) {
    const PsdCompression compression = compressionFor(int64_t(width));
    out_.u16(uint16_t(compression));
    if (data.kind() == ChannelData::Kind::kEncoded) {
      writeEncoded(data, width, height, compression, what);
      return;
    }
    if (data.kind() == ChannelData::Kind::kPlane && !data.planeSamples())
      return fail(what + ": no samples");
    if (data.kind() == ChannelData::Kind::kPlane) {
      std::optional<EncodedRows> rows = takeQueued(data);
      if (!rows) return;
      if (compression == PsdCompression::kRle)
        for (uint32_t n : rows->rowLengths) psb_ ? out_.u32(n) : out_.u16(uint16_t(n));
      out_.write(rows->bytes.data(), rows->bytes.size());
      return;
    }
    RowReader reader(data, width, doc_.depth);
    const uint64_t countsAt = out_.tell();
    const size_t countBytes = psb_ ? 4 : 2;
    if (compression == PsdCompression::kRle) out_.zeros(height * countBytes);
    // Constant rows encode once.
    const bool constant = data.kind() == ChannelData::Kind::kConstant;
    EncodedRows row;
    for (size_t y = 0; y < height && !out_.failed(); ++y) {
      if (!constant || y == 0) {
        row.bytes.clear();
        row.rowLengths.clear();
        encodePsdRow(reader.row(y), width, doc_.depth, compression, row);
      }
      out_.write(row.bytes.data(), row.bytes.size());
      if (compression == PsdCompression::kRle) rowCounts_.push_back(row.rowLengths[0]);
    }
    if (compression == PsdCompression::kRle) patchRowCounts(countsAt);
  }

  void patchRowCounts(uint64_t at) {
    std::vector<uint8_t> bytes;
    bytes.reserve(rowCounts_.size() * 4);
    for (uint32_t n : rowCounts_) {
      if (psb_) {
        bytes.push_back(uint8_t(n >> 24));
        bytes.push_back(uint8_t(n >> 16));
      }
      bytes.push_back(uint8_t(n >> 8));
      bytes.push_back(uint8_t(n));
    }
    out_.patch(at, bytes.data(), bytes.size());
    rowCounts_.clear();
  }

  // Whether pre-encoded rows fit the channel: compression, raw row size, row lengths and
  // count. On a mismatch the writer fails with a message naming `what`.
  bool checkEncoded(const ChannelData& data, size_t width, size_t height,
                    PsdCompression compression, const std::string& what) {
    size_t rows = 0;
    for (const EncodedRows& b : data.encodedBlocks()) {
      if (b.compression != compression) {
        fail(what + ": encoded rows use compression " + std::to_string(int(b.compression)) +
             ", the document needs " + std::to_string(int(compression)));
        return false;
      }
      uint64_t sum = 0;
      for (uint32_t n : b.rowLengths) {
        if (compression == PsdCompression::kRaw && n != width * size_t(bps_)) {
          fail(what + ": a raw row is " + std::to_string(n) + " bytes, not " +
               std::to_string(width * size_t(bps_)));
          return false;
        }
        if (!psb_ && n > 65535) {
          fail(what + ": an encoded row exceeds 65535 bytes");
          return false;
        }
        sum += n;
      }
      if (sum != b.byteCount()) {
        fail(what + ": encoded row lengths do not add up");
        return false;
      }
      rows += b.rowLengths.size();
    }
    if (rows != height) {
      fail(what + ": " + std::to_string(rows) + " encoded rows for a height of " +
           std::to_string(height));
      return false;
    }
    return true;
  }

  void writeEncoded(const ChannelData& data, size_t width, size_t height,
                    PsdCompression compression, const std::string& what) {
    if (!checkEncoded(data, width, height, compression, what)) return;
    if (compression == PsdCompression::kRle)
      for (const EncodedRows& b : data.encodedBlocks())
        for (uint32_t n : b.rowLengths) psb_ ? out_.u32(n) : out_.u16(uint16_t(n));
    for (const EncodedRows& b : data.encodedBlocks()) writeBlockBytes(b);
  }

  // A block's bytes into the file: from memory, or read from its source (a spool file) a
  // chunk at a time, so streamed channels cost one chunk of memory.
  void writeBlockBytes(const EncodedRows& b) {
    if (!b.source) {
      out_.write(b.bytes.data(), b.bytes.size());
      return;
    }
    constexpr uint64_t kChunk = uint64_t(1) << 20;
    for (uint64_t at = 0; at < b.sourceSize && !out_.failed(); at += kChunk) {
      const size_t n = size_t(std::min(kChunk, b.sourceSize - at));
      chunk_.resize(n);
      if (Status st = b.readBytes(at, chunk_.data(), n); !st.isOk()) return out_.fail(st);
      out_.write(chunk_.data(), n);
    }
  }

  // The merged image: planar R, G, B (, A), matted over white when it has alpha. Its row
  // counts for all channels come first, so each channel's rows are held encoded (queued
  // planes, constants encoded here, or given) and written after their counts are noted.
  void writeComposite() {
    const size_t w = doc_.width, h = doc_.height;
    const PsdCompression compression = compressionFor(int64_t(w));
    const RgbaChannels& c = doc_.composite;
    const ChannelData* planes[4] = {&c.red, &c.green, &c.blue, &c.alpha};
    const int count = doc_.compositeHasAlpha ? 4 : 3;
    out_.u16(uint16_t(compression));
    bool encoded = false, direct = false;
    for (int i = 0; i < count; ++i) {
      (planes[i]->kind() == ChannelData::Kind::kEncoded ? encoded : direct) = true;
      if (planes[i]->kind() == ChannelData::Kind::kPlane && !planes[i]->planeSamples())
        return fail("composite: no samples");
    }
    if (encoded && direct && doc_.compositeHasAlpha && c.alpha.kind() == ChannelData::Kind::kEncoded)
      return fail("composite: matting plane colour needs the alpha as a plane or constant");
    const uint64_t countsAt = out_.tell();
    const size_t countBytes = psb_ ? 4 : 2;
    if (compression == PsdCompression::kRle) out_.zeros(size_t(count) * h * countBytes);
    std::vector<uint32_t> allCounts;
    auto put = [&](const EncodedRows& rows) {
      allCounts.insert(allCounts.end(), rows.rowLengths.begin(), rows.rowLengths.end());
      writeBlockBytes(rows);
    };
    for (int i = 0; i < count && !out_.failed(); ++i) {
      const ChannelData& channel = *planes[i];
      if (channel.kind() == ChannelData::Kind::kEncoded) {
        // Encoded composite rows come matted already (psd_row_codec.h).
        if (!checkEncoded(channel, w, h, compression, "composite channel " + std::to_string(i)))
          return;
        for (const EncodedRows& b : channel.encodedBlocks()) put(b);
      } else if (channel.kind() == ChannelData::Kind::kPlane) {
        std::optional<EncodedRows> rows = takeQueued(channel);
        if (!rows) return;
        put(*rows);
      } else {
        const bool matte = doc_.compositeHasAlpha && i < 3;
        put(encodeChannel({&channel, matte ? &c.alpha : nullptr, w, h, doc_.depth, compression}));
      }
    }
    if (compression == PsdCompression::kRle) {
      rowCounts_ = std::move(allCounts);
      patchRowCounts(countsAt);
    }
  }

  const PsdDocument& doc_;
  const PsdWriteOptions& options_;
  const bool psb_;
  AtomicFile& out_;
  const int bps_;
  std::vector<Record> records_;
  std::vector<uint32_t> rowCounts_;
  std::vector<uint8_t> chunk_;  // a streamed block's bytes on their way to the file
  std::unique_ptr<ChannelEncodeQueue> queue_;
};

}  // namespace

Result<bool> psdUsesPsb(uint32_t width, uint32_t height, PsdFormat format) {
  const uint32_t side = std::max(width, height);
  if (side > kPsbMaxSide)
    return Status::invalidArgument(std::to_string(width) + " x " + std::to_string(height) +
                                   " exceeds the PSB limit of 300000 px");
  switch (format) {
    case PsdFormat::kPsb: return true;
    case PsdFormat::kAutomatic: return side > kPsdMaxSide;
    case PsdFormat::kPsd:
      if (side > kPsdMaxSide)
        return Status::invalidArgument(std::to_string(width) + " x " + std::to_string(height) +
                                       " exceeds the PSD limit of 30000 px; write PSB instead");
      return false;
  }
  return false;
}

PsdCompression psdChannelCompression(int64_t rowSamples, int depth, bool psb,
                                     const PsdWriteOptions& options) {
  if (!options.rle) return PsdCompression::kRaw;
  return psdRowCompression(rowSamples, depth, psb, options.oiio24Safe);
}

Status writePsd(const PsdDocument& document, const OutputTarget& path,
                const PsdWriteOptions& options) {
  const std::string name = path.path().string();
  if (document.depth != 8 && document.depth != 16 && document.depth != 32)
    return Status::invalidArgument(name + ": depth " + std::to_string(document.depth) +
                                   " is not 8, 16 or 32 bits");
  if (document.width == 0 || document.height == 0)
    return Status::invalidArgument(name + ": empty canvas");
  Result<bool> psb = psdUsesPsb(document.width, document.height, options.format);
  if (!psb.ok()) return psb.status().withContext(name);
  Result<std::unique_ptr<AtomicFile>> file = AtomicFile::create(path);
  if (!file.ok()) return file.status();
  AtomicFile& out = *file.value();
  PsdFileWriter writer(document, options, psb.value(), out);
  if (Status s = writer.write(); !s.isOk()) return s;
  return out.commit();
}

}  // namespace slabfarm
