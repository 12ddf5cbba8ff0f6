// ScratchDir: a benchmark's private temporary folder (mkdtemp under the system temp folder),
// removed with everything in it when the ScratchDir goes, unless asked to keep it (--keep-dir).
// Owns the folder; single-threaded use.
#pragma once

#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

namespace slabfarm::bench {

class ScratchDir {
 public:
  // `prefix`: the folder's name before the random part ("slabfarm-psd-bench").
  ScratchDir(const std::string& prefix, bool keep) : keep_(keep) {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~ScratchDir() {
    if (path_.empty()) return;
    std::error_code ec;
    if (keep_) std::printf("kept %s\n", path_.c_str());
    else std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  // Empty when the folder could not be made.
  const std::filesystem::path& path() const { return path_; }

 private:
  bool keep_;
  std::filesystem::path path_;
};

}  // namespace slabfarm::bench
