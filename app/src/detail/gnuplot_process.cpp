#include "gnuplot_process.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <sstream>

namespace saunter::app::detail {
namespace {

namespace fs = std::filesystem;

bool executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

std::optional<fs::path> on_path(const std::string& name) {
  if (name.find('/') != std::string::npos) return executable(name) ? std::optional<fs::path>(name) : std::nullopt;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (executable(p)) return p;
  }
  return std::nullopt;
}

}  // namespace

std::optional<fs::path> find_gnuplot() {
  if (const char* env = std::getenv("SAUNTER_GNUPLOT"); env && *env) return on_path(env);
  return on_path("gnuplot");
}

ProcessOutcome run_process(const fs::path& exe, const std::vector<std::string>& args, const fs::path& dir) {
  ProcessOutcome out;
  int err_pipe[2];
  if (::pipe(err_pipe) != 0) {
    out.errors = std::string("cannot create a pipe: ") + std::strerror(errno);
    return out;
  }
  std::vector<std::string> argv_s{exe.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    out.errors = std::string("cannot start ") + exe.string() + ": " + std::strerror(errno);
    return out;
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    const int null_fd = ::open("/dev/null", O_RDWR);
    if (null_fd >= 0) {
      ::dup2(null_fd, 0);
      ::dup2(null_fd, 1);
    }
    ::dup2(err_pipe[1], 2);
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    if (!dir.empty() && ::chdir(dir.c_str()) != 0) ::_exit(126);
    ::execv(argv[0], argv.data());
    static const char msg[] = "cannot execute gnuplot\n";
    [[maybe_unused]] const auto n = ::write(2, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::close(err_pipe[1]);
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(err_pipe[0], buf, sizeof buf);
    if (n > 0) out.errors.append(buf, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR) break;
  }
  ::close(err_pipe[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string gnuplot_error_line(const std::string& errors) {
  static const std::regex located(R"(line [0-9]+:)");
  std::stringstream ss(errors);
  std::string line, first, warning;
  while (std::getline(ss, line)) {
    const bool is_warning = line.find("warning:") != std::string::npos || line.rfind("Warning:", 0) == 0;
    if (std::regex_search(line, located) && !is_warning) return line;
    if (is_warning && warning.empty()) warning = line;
    if (!is_warning && first.empty() && line.find_first_not_of(" \t^") != std::string::npos) first = line;
  }
  return !first.empty() ? first : !warning.empty() ? warning : "(no message)";
}

}  // namespace saunter::app::detail
