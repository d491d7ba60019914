#pragma once
// The saunter executable run as a user runs it, in a fresh temporary directory per test.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <chrono>
#include <functional>
#include <thread>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace saunter::test {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("saunter_cli_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs saunter in the test directory without waiting; returns its pid (the shell execs it, so
  // the pid is saunter's): the Ctrl-C tests signal it.
  pid_t spawn(const std::string& args) const {
    const std::string cmd = "cd '" + dir_.string() + "' && exec '" SAUNTER_EXE "' " + args + " > stdout.txt 2> stderr.txt";
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }
  // Polls `ready` every millisecond for up to 20 s; returns its last value.
  static bool wait_until(const std::function<bool()>& ready) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!ready() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return ready();
  }

  // Sends `signal` (SIGINT: Ctrl-C) to a spawned run and waits for it; code -1 unless it exited
  // (after SIGINT or SIGTERM it must exit, not crash; SIGKILL always gives -1).
  CliRun interrupt(pid_t pid, int signal = SIGINT) const {
    CliRun r;
    if (::kill(pid, signal) != 0) return r;
    int status = 0;
    if (::waitpid(pid, &status, 0) != pid) return r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout.txt");
    r.err = slurp(dir_ / "stderr.txt");
    fs::remove(dir_ / "stdout.txt");
    fs::remove(dir_ / "stderr.txt");
    return r;
  }

  CliRun run(const std::string& args) const {
    const std::string cmd = "cd '" + dir_.string() + "' && '" SAUNTER_EXE "' " + args + " > stdout.txt 2> stderr.txt";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout.txt");
    r.err = slurp(dir_ / "stderr.txt");
    fs::remove(dir_ / "stdout.txt");
    fs::remove(dir_ / "stderr.txt");
    return r;
  }
  // Bad input: exit 2, one line on stderr naming `needle`, no file written.
  void expect_bad_input(const std::string& args, const std::string& needle) const {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("saunter: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << " -> " << r.err;
    EXPECT_TRUE(fs::is_empty(dir_)) << args << " left files behind";
  }
  fs::path dir_;
};

}  // namespace saunter::test
