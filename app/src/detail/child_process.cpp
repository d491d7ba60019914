#include "child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#if defined(__linux__)
#include <sys/prctl.h>
#endif

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace saunter::app::detail {
namespace {

namespace fs = std::filesystem;

bool executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// PATH, or when it is unset the default search path of POSIX, confstr(_CS_PATH) ("/bin:/usr/bin"
// on glibc), which is what execvp searches then.
std::string search_path() {
  if (const char* path = std::getenv("PATH")) return path;
  const std::size_t n = ::confstr(_CS_PATH, nullptr, 0);
  if (n == 0) return "/bin:/usr/bin";
  std::string p(n, '\0');
  ::confstr(_CS_PATH, p.data(), n);
  p.resize(n - 1);  // n counts the terminating NUL
  return p;
}

// In the child: stdin and stdout from the files of `io` (or /dev/null), stderr into the pipe.
// Only async-signal-safe calls; false if a file cannot be opened.
bool redirect(const char* in, const char* out, int err_fd) {
  const int i = ::open(in, O_RDONLY);
  const int o = ::open(out, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (i < 0 || o < 0) return false;
  ::dup2(i, 0);
  ::dup2(o, 1);
  ::dup2(err_fd, 2);
  return true;
}

// Reads fd to its end, looking at `stop` every 0.1 s (null: blocks); false if stop was set first.
bool read_all(int fd, std::string& s, const std::atomic<bool>* stop) {
  char buf[4096];
  for (;;) {
    if (stop) {
      if (stop->load()) return false;
      pollfd p{fd, POLLIN, 0};
      const int k = ::poll(&p, 1, 100);
      if (k == 0 || (k < 0 && errno == EINTR)) continue;
    }
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) s.append(buf, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR) break;
  }
  return true;
}

// Waits for the child; `kill_it`: SIGTERM first, SIGKILL if it is still there a second later.
int reap(pid_t pid, bool kill_it) {
  int status = 0;
  if (kill_it) {
    ::kill(pid, SIGTERM);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (std::chrono::steady_clock::now() < until) {
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid || (r < 0 && errno != EINTR)) return status;
      ::usleep(10000);
    }
    ::kill(pid, SIGKILL);
  }
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

std::optional<fs::path> find_executable(const std::string& name) {
  if (name.find('/') != std::string::npos) return executable(name) ? std::optional<fs::path>(name) : std::nullopt;
  std::stringstream dirs(search_path());
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (executable(p)) return p;
  }
  return std::nullopt;
}

ProcessOutcome run_process(const fs::path& exe, const std::vector<std::string>& args, const fs::path& dir,
                           const ProcessStreams& io, const std::atomic<bool>* stop) {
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
  // Everything the child needs, made before fork: it may call only async-signal-safe functions.
  const std::string in = io.stdin_from.empty() ? "/dev/null" : io.stdin_from.string();
  const std::string to = io.stdout_to.empty() ? "/dev/null" : io.stdout_to.string();
  const std::string failed = "cannot execute " + exe.filename().string() + "\n";
  [[maybe_unused]] const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    out.errors = std::string("cannot start ") + exe.string() + ": " + std::strerror(errno);
    return out;
  }
  if (pid == 0) {
#if defined(__linux__)
    // Dies with the thread that waits for it; if that is already gone, at once.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
#endif
    if (!redirect(in.c_str(), to.c_str(), err_pipe[1])) ::_exit(127);
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    if (!dir.empty() && ::chdir(dir.c_str()) != 0) ::_exit(126);
    ::execv(argv[0], argv.data());
    [[maybe_unused]] const auto n = ::write(2, failed.data(), failed.size());
    ::_exit(127);
  }
  ::close(err_pipe[1]);
  out.stopped = !read_all(err_pipe[0], out.errors, stop);
  ::close(err_pipe[0]);
  const int status = reap(pid, out.stopped);
  out.exit_code = !out.stopped && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

}  // namespace saunter::app::detail
