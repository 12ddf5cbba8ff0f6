// `slabfarm sample OUT.psd`: writes the PSD writer's sample document (psd_sample.h).
#include <memory>

#include "commands.h"
#include "slabfarm/psd_sample.h"

namespace slabfarm::cli {

void addSampleCommand(CLI::App& app, CommandRun& run) {
  struct Options {
    std::string output;
    uint32_t size = 512;
    int depth = 8;
    std::string format = "auto";
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("sample", "write the PSD writer's sample document");
  cmd->add_option("output", o->output, "output .psd/.psb path")->required();
  cmd->add_option("--size", o->size, "canvas side in pixels")->check(CLI::Range(16u, 300000u));
  cmd->add_option("--depth", o->depth, "bits per channel")->check(CLI::IsMember({8, 16, 32}));
  cmd->add_option("--format", o->format, "psd, psb or auto")->check(CLI::IsMember({"psd", "psb", "auto"}));
  cmd->callback([o, &run] {
    run = [o] {
      PsdWriteOptions options;
      options.format = o->format == "psd" ? PsdFormat::kPsd
                       : o->format == "psb" ? PsdFormat::kPsb : PsdFormat::kAutomatic;
      Status s = writeSamplePsd(o->output, o->size, o->depth, options);
      return s.isOk() ? 0 : reportError(s);
    };
  });
}

}  // namespace slabfarm::cli
