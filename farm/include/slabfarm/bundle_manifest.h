// BundleManifest: a scene bundle described by content hashes (docs/bundles.md) — one entry per
// file of the bundle (its name in the bundle, size, SHA-256: the file's bytes are a "blob",
// addressed by that hash). The client sends the manifest and uploads only the blobs the master
// lacks; workers fetch the manifest and the blobs they lack by hash. The entries are the scene
// bundle's (scene_bundle.h), in its order: the scene file first, the others in byte order of
// their names, so the archive an older worker fetches is rebuilt from the manifest and its blobs.
//
// Encoding, version 1 (integers little-endian), the bytes the manifest's own SHA-256 is of:
//   "SFMANIFT"  u32 version = 1  u32 entryCount >= 1
//   entryCount x { u32 nameBytes, name (UTF-8, '/'-separated, relative), u64 size, 32 bytes sha256 }
// and nothing after the last entry.
//
// Ownership: plain values. Thread contract: pure functions of their inputs (and the files read).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "slabfarm/scene_bundle.h"
#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm {

inline constexpr uint32_t kBundleManifestVersion = 1;

struct ManifestFile {
  std::string name;
  uint64_t size = 0;
  Sha256 sha256{};  // of the file's bytes: the blob's address
};

struct BundleManifest {
  std::vector<ManifestFile> files;  // the scene file first
};

// The largest encoding `limits` allows (every entry at the longest name): checked before a
// manifest is read or allocated.
uint64_t maxManifestBytes(const BundleLimits& limits = {});

std::vector<uint8_t> encodeManifest(const BundleManifest& manifest);

// Every rule checked: magic, version, counts, truncation, trailing bytes, names
// (checkRelativeName, no repeats, no name below another's file), the files' total size under
// limits.maxBytes. Errors are one line: "manifest: entry 2 of 3: name '../x': a '..' component".
Result<BundleManifest> decodeManifest(std::span<const uint8_t> bytes, const BundleLimits& limits = {});

// The size of the archive (scene_bundle.h's format) the manifest's files pack into.
uint64_t manifestArchiveSize(const BundleManifest& manifest);

// A scene as the client submits it: its manifest (encoded, with its SHA-256), the files on disk
// behind each entry, and the archive the same files would make (what an older worker fetches).
struct SceneManifest {
  BundleManifest manifest;
  std::vector<uint8_t> bytes;  // encodeManifest(manifest)
  Sha256 sha256{};             // of `bytes`
  std::vector<std::filesystem::path> paths;  // paths[i]: where manifest.files[i] was read
  Sha256 archiveSha256{};
  uint64_t archiveSize = 0;
  std::string sceneName;
  std::vector<std::string> warnings;  // referenced files that do not exist (left out)
};

// Loads the scene, collects the files it references (as makeSceneBundle does) and hashes each
// file once, into its blob hash and into the archive's. Errors as makeSceneBundle's.
Result<SceneManifest> makeSceneManifest(const std::filesystem::path& scenePath, const BundleLimits& limits = {});

}  // namespace slabfarm
