// SlabCutFile (slab_cut_file.h).
#include "slab_cut_file.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "slabfarm/atomic_file.h"

namespace slabfarm::master {

namespace fs = std::filesystem;

namespace {

constexpr const char* kHeader = "slabfarm slab cut 1";

}  // namespace

Status writeSlabCut(const fs::path& file, const std::vector<SlabSpec>& slabs) {
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) return Status::ioError(file.parent_path().string() + ": cannot create the folder: " + ec.message());
  Result<std::unique_ptr<AtomicFile>> out = AtomicFile::create(file);
  if (!out.ok()) return out.status();
  std::string text = std::string(kHeader) + "\n";
  for (const SlabSpec& s : slabs) {
    char line[96];
    std::snprintf(line, sizeof line, "%u %u %.17g\n", s.y0, s.y1, s.cost);
    text += line;
  }
  out.value()->write(text.data(), text.size());
  return out.value()->commit();
}

Result<std::vector<SlabSpec>> readSlabCut(const fs::path& file, uint32_t height) {
  const std::string name = file.string();
  std::error_code ec;
  const uintmax_t size = fs::file_size(file, ec);
  if (ec) return Status::ioError(name + ": " + ec.message());
  if (size > 64 + uintmax_t(height) * 64) return Status::corrupt(name + ": " + std::to_string(size) + " bytes: too big a cut");
  std::ifstream in(file);
  std::string line;
  if (!std::getline(in, line) || line != kHeader) return Status::corrupt(name + ": line 1: not \"" + kHeader + "\"");
  std::vector<SlabSpec> slabs;
  for (int number = 2; std::getline(in, line); ++number) {
    const std::string where = name + ": line " + std::to_string(number) + ": ";
    std::istringstream fields(line);
    SlabSpec s;
    std::string rest;
    if (!(fields >> s.y0 >> s.y1 >> s.cost) || (fields >> rest)) return Status::corrupt(where + "not \"y0 y1 cost\"");
    if (s.y0 != (slabs.empty() ? 0 : slabs.back().y1) || s.y1 <= s.y0 || s.y1 > height)
      return Status::corrupt(where + "rows " + std::to_string(s.y0) + "-" + std::to_string(s.y1) +
                             ": do not continue the cut within " + std::to_string(height) + " rows");
    if (!std::isfinite(s.cost) || s.cost < 0) return Status::corrupt(where + "a cost not finite and >= 0");
    slabs.push_back(s);
  }
  if (slabs.empty() || slabs.back().y1 != height)
    return Status::corrupt(name + ": the cut does not reach row " + std::to_string(height));
  return slabs;
}

}  // namespace slabfarm::master
