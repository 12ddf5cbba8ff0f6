// OutputRoots: the folders the master writes jobs' outputs into (--output-root, repeatable; by
// default <spool>/outputs), and the resolution of a job's output pattern beneath one of them
// (docs/output-roots.md). A pattern is absolute (under a root, as given or as its real path) or
// relative (to the first root); `..` is refused anywhere. Its folder is opened beneath the
// root's descriptor with openat2(RESOLVE_BENEATH | RESOLVE_NO_MAGICLINKS), so a symlink leading
// out of the root is refused (where the kernel lacks openat2: a walk that opens every component
// with O_NOFOLLOW, refusing every symlink). Each frame's file must be absent or a regular file
// (a symlink as the file is refused). The folder stays open: the job creates every file through
// its descriptor (OutputFolder), so a symlink swapped in after the submit redirects nothing.
// Errors are one line naming the pattern and the component that failed.
//
// Ownership: OutputRoots owns the roots' descriptors; a ResolvedOutput owns its folder's.
// Thread contract: OutputRoots is immutable after open(): resolve() may run on any thread, at
// the same time as others (a few system calls per component and per frame, no file read).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "slabfarm/output_folder.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

// How a folder is opened beneath its root: openat2 where the kernel has it (falling back to the
// walk on ENOSYS), or the O_NOFOLLOW walk always (tests of the fallback).
enum class BeneathOpen { kOpenat2, kNoFollowWalk };

// The one root of a master given none: <spool>/outputs.
inline std::filesystem::path defaultOutputRoot(const std::filesystem::path& spool) { return spool / "outputs"; }

struct ResolvedOutput {
  std::unique_ptr<OutputFolder> folder;  // the output's folder, opened beneath its root
  std::string filePattern;               // the file name's pattern (one component; '#' for frames)
  // The absolute pattern as the master writes it (the root's real path + the folder + the file):
  // what outputs, logs and the Proc phase's PSD name show.
  std::string pattern() const { return (folder->path() / filePattern).string(); }
};

class OutputRoots {
 public:
  // Each folder created when missing and opened; the first is the one relative patterns use.
  // Errors: an empty list, a folder that cannot be created or opened (named).
  static Result<OutputRoots> open(const std::vector<std::filesystem::path>& folders,
                                  BeneathOpen how = BeneathOpen::kOpenat2);

  // `pattern` resolved beneath a root, and frames [first, last]'s files checked (absent or
  // regular files); several frames name their files as frameOutputPath does.
  Result<ResolvedOutput> resolve(const std::string& pattern, int32_t first, int32_t last) const;

  // The roots' real paths, in order (for messages and the docs' "which folder").
  std::vector<std::filesystem::path> paths() const;

 private:
  struct Root {
    std::filesystem::path given;  // absolute, as the operator wrote it
    std::filesystem::path real;   // its canonical path
    OutputFolder folder;
  };
  std::vector<Root> roots_;
  BeneathOpen how_ = BeneathOpen::kOpenat2;
};

}  // namespace slabfarm::master
