// The thumbnails' part of the master's spool (docs/monitor.md): `<spool>/thumbs/JOB/FRAME.png`,
// written by the frame writer thread after each frame (JobAssembler::writeFrame), served by the
// HTTP side as `GET /thumbs/JOB/FRAME.png`, removed with their job's journal rows (at start, for
// jobs the journal no longer has). The URL's part is parsed strictly — a job id the scheduler
// could have made (`j` and digits) and a frame number written the way thumbnailPath writes it
// (no sign but a leading '-', no leading zeros), nothing else — so no request can name a file
// outside the thumbnails' folder or two names the same file.
// Thread contract: the path functions are pure (no file touched); readThumbnailForUrl reads one
// file, from any thread; removeThumbnailsExcept runs at start, before the socket is bound (like
// the journal's resume).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <string_view>

#include "slabfarm/status.h"

namespace slabfarm::master {

// <spool>/thumbs: every job's thumbnails.
std::filesystem::path thumbnailFolder(const std::filesystem::path& spool);
// <spool>/thumbs/JOB/FRAME.png, FRAME in decimal.
std::filesystem::path thumbnailPath(const std::filesystem::path& spool, const std::string& job, int32_t frame);
// The link the monitor page (served at `/`) uses: "thumbs/JOB/FRAME.png", relative, so that a
// page saved to a file finds thumbnails beside it too; "" for a job id the route refuses.
std::string thumbnailUrl(const std::string& job, int32_t frame);

// A request's path ("/thumbs/JOB/FRAME.png", no query) as the file thumbnailPath names, or
// kInvalidArgument naming the path and what is wrong with it. Whether the file exists is the
// caller's question (a frame not written yet has none: 404).
Result<std::filesystem::path> thumbnailPathForUrl(const std::filesystem::path& spool, std::string_view urlPath);

// The bytes of the thumbnail a request names, for the HTTP side's `GET /thumbs/...` (one call:
// 200 `image/png` with them, else 404): thumbnailPathForUrl's refusal, or kIoError naming the
// file when it is not there (a frame not written yet), not a regular file (a link is not
// followed) or over kMaxThumbnailBytes (checked before reading). Runs on the HTTP threads.
inline constexpr uint64_t kMaxThumbnailBytes = 4u << 20;  // a 256x256 RGB PNG is under 200 KiB
Result<std::string> readThumbnailForUrl(const std::filesystem::path& spool, std::string_view urlPath);

// Removes the thumbnail folders of every job not in `jobs` (the journal's: active and kept
// ended ones), and anything else in <spool>/thumbs; logs each removal and each failure.
void removeThumbnailsExcept(const std::filesystem::path& spool, const std::set<std::string>& jobs,
                            const std::function<void(const std::string&)>& log);

}  // namespace slabfarm::master
