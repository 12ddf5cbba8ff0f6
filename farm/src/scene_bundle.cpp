// Scene bundles: packing, index reading, unpacking (scene_bundle.h).
#include "slabfarm/scene_bundle.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "bundle_entry_names.h"
#include "little_endian.h"
#include "slabfarm/file_write.h"
#include "slabfarm/relative_name.h"
#include "slabfarm/scene_references.h"
#include "slabfarm/scene.h"

namespace slabfarm {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'S', 'F', 'B', 'U', 'N', 'D', 'L', 'E'};

// The deepest folder holding both (absolute, lexically normal paths).
fs::path commonFolder(const fs::path& a, const fs::path& b) {
  fs::path out;
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end() && ib != b.end() && *ia == *ib; ++ia, ++ib) out /= *ia;
  return out;
}

Status appendFile(const fs::path& file, uint64_t maxBytes, std::vector<uint8_t>& out) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Status::ioError(file.string() + ": cannot open: " + std::strerror(errno));
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
    const auto n = size_t(in.gcount());
    if (out.size() + n > maxBytes)
      return Status::invalidArgument(file.string() + ": the scene bundle would exceed " +
                                     std::to_string(maxBytes) + " bytes");
    out.insert(out.end(), buffer, buffer + n);
  }
  if (in.bad()) return Status::ioError(file.string() + ": read failed");
  return Status::ok();
}

Status bundleError(const std::string& what) { return Status::corrupt("scene bundle: " + what); }

// ---- packing

// The referenced files that exist (a missing one is a warning, as in a local render), each a
// regular file.
Result<std::vector<fs::path>> presentFiles(const fs::path& scene, const SceneReferences& refs,
                                           std::vector<std::string>& warnings) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const SceneReference& r : refs.files) {
    const fs::file_status st = fs::status(r.file, ec);
    if (!fs::exists(st)) {
      warnings.push_back(scene.filename().string() + ": " + r.what + ": " + r.file.string() +
                         " not found; left out of the scene bundle");
      continue;
    }
    if (!fs::is_regular_file(st))
      return Status::invalidArgument(scene.string() + ": " + r.what + ": " + r.file.string() + " is not a regular file");
    files.push_back(r.file);
  }
  return files;
}

using NamedFile = std::pair<std::string, fs::path>;  // bundle name, file

// The scene first, then the other files in byte order of their names; names are relative to
// the deepest folder that holds them all.
Result<std::vector<NamedFile>> namedEntries(const fs::path& scene, const std::vector<fs::path>& files) {
  fs::path root = scene.parent_path();
  for (const fs::path& f : files) root = commonFolder(root, f.parent_path());
  auto nameOf = [&](const fs::path& file) -> Result<std::string> {
    const std::string name = file.lexically_relative(root).generic_string();
    if (Status s = checkRelativeName(name); !s.isOk())
      return s.withContext(file.string() + ": cannot go in a scene bundle");
    return name;
  };
  Result<std::string> sceneName = nameOf(scene);
  if (!sceneName.ok()) return sceneName.status();
  std::vector<NamedFile> entries;
  for (const fs::path& f : files) {
    Result<std::string> n = nameOf(f);
    if (!n.ok()) return n.status();
    entries.emplace_back(n.value(), f);
  }
  std::sort(entries.begin(), entries.end());
  entries.insert(entries.begin(), {sceneName.value(), scene});
  return entries;
}

// The archive: its header, then each entry's header and bytes.
Status pack(const std::vector<BundleFile>& entries, const BundleLimits& limits, std::vector<uint8_t>& bytes) {
  bytes = bundleHeaderBytes(uint32_t(entries.size()));
  for (const auto& [name, file] : entries) {
    const size_t sizeAt = bytes.size() + 4 + name.size();
    const std::vector<uint8_t> header = bundleEntryHeaderBytes(name, 0);
    bytes.insert(bytes.end(), header.begin(), header.end());
    const size_t dataAt = bytes.size();
    if (Status s = appendFile(file, limits.maxBytes, bytes); !s.isOk()) return s;
    // The size is known once the file is read (it is read once: no size/contents race).
    putU64(bytes.data() + sizeAt, bytes.size() - dataAt);
  }
  return Status::ok();
}

// ---- reading

// Entry `i` of `count` at the cursor: its name (checked), size and where its bytes are.
Result<BundleEntry> readEntry(LittleEndianCursor& c, uint32_t i, uint32_t count, EntryNames& seen) {
  const std::string where = "entry " + std::to_string(i) + " of " + std::to_string(count);
  auto truncated = [&] { return bundleError(where + ": truncated at byte " + std::to_string(c.pos())); };
  if (!c.has(4)) return truncated();
  const uint32_t nameBytes = c.u32();
  if (nameBytes > kMaxRelativeNameBytes)
    return bundleError(where + ": a name of " + std::to_string(nameBytes) + " bytes (at most " +
                       std::to_string(kMaxRelativeNameBytes) + ")");
  if (!c.has(nameBytes)) return truncated();
  BundleEntry e;
  e.name = c.text(nameBytes);
  if (Status s = checkRelativeName(e.name); !s.isOk()) return bundleError(where + ": " + s.message());
  if (Status s = checkNameFree(e.name, where, seen); !s.isOk()) return bundleError(s.message());
  if (!c.has(8)) return truncated();
  e.size = c.u64();
  e.offset = c.pos();
  if (!c.has(e.size))
    return bundleError(where + " " + quotedName(e.name) + ": " + std::to_string(e.size) + " bytes, only " +
                       std::to_string(c.left()) + " left (truncated)");
  c.skip(e.size);
  return e;
}

