// tests/app/cli_support.hpp — runs the `flexframe` executable (FLEXFRAME_EXE, set by CMake) as a
// user would, bounded in time, and captures its exit status and output.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace flexframe::test {

struct CliOutput {
  int status;  ///< exit status; 124 when `timeout` ended the run, 128 + n for signal n
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A scratch path unique to the running test: TempDir/<suite>_<test><suffix>.
inline std::string scratch(const std::string& suffix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  return ::testing::TempDir() + name + suffix;
}

/// `flexframe <args>` through the shell, ended after `seconds` (coreutils timeout); `prefix`
/// runs in the same shell first (e.g. "ulimit -v 300000; ").
inline CliOutput run_cli(const std::string& args, int seconds = 120,
                         const std::string& prefix = "") {
  const std::string base = scratch("");
  const std::string cmd = prefix + "timeout " + std::to_string(seconds) + " " + FLEXFRAME_EXE +
                          " " + args + " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(cmd.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return {code, slurp(base + ".out"), slurp(base + ".err")};
}

/// Starts `flexframe args` in the background, stdout and stderr to `log`; returns its pid.
inline pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(FLEXFRAME_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (!std::freopen(log.c_str(), "w", stdout) || !std::freopen(log.c_str(), "a", stderr))
      _exit(99);
    execv(FLEXFRAME_EXE, argv.data());
    _exit(98);
  }
  return pid;
}

/// Waits up to `seconds` for the process; its exit status, or -1 if it is still running.
inline int wait_for(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

}  // namespace flexframe::test
