// slabfarm --version [--json]: this build's version, git commit, build type, Embree ISA and the
// wire libraries' versions, one `name: value` line each, or one JSON object with the same keys
// for scripts (farm's build_info.h; docs/packaging.md "Version").
// Without --version a subcommand is still required, with the same error CLI11 gave before.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "slabfarm/build_info.h"
#include "slabfarm/frame_renderer.h"

namespace slabfarm::cli {
namespace {

struct VersionOption {
  bool version = false;
  bool json = false;
};

int runVersion(const VersionOption& o) {
  // threads 0: the device's default; only its ISA is read.
  Result<std::string> isa = rayTracingIsa(0);
  const auto fields = buildInfoFields(thisBuild(isa.ok() ? isa.value() : std::string()));
  if (o.json) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const auto& [name, value] : fields) j[name] = value;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (const auto& [name, value] : fields) std::printf("%s: %s\n", name.c_str(), value.c_str());
  }
  return 0;
}

}  // namespace

void addVersionOption(CLI::App& app, CommandRun& run) {
  auto o = std::make_shared<VersionOption>();
  CLI::Option* version = app.add_flag("--version", o->version, "print the build's version, commit, ISA and libraries, then exit");
  app.add_flag("--json", o->json, "with --version: one JSON object")->needs(version);
  app.require_subcommand(0, 1);
  app.callback([o, &app, &run] {
    if (o->version) {
      run = [o] { return runVersion(*o); };
      return;
    }
    if (app.get_subcommands().empty()) throw CLI::RequiredError("A subcommand");
  });
}

}  // namespace slabfarm::cli
