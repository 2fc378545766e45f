#pragma once
// Test helpers: run the pneushield CLI as a child process (fork + execv, no shell), so tests drive
// the real binary with its exit codes and signals, and make scratch folders. The binary is the one
// CMake built (PNEUSHIELD_CLI); the environment variable PNEUSHIELD_TEST_CLI points the tests at
// another one (e.g. an installed pneushield).
#include <fcntl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace pneushield::testing {

namespace fs = std::filesystem;

inline std::string CliPath() {
  const char* override_path = std::getenv("PNEUSHIELD_TEST_CLI");
  return override_path && *override_path ? override_path : PNEUSHIELD_CLI;
}

inline std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

struct CliResult {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;
  std::string out, err;
  std::string Describe() const {
    return "exit " + std::to_string(exit_code) + (signal ? " signal " + std::to_string(signal) : "") +
           "\n--- stdout ---\n" + out + "--- stderr ---\n" + err;
  }
};

// Starts `pneushield args...` in workdir; stdout/stderr go to log_prefix.out / log_prefix.err.
inline pid_t StartCli(const std::vector<std::string>& args, const fs::path& workdir, const fs::path& log_prefix) {
  const std::string cli = CliPath();
  const std::string out_path = log_prefix.string() + ".out", err_path = log_prefix.string() + ".err";
  std::vector<std::string> argv_storage = {cli};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out < 0 || err < 0 || ::chdir(workdir.c_str()) != 0) ::_exit(127);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::execv(cli.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

inline CliResult WaitCli(pid_t pid, const fs::path& log_prefix) {
  CliResult result;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) break;
  }
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  result.out = ReadText(log_prefix.string() + ".out");
  result.err = ReadText(log_prefix.string() + ".err");
  return result;
}

inline CliResult RunCli(const std::vector<std::string>& args, const fs::path& workdir, const fs::path& log_prefix) {
  return WaitCli(StartCli(args, workdir, log_prefix), log_prefix);
}

// A fresh scratch folder per test, removed when the test passed (kept for inspection otherwise).
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = fs::temp_directory_path() / ("pneushield_test_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    if (!::testing::Test::HasFailure()) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

// A small sweep for tests: 3 design variables (subunit_count included), 2 frequencies, 1 amplitude,
// 256 samples per period, no plots (gnuplot time is not what these tests measure).
inline nlohmann::json SmallExploreConfig(int count = 24) {
  nlohmann::json config = nlohmann::json::parse(R"({
    "kind": "explore",
    "name": "small_sweep",
    "windshield": {"subunit_count": 5},
    "solver": {"samples_per_period": 256},
    "output": {"plots": false},
    "explore": {
      "variables": {"orifice_diameter_m": [0.001, 0.003], "aux_volume_m3": [0.002, 0.008], "subunit_count": [3, 6]},
      "sampler": {"type": "sobol", "count": 24, "seed": 11},
      "metrics": {"frequencies_Hz": [1.0, 2.0], "amplitudes_m": [0.001]}
    }
  })");
  config["explore"]["sampler"]["count"] = count;
  return config;
}

}  // namespace pneushield::testing
