// Where the master keeps its frames' thumbnails (docs/monitor.md): `<spool>/thumbs/JOB/FRAME.png`,
// written by the frame writer thread after each frame (JobAssembler::writeFrame), served by the
// HTTP side as `GET /thumbs/JOB/FRAME.png`. The URL's part is parsed strictly — a job id the
// scheduler could have made (`j` and digits) and a frame number written the way
// thumbnailPath writes it (no sign but a leading '-', no leading zeros), nothing else — so no
// request can name a file outside the thumbnails' folder or two names the same file.
// Thread contract: pure functions (no file is touched).
#pragma once

#include <cstdint>
#include <filesystem>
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

}  // namespace slabfarm::master
