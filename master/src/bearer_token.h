// The HTTP side's bearer token (docs/api.md, "Access"): read from the file --http-token names,
// and compared with a request's `Authorization: Bearer TOKEN` header in constant time (the
// time taken does not tell how much of a guess was right).
// Thread contract: pure functions.
#pragma once

#include <filesystem>
#include <string>

#include "slabfarm/status.h"

namespace slabfarm::master {

inline constexpr size_t kMaxBearerTokenBytes = 4096;

// The file's first line, trailing white space dropped. Errors name the file: unreadable, larger
// than kMaxBearerTokenBytes, empty, or with bytes outside printable ASCII.
Result<std::string> readBearerToken(const std::filesystem::path& file);

// Whether `authorization` (the header's value) is exactly "Bearer " + token.
bool bearerMatches(const std::string& authorization, const std::string& token);

}  // namespace slabfarm::master
