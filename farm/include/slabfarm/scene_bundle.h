// SceneBundle: a job's scene as it travels to workers — the scene file and every file it
// references (scene_references.h) in one archive, content-addressed by the archive's SHA-256.
// The same scene files give the same bytes (no times, no owners, a fixed order), so a worker
// that rendered a scene once has it in its BundleCache next time.
//
// Format, version 1 (all integers little-endian, docs/worker.md):
//   "SFBUNDLE"  u32 version = 1  u32 entryCount >= 1
//   entryCount x { u32 nameBytes, name (UTF-8, '/'-separated, relative), u64 size, bytes }
// and nothing after the last entry. The first entry is the scene file; the others follow in
// byte order of their names. Names are relative to the bundle's root: the deepest folder that
// holds the scene and every referenced file, so "../textures/wood.png" references keep working.
//
// Ownership: a SceneBundle owns its bytes; BundleEntry offsets point into the bytes they were
// read from. Thread contract: pure functions of their inputs (and the files they read).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm {

inline constexpr uint32_t kSceneBundleVersion = 1;

struct BundleLimits {
  uint64_t maxBytes = uint64_t(4) << 30;  // the whole archive
  uint32_t maxEntries = 4096;
};

struct SceneBundle {
  std::vector<uint8_t> bytes;         // the archive
  Sha256 sha256{};                    // of `bytes`: the bundle's address
  std::string sceneName;              // the first entry's name
  std::vector<std::string> warnings;  // referenced files that do not exist (left out, as the
                                      // local render leaves them out with a warning)
};

struct BundleEntry {
  std::string name;
  uint64_t offset = 0;  // of the entry's bytes in the archive
  uint64_t size = 0;
};

// A file of a bundle: its name in the bundle and where it is on disk.
struct BundleFile {
  std::string name;
  std::filesystem::path path;
};
struct BundleFiles {
  std::vector<BundleFile> files;      // the scene first, then by name
  std::vector<std::string> warnings;  // as SceneBundle::warnings
};

// Loads the scene (core's loadScene) and names the files a bundle of it holds (the scene and
// the referenced files that exist), without reading them. Errors as makeSceneBundle's.
Result<BundleFiles> sceneBundleFiles(const std::filesystem::path& scenePath, const BundleLimits& limits = {});

// Loads the scene (core's loadScene), collects the files it references and packs them.
// Errors: the scene's own load error; a reference written as an absolute path; an unreadable
// file; a name that is not a plain relative name; the limits.
Result<SceneBundle> makeSceneBundle(const std::filesystem::path& scenePath, const BundleLimits& limits = {});

// The entries of an archive, every structural rule checked: magic, version, counts, sizes,
// truncation, trailing bytes, names (checkRelativeName), duplicates, a name that is also
// another entry's folder. Errors are one line: "scene bundle: entry 2: name '../x': a '..' component".
Result<std::vector<BundleEntry>> readBundleIndex(std::span<const uint8_t> bytes, const BundleLimits& limits = {});

// Checks the archive's SHA-256 against `expected`, reads its index, then writes every entry
// below `dir` (created when missing; files are created exclusively, never through a link).
// Returns the scene file's path inside `dir`. Nothing is written when a check fails.
Result<std::filesystem::path> unpackSceneBundle(std::span<const uint8_t> bytes, const Sha256& expected,
                                                const std::filesystem::path& dir,
                                                const BundleLimits& limits = {});

// The archive's header bytes before an entry's data (its name and size), as packed: lets a
// reader that holds the files (BundleCache) re-hash the archive without building it.
std::vector<uint8_t> bundleHeaderBytes(uint32_t entryCount);
std::vector<uint8_t> bundleEntryHeaderBytes(const std::string& name, uint64_t size);

}  // namespace slabfarm
