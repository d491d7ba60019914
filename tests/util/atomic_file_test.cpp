// Atomic outputs: a failed write leaves the earlier file intact and names it; temporaries of killed
// runs are removed by the next write beside them, those of running processes are not.
#include "saunter/util/atomic_file.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "saunter/util/io_error.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("saunter_atomic_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  fs::path dir_;
};

// The pid of a process that has exited (and been reaped).
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST_F(AtomicFileTest, TemporariesOfDeadProcessesAreRemovedThoseOfLiveOnesKept) {
  const fs::path out = dir_ / "o.csv";
  const fs::path stale = dir_ / ("o.csv.tmp." + std::to_string(dead_pid()));
  const fs::path live = dir_ / ("o.csv.tmp." + std::to_string(::getppid()));
  const fs::path other = dir_ / ("p.csv.tmp." + std::to_string(dead_pid()));  // another output's
  const fs::path not_ours = dir_ / "o.csv.tmp.notes";
  for (const auto& p : {stale, live, other, not_ours}) std::ofstream(p) << "x";
  write_file_atomically(out, "a,b\n");
  EXPECT_EQ(slurp(out), "a,b\n");
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(not_ours));
}

TEST_F(AtomicFileTest, AWriteThatFailsPartWayLeavesTheEarlierFileAndNamesIt) {
  const fs::path out = dir_ / "o.csv";
  write_file_atomically(out, "earlier\n");
  // A file-size limit stands in for a full disk: writes past it fail (EFBIG) once SIGXFSZ is ignored.
  ::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string error;
  try {
    write_file_atomically(out, std::string(1 << 20, 'x'));
  } catch (const IoError& e) {
    error = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, SIG_DFL);
  EXPECT_NE(error.find(out.string()), std::string::npos) << error;
  EXPECT_NE(error.find("write failed"), std::string::npos) << error;
  EXPECT_EQ(slurp(out), "earlier\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1) << "a temporary was left";
}

}  // namespace
}  // namespace saunter
