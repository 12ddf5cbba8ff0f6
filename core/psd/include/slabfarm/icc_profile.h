// ICC profiles for the documents' two colour encodings, built with Little CMS 2 (lcms2) and
// stored as image resource 1039 (docs/psd-profile.md): sRGB for sRGB-encoded samples, and the
// sRGB primaries and D65 white with a linear (gamma 1.0) curve for linear samples.
// The bytes are the same on every run and machine: lcms2 stamps the creation time into the
// header, which is set to a fixed date here, and no profile ID is computed.
// Thread contract: pure functions (each call builds its own lcms2 objects).
#pragma once

#include <cstdint>
#include <vector>

#include "slabfarm/status.h"

namespace slabfarm {

enum class IccEncoding { kSrgb, kLinearSrgb };

// The profile's bytes; an lcms2 failure is kIoError naming the profile.
Result<std::vector<uint8_t>> iccProfile(IccEncoding encoding);

}  // namespace slabfarm