// ---- unpacking

// mkdir of every component of `relative` below `dir`; an existing component must be a real
// folder (lstat: a link there would lead the files elsewhere).
Status makeFolders(const fs::path& dir, const fs::path& relative) {
  fs::path p = dir;
  for (const fs::path& part : relative) {
    p /= part;
    if (::mkdir(p.c_str(), 0755) == 0) continue;
    if (errno != EEXIST) return Status::ioError(p.string() + ": cannot create: " + std::strerror(errno));
    struct stat st{};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
      return Status::ioError(p.string() + ": exists and is not a folder");
  }
  return Status::ok();
}

}  // namespace

std::vector<uint8_t> bundleHeaderBytes(uint32_t entryCount) {
  std::vector<uint8_t> out(16);
  std::memcpy(out.data(), kMagic, 8);
  putU32(out.data() + 8, kSceneBundleVersion);
  putU32(out.data() + 12, entryCount);
  return out;
}

std::vector<uint8_t> bundleEntryHeaderBytes(const std::string& name, uint64_t size) {
  std::vector<uint8_t> out(4 + name.size() + 8);
  putU32(out.data(), uint32_t(name.size()));
  std::memcpy(out.data() + 4, name.data(), name.size());
  putU64(out.data() + 4 + name.size(), size);
  return out;
}

Result<BundleFiles> sceneBundleFiles(const fs::path& scenePath, const BundleLimits& limits) {
  std::error_code ec;
  const fs::path scene = fs::absolute(scenePath, ec).lexically_normal();
  if (ec) return Status::ioError(scenePath.string() + ": " + ec.message());
  Result<Scene> loaded = loadScene(scene);
  if (!loaded.ok()) return loaded.status();
  Result<SceneReferences> refs = sceneReferences(scene, loaded.value());
  if (!refs.ok()) return refs.status();

  BundleFiles out;
  Result<std::vector<fs::path>> files = presentFiles(scene, refs.value(), out.warnings);
  if (!files.ok()) return files.status();
  if (files.value().size() + 1 > limits.maxEntries)
    return Status::invalidArgument(scene.string() + ": " + std::to_string(files.value().size() + 1) +
                                   " files, more than a scene bundle's " + std::to_string(limits.maxEntries));
  Result<std::vector<NamedFile>> entries = namedEntries(scene, files.value());
  if (!entries.ok()) return entries.status();
  for (auto& [name, file] : entries.value()) out.files.push_back({std::move(name), std::move(file)});
  return out;
}

Result<SceneBundle> makeSceneBundle(const fs::path& scenePath, const BundleLimits& limits) {
  Result<BundleFiles> files = sceneBundleFiles(scenePath, limits);
  if (!files.ok()) return files.status();
  SceneBundle bundle;
  bundle.warnings = std::move(files.value().warnings);
  bundle.sceneName = files.value().files.front().name;
  if (Status s = pack(files.value().files, limits, bundle.bytes); !s.isOk()) return s;
  if (bundle.bytes.size() > limits.maxBytes)
    return Status::invalidArgument(scenePath.string() + ": the scene bundle would exceed " +
                                   std::to_string(limits.maxBytes) + " bytes");
  bundle.sha256 = sha256Of(bundle.bytes);
  return bundle;
}

Result<std::vector<BundleEntry>> readBundleIndex(std::span<const uint8_t> bytes, const BundleLimits& limits) {
  if (bytes.size() > limits.maxBytes)
    return bundleError(std::to_string(bytes.size()) + " bytes, more than the cap of " + std::to_string(limits.maxBytes));
  LittleEndianCursor c(bytes);
  if (!c.has(16) || std::memcmp(bytes.data(), kMagic, 8) != 0) return bundleError("not a slabfarm scene bundle (no SFBUNDLE header)");
  c.skip(8);
  const uint32_t version = c.u32();
  if (version != kSceneBundleVersion)
    return bundleError("format version " + std::to_string(version) + " (this build reads " +
                       std::to_string(kSceneBundleVersion) + ")");
  const uint32_t count = c.u32();
  if (count == 0) return bundleError("no entries (the scene file is the first)");
  if (count > limits.maxEntries)
    return bundleError(std::to_string(count) + " entries, more than the cap of " + std::to_string(limits.maxEntries));

  std::vector<BundleEntry> entries;
  EntryNames names;
  for (uint32_t i = 1; i <= count; ++i) {
    Result<BundleEntry> e = readEntry(c, i, count, names);
    if (!e.ok()) return e.status();
    entries.push_back(std::move(e).value());
  }
  if (c.left() != 0) return bundleError(std::to_string(c.left()) + " bytes after the last entry");
  return entries;
}

Result<fs::path> unpackSceneBundle(std::span<const uint8_t> bytes, const Sha256& expected, const fs::path& dir,
                                   const BundleLimits& limits) {
  const Sha256 actual = sha256Of(bytes);
  if (actual != expected)
    return bundleError("sha256 " + shortHex(actual) + ".., expected " + shortHex(expected) +
                       ".. (damaged or not the bundle asked for)");
  Result<std::vector<BundleEntry>> index = readBundleIndex(bytes, limits);
  if (!index.ok()) return index.status();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::ioError(dir.string() + ": cannot create: " + ec.message());
  for (const BundleEntry& e : index.value()) {
    const fs::path relative(e.name);
    if (Status s = makeFolders(dir, relative.parent_path()); !s.isOk()) return s;
    if (Status s = writeNewFile(dir / relative, bytes.data() + e.offset, size_t(e.size)); !s.isOk()) return s;
  }
  return dir / fs::path(index.value().front().name);
}

}  // namespace slabfarm
