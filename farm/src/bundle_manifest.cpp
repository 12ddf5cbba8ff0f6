// Bundle manifests: encoding, checked decoding, and a scene's manifest (bundle_manifest.h).
#include "slabfarm/bundle_manifest.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "bundle_entry_names.h"
#include "little_endian.h"
#include "slabfarm/relative_name.h"

namespace slabfarm {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'S', 'F', 'M', 'A', 'N', 'I', 'F', 'T'};
constexpr uint64_t kHeaderBytes = 16;
constexpr uint64_t kEntryFixedBytes = 4 + 8 + 32;  // name length, size, sha256

Status manifestError(const std::string& what) { return Status::corrupt("manifest: " + what); }

// One file read once into both hashes: its blob's and the archive's (entry header + bytes).
Status hashFile(const BundleFile& file, uint64_t maxTotal, uint64_t& total, Sha256Stream& archive,
                ManifestFile& out) {
  std::ifstream in(file.path, std::ios::binary);
  if (!in) return Status::ioError(file.path.string() + ": cannot open: " + std::strerror(errno));
  std::vector<char> data;
  char buffer[1 << 16];
  Sha256Stream blob;
  uint64_t size = 0;
  // The entry header carries the size, known only after the read: the bytes are hashed into
  // the archive after it, kept meanwhile (one file at a time).
  while (in) {
    in.read(buffer, sizeof buffer);
    const auto n = size_t(in.gcount());
    size += n;
    if (total + size > maxTotal)
      return Status::invalidArgument(file.path.string() + ": the scene bundle would exceed " +
                                     std::to_string(maxTotal) + " bytes");
    blob.update(buffer, n);
    data.insert(data.end(), buffer, buffer + n);
  }
  if (in.bad()) return Status::ioError(file.path.string() + ": read failed");
  archive.update(bundleEntryHeaderBytes(file.name, size));
  archive.update(data.data(), data.size());
  total += size;
  out = ManifestFile{file.name, size, blob.finish()};
  return Status::ok();
}

}  // namespace

uint64_t maxManifestBytes(const BundleLimits& limits) {
  return kHeaderBytes + uint64_t(limits.maxEntries) * (kEntryFixedBytes + kMaxRelativeNameBytes);
}

std::vector<uint8_t> encodeManifest(const BundleManifest& manifest) {
  uint64_t size = kHeaderBytes;
  for (const ManifestFile& f : manifest.files) size += kEntryFixedBytes + f.name.size();
  std::vector<uint8_t> out(size);
  std::memcpy(out.data(), kMagic, 8);
  putU32(out.data() + 8, kBundleManifestVersion);
  putU32(out.data() + 12, uint32_t(manifest.files.size()));
  uint8_t* at = out.data() + kHeaderBytes;
  for (const ManifestFile& f : manifest.files) {
    putU32(at, uint32_t(f.name.size()));
    std::memcpy(at + 4, f.name.data(), f.name.size());
    at += 4 + f.name.size();
    putU64(at, f.size);
    std::memcpy(at + 8, f.sha256.data(), f.sha256.size());
    at += 8 + 32;
  }
  return out;
}

Result<BundleManifest> decodeManifest(std::span<const uint8_t> bytes, const BundleLimits& limits) {
  if (bytes.size() > maxManifestBytes(limits))
    return manifestError(std::to_string(bytes.size()) + " bytes, more than the cap of " +
                         std::to_string(maxManifestBytes(limits)));
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 8) != 0)
    return manifestError("not a slabfarm bundle manifest (no SFMANIFT header)");
  LittleEndianCursor c(bytes);
  c.skip(8);
  const uint32_t version = c.u32();
  if (version != kBundleManifestVersion)
    return manifestError("format version " + std::to_string(version) + " (this build reads " +
                         std::to_string(kBundleManifestVersion) + ")");
  const uint32_t count = c.u32();
  if (count == 0) return manifestError("no entries (the scene file is the first)");
  if (count > limits.maxEntries)
    return manifestError(std::to_string(count) + " entries, more than the cap of " + std::to_string(limits.maxEntries));
  BundleManifest manifest;
  EntryNames names;
  uint64_t total = 0;
  for (uint32_t i = 1; i <= count; ++i) {
    const std::string where = "entry " + std::to_string(i) + " of " + std::to_string(count);
    if (!c.has(4)) return manifestError(where + ": truncated at byte " + std::to_string(c.pos()));
    const uint32_t nameBytes = c.u32();
    if (nameBytes > kMaxRelativeNameBytes)
      return manifestError(where + ": a name of " + std::to_string(nameBytes) + " bytes (at most " +
                           std::to_string(kMaxRelativeNameBytes) + ")");
    if (!c.has(uint64_t(nameBytes) + 8 + 32)) return manifestError(where + ": truncated at byte " + std::to_string(c.pos()));
    ManifestFile f;
    f.name = c.text(nameBytes);
    if (Status s = checkRelativeName(f.name); !s.isOk()) return manifestError(where + ": " + s.message());
    if (Status s = checkNameFree(f.name, where, names); !s.isOk()) return manifestError(s.message());
    f.size = c.u64();
    if (f.size > limits.maxBytes - total)
      return manifestError(where + " " + quotedName(f.name) + ": the files would exceed " +
                           std::to_string(limits.maxBytes) + " bytes");
    total += f.size;
    c.copy(f.sha256.data(), f.sha256.size());
    manifest.files.push_back(std::move(f));
  }
  if (c.left() != 0) return manifestError(std::to_string(c.left()) + " bytes after the last entry");
  return manifest;
}

uint64_t manifestArchiveSize(const BundleManifest& manifest) {
  uint64_t size = kHeaderBytes;
  for (const ManifestFile& f : manifest.files) size += 4 + f.name.size() + 8 + f.size;
  return size;
}

Result<SceneManifest> makeSceneManifest(const fs::path& scenePath, const BundleLimits& limits) {
  Result<BundleFiles> files = sceneBundleFiles(scenePath, limits);
  if (!files.ok()) return files.status();
  SceneManifest out;
  out.warnings = std::move(files.value().warnings);
  out.sceneName = files.value().files.front().name;
  Sha256Stream archive;
  archive.update(bundleHeaderBytes(uint32_t(files.value().files.size())));
  uint64_t total = 0;
  for (const BundleFile& file : files.value().files) {
    ManifestFile entry;
    if (Status s = hashFile(file, limits.maxBytes, total, archive, entry); !s.isOk()) return s;
    out.manifest.files.push_back(std::move(entry));
    out.paths.push_back(file.path);
  }
  out.archiveSha256 = archive.finish();
  out.archiveSize = manifestArchiveSize(out.manifest);
  out.bytes = encodeManifest(out.manifest);
  out.sha256 = sha256Of(out.bytes);
  return out;
}

}  // namespace slabfarm
