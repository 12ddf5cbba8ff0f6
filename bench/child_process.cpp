// runChild: spawn, wait and measure an external program (see child_process.h).
#include "child_process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>

extern char** environ;

namespace slabfarm::bench {
namespace {

// This process's environment with extraEnv applied, as the NAME=value strings execve wants.
std::vector<std::string> childEnvironment(
    const std::vector<std::pair<std::string, std::string>>& extraEnv) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    bool replaced = false;
    for (const auto& [name, value] : extraEnv) replaced |= entry.rfind(name + "=", 0) == 0;
    if (!replaced) env.push_back(entry);
  }
  for (const auto& [name, value] : extraEnv) env.push_back(name + "=" + value);
  return env;
}

std::string tailOf(const std::filesystem::path& path, size_t maxBytes) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return text.size() > maxBytes ? text.substr(text.size() - maxBytes) : text;
}

}  // namespace

Result<ChildRun> runChild(const std::vector<std::string>& argv,
                          const std::vector<std::pair<std::string, std::string>>& extraEnv,
                          const std::filesystem::path& logPath) {
  if (argv.empty() || argv[0].empty() || argv[0][0] != '/') {
    return Status::invalidArgument("runChild: argv[0] must be an absolute path");
  }
  std::vector<std::string> env = childEnvironment(extraEnv);
  std::vector<char*> argp, envp;
  for (const std::string& a : argv) argp.push_back(const_cast<char*>(a.c_str()));
  for (std::string& e : env) envp.push_back(e.data());
  argp.push_back(nullptr);
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, logPath.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);

  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argp[0], &actions, nullptr, argp.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) {
    return Status::ioError(argv[0] + ": cannot start: " + std::strerror(err));
  }
  int wstatus = 0;
  rusage usage{};
  while (wait4(pid, &wstatus, 0, &usage) < 0) {
    if (errno != EINTR) return Status::ioError(argv[0] + ": wait failed: " + std::strerror(errno));
  }
  const auto end = std::chrono::steady_clock::now();

  ChildRun run;
  run.exitCode = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  run.seconds = std::chrono::duration<double>(end - start).count();
  run.cpuSeconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                   double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
  run.peakRssKiB = usage.ru_maxrss;
  run.log = tailOf(logPath, 4096);
  return run;
}

}  // namespace slabfarm::bench
