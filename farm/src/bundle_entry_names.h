// EntryNames: the one rule for the names of a bundle's entries, shared by the archive reader
// (scene_bundle.cpp) and the manifest reader (bundle_manifest.cpp): a name must not repeat an
// earlier entry's, be a folder of one, or lie below one (a file cannot also be a folder).
// checkRelativeName is the caller's, first. Ownership: plain value. Thread contract: one thread.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "slabfarm/status.h"

namespace slabfarm {

// The names seen so far: name -> entry number (1-based), of files and of the folders above them.
struct EntryNames {
  std::map<std::string, uint32_t> files, folders;
};

// OK and `name` recorded as the next entry, or why it clashes ("entry 3 of 4: name 'a' repeats
// entry 1", `where` first; kCorrupt).
Status checkNameFree(const std::string& name, const std::string& where, EntryNames& seen);

}  // namespace slabfarm
