// Relative names: the file names that come from outside the worker's own folders — scene
// bundle entries (from the master) and files shaders wrote into a staging folder (going to the
// master) — checked so that joining one to a folder can never leave that folder.
// Pure functions; thread-safe.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "slabfarm/status.h"

namespace slabfarm {

// The longest relative name accepted (bytes) and the longest single component (NAME_MAX).
inline constexpr size_t kMaxRelativeNameBytes = 1024;
inline constexpr size_t kMaxNameComponentBytes = 255;

// OK, or why `name` is not a plain relative path: empty, longer than kMaxRelativeNameBytes,
// absolute, a '\' (a Windows separator here is a trap, not a character), a control byte, an
// empty component ("a//b", a trailing '/'), a "." or ".." component, a component longer than
// kMaxNameComponentBytes. The message quotes the name printably ("name '../x': a '..' component").
Status checkRelativeName(std::string_view name);

// The name with control bytes shown as '?', in quotes: safe in a one-line message.
std::string quotedName(std::string_view name);

}  // namespace slabfarm
