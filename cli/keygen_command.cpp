// slabfarm keygen PATH: a CURVE key pair as PATH.pub and PATH.key (docs/keys.md); the file
// formats are farm's curve_keys.h. Prints the two paths on stdout.
// Exit codes: 0 written; 1 not written (a file exists, cannot write); 2 bad usage.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "slabfarm/curve_keys.h"

namespace slabfarm::cli {
namespace {

struct KeygenCommand {
  std::string path;
  std::string comment;
};

int runKeygen(const KeygenCommand& o) {
  Result<CurveKeyPair> keys = generateCurveKeyPair();
  if (!keys.ok()) return reportError(keys.status());
  if (Status st = writeCurveKeyFiles(o.path, keys.value(), o.comment); !st.isOk()) return reportError(st);
  std::printf("%s.pub\n%s.key\n", o.path.c_str(), o.path.c_str());
  return 0;
}

}  // namespace

void addKeygenCommand(CLI::App& app, CommandRun& run) {
  auto o = std::make_shared<KeygenCommand>();
  CLI::App* cmd = app.add_subcommand("keygen", "make a CURVE key pair: PATH.pub (public) and PATH.key (secret, mode 600)");
  cmd->add_option("path", o->path, "where to write, without the extension")->type_name("PATH")->required();
  cmd->add_option("--comment", o->comment, "a note written on a # line of both files (e.g. who holds the key)")
      ->type_name("TEXT");
  cmd->footer("Never replaces an existing key file. Exit codes: 0 written, 1 not written, 2 bad usage.");
  cmd->callback([o, &run] { run = [o] { return runKeygen(*o); }; });
}

}  // namespace slabfarm::cli
