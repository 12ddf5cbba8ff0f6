// OutputFolder and OutputTarget: where an output file is created.
//
// An OutputFolder is a folder held open as a directory descriptor: files created through it
// (AtomicFile: the temporary, its rename into place) are named relative to the descriptor, so
// a path component swapped for a symlink after the folder was opened cannot redirect a write
// (the master's output roots, docs/output-roots.md). An OutputTarget is one file: a plain path
// (its folder looked up by name when the file is created, as every in-process render does), or
// a plain name inside an OutputFolder.
// Ownership: OutputFolder owns its descriptor (closed by the destructor; move-only). An
// OutputTarget borrows its folder, which must outlive the files created through the target.
// Thread contract: an OutputFolder is immutable after construction; any thread may create files
// through it at the same time (the kernel's *at calls).
#pragma once

#include <filesystem>
#include <string>

namespace slabfarm {

class OutputFolder {
 public:
  // Takes ownership of `fd`, a directory opened by the caller; `path` is how messages name it.
  OutputFolder(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  ~OutputFolder();
  OutputFolder(OutputFolder&& other) noexcept : fd_(other.fd_), path_(std::move(other.path_)) { other.fd_ = -1; }
  OutputFolder& operator=(OutputFolder&& other) noexcept;
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  int fd() const { return fd_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  int fd_ = -1;
  std::filesystem::path path_;
};

class OutputTarget {
 public:
  // A plain path (implicit: every writer that took a path takes a target).
  OutputTarget(std::filesystem::path path) : path_(std::move(path)) {}  // NOLINT(google-explicit-constructor)
  OutputTarget(const std::string& path) : path_(path) {}                // NOLINT(google-explicit-constructor)
  OutputTarget(const char* path) : path_(path) {}                       // NOLINT(google-explicit-constructor)
  // `name` (one component: the caller checked it) inside `folder`.
  OutputTarget(const OutputFolder& folder, const std::string& name) : folder_(&folder), path_(folder.path() / name) {}

  const OutputFolder* folder() const { return folder_; }  // null for a plain path
  // The file's path: for messages, and the file itself when there is no folder.
  const std::filesystem::path& path() const { return path_; }

 private:
  const OutputFolder* folder_ = nullptr;
  std::filesystem::path path_;
};

}  // namespace slabfarm
