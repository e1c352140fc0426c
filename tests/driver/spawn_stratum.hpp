#pragma once
// Starting the `stratum` binary (STRATUM_BINARY, set by tests/CMakeLists.txt) as a child process,
// for the tests that signal it (SIGINT/SIGTERM checkpoints: test_restart, test_tunnel_restart).
#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

/// Starts `stratum args...` with stdout+stderr to `log`; returns the pid. Everything the child
/// needs is prepared before fork: between fork and exec only async-signal-safe calls are allowed
/// (other threads of this process may hold the allocator's lock).
inline pid_t spawn_stratum(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(STRATUM_BINARY));
  for (const auto& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string log_path = log.string();
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execv(STRATUM_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}
