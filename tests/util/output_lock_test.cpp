// Output locks: taken in every usable lock folder (a missing $TMPDIR is skipped, never the lock),
// beside the output when no folder is usable, refused while another process holds one, removed
// when released, and lock files nobody holds (a killed run's) cleaned by the next run.
#include "saunter/util/output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;

std::size_t files_in(const fs::path& dir) {
  if (!fs::is_directory(dir)) return 0;
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
}

// A child process that takes the lock of `out` under `bases` and holds it until the returned pipe
// is closed; the parent reads one byte once it is held ('1') or refused ('0').
struct Holder {
  pid_t pid = -1;
  int release_fd = -1;
  char state = '?';
  Holder(const fs::path& out, const std::vector<fs::path>& bases) {
    int ready[2], release[2];
    if (::pipe(ready) != 0 || ::pipe(release) != 0) return;
    pid = ::fork();
    if (pid == 0) {
      ::close(ready[0]);
      ::close(release[1]);
      char c = '1';
      try {
        OutputLock lock("out", out, bases);
        (void)!::write(ready[1], &c, 1);
        (void)!::read(release[0], &c, 1);  // until the parent closes its end
      } catch (const OptionError&) {
        c = '0';
        (void)!::write(ready[1], &c, 1);
      }
      ::_exit(0);
    }
    ::close(ready[1]);
    ::close(release[0]);
    release_fd = release[1];
    (void)!::read(ready[0], &state, 1);
    ::close(ready[0]);
  }
  ~Holder() { end(); }
  void end() {
    if (release_fd >= 0) ::close(release_fd);
    release_fd = -1;
    if (pid > 0) ::waitpid(pid, nullptr, 0);
    pid = -1;
  }
};

TEST(OutputLock, IsTakenInEveryUsableFolderSkipsAMissingOneAndIsRemovedWhenReleased) {
  const test::TempDir tmp("lock_folders");
  const fs::path a = tmp.path() / "runtime", b = tmp.path() / "tmp", missing = tmp.path() / "no-such-folder";
  fs::create_directories(a);
  fs::create_directories(b);
  const fs::path out = tmp.path() / "out.csv";
  {
    const OutputLock lock("out", out, {a, missing, b});
    ASSERT_EQ(lock.files().size(), 2u);
    EXPECT_EQ(files_in(a / "saunter-locks"), 1u);
    EXPECT_EQ(files_in(b / "saunter-locks"), 1u);
    EXPECT_FALSE(fs::exists(missing));
    // Another process on the same output is refused, whichever of the folders it shares.
    EXPECT_EQ(Holder(out, {missing, b}).state, '0');
    EXPECT_EQ(Holder(out, {a}).state, '0');
    // In this process a second job on the same output is its own business.
    const OutputLock again("out", out, {a, b});
    EXPECT_EQ(Holder(tmp.path() / "other.csv", {a, b}).state, '1');
  }
  // Released: no lock file stays behind, and the output is free again.
  EXPECT_EQ(files_in(a / "saunter-locks"), 0u);
  EXPECT_EQ(files_in(b / "saunter-locks"), 0u);
  EXPECT_EQ(Holder(out, {a, b}).state, '1');
  EXPECT_EQ(files_in(b / "saunter-locks"), 0u);
}

TEST(OutputLock, WithNoUsableFolderIsTakenBesideTheOutputNeverSkipped) {
  const test::TempDir tmp("lock_beside");
  const fs::path out = tmp.path() / "run" / "out.csv";
  const fs::path beside = tmp.path() / "run" / ".out.csv.saunter-lock";
  {
    const OutputLock lock("out", out, {tmp.path() / "missing", "/no/such/folder"});
    ASSERT_EQ(lock.files().size(), 1u);
    EXPECT_EQ(lock.files()[0], beside);
    EXPECT_TRUE(fs::exists(beside));
    EXPECT_EQ(Holder(out, {}).state, '0');
  }
  EXPECT_FALSE(fs::exists(beside));
  EXPECT_EQ(Holder(out, {}).state, '1');
  EXPECT_FALSE(fs::exists(beside));
}

TEST(OutputLock, AMissingTmpdirStillLocksInTheDefaultFolders) {
  const test::TempDir tmp("lock_tmpdir");
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", "/no/such/folder/at/all", 1);
  const auto bases = default_lock_bases();
  const fs::path out = tmp.path() / "out.csv";
  {
    const OutputLock lock("out", out);
    EXPECT_FALSE(lock.files().empty());
    EXPECT_EQ(Holder(out, bases).state, '0');
  }
  EXPECT_EQ(Holder(out, bases).state, '1');
  if (old) ::setenv("TMPDIR", saved.c_str(), 1);
  else ::unsetenv("TMPDIR");
}

TEST(OutputLock, LockFilesNobodyHoldsAreCleanedAndHeldOnesAreNot) {
  const test::TempDir tmp("lock_stale");
  const fs::path base = tmp.path() / "base", dir = base / "saunter-locks";
  fs::create_directories(dir);
  Holder live(tmp.path() / "live.csv", {base});
  ASSERT_EQ(live.state, '1');
  // 1,500 lock files of runs that were killed (no process holds them), beside the live run's.
  for (int i = 0; i < 1500; ++i) std::ofstream(dir / ("stale" + std::to_string(i) + ".lock"));
  std::ofstream(dir / "notes.txt") << "not a lock";
  EXPECT_EQ(files_in(dir), 1502u);
  {
    const OutputLock lock("out", tmp.path() / "out.csv", {base});
    EXPECT_EQ(files_in(dir), 3u);  // the live run's, this one's, and the file that is no lock
  }
  EXPECT_EQ(files_in(dir), 2u);
  live.end();
  EXPECT_EQ(files_in(dir), 1u);
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
}

// Another run's sweep holds a free lock file for a moment (to see whether it is stale): a run
// taking that lock then waits for it instead of taking it for a running run's (the suite once
// refused a golden run so).
TEST(OutputLock, ALockFileHeldForAMomentByAnotherRunsSweepIsWaitedFor) {
  const test::TempDir tmp("lock_sweep_race");
  const fs::path base = tmp.path() / "base", out = tmp.path() / "out.csv";
  fs::create_directories(base);
  fs::path file;
  {
    const OutputLock probe("out", out, {base});
    file = probe.files().at(0);
  }
  std::ofstream(file).close();  // a lock file nobody holds, as a killed run leaves it
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(file.c_str(), O_RDONLY);
    ::flock(fd, LOCK_EX);
    (void)!::write(ready[1], "1", 1);
    ::usleep(20000);  // a slow sweep (a real one holds a file for microseconds)
    ::unlink(file.c_str());
    ::_exit(0);
  }
  char c = 0;
  (void)!::read(ready[0], &c, 1);
  EXPECT_NO_THROW({ const OutputLock lock("out", out, {base}); });
  ::waitpid(pid, nullptr, 0);
  ::close(ready[0]);
  ::close(ready[1]);
}

}  // namespace
}  // namespace saunter
