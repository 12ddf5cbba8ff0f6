// EntryNames (bundle_entry_names.h).
#include "bundle_entry_names.h"

#include "slabfarm/relative_name.h"

namespace slabfarm {

Status checkNameFree(const std::string& name, const std::string& where, EntryNames& seen) {
  const auto i = uint32_t(seen.files.size() + 1);
  if (auto f = seen.files.find(name); f != seen.files.end())
    return Status::corrupt(where + ": name " + quotedName(name) + " repeats entry " + std::to_string(f->second));
  if (auto f = seen.folders.find(name); f != seen.folders.end())
    return Status::corrupt(where + ": name " + quotedName(name) + " is a folder of entry " + std::to_string(f->second));
  for (size_t slash = name.find('/'); slash != std::string::npos; slash = name.find('/', slash + 1)) {
    const std::string folder = name.substr(0, slash);
    if (auto f = seen.files.find(folder); f != seen.files.end())
      return Status::corrupt(where + ": name " + quotedName(name) + " goes below entry " + std::to_string(f->second) +
                             ", a file");
    seen.folders.emplace(folder, i);
  }
  seen.files.emplace(name, i);
  return Status::ok();
}

}  // namespace slabfarm
