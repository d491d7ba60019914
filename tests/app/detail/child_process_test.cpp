// The one child-process helper of the application layer (gnuplot for plots):
// how it finds an executable, above all when PATH is unset, and where a child's streams go.
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "../../../app/src/detail/child_process.hpp"
#include "../../../app/src/detail/file_text.hpp"
#include "../../../app/src/detail/gnuplot_process.hpp"
#include "scoped_env.hpp"
#include "test_support.hpp"

namespace saunter::app::detail {
namespace {

namespace fs = std::filesystem;

using test::ScopedEnv;

// The first folder of the system's default path (confstr(_CS_PATH)) that holds `name`.
std::optional<fs::path> on_default_path(const std::string& name) {
  std::string path(::confstr(_CS_PATH, nullptr, 0), '\0');
  ::confstr(_CS_PATH, path.data(), path.size());
  path.resize(path.size() - 1);
  std::stringstream dirs(path);
  for (std::string d; std::getline(dirs, d, ':');)
    if (::access((fs::path(d) / name).c_str(), X_OK) == 0) return fs::path(d) / name;
  return std::nullopt;
}

fs::path make_tool(const fs::path& dir, const std::string& name) {
  const fs::path p = dir / name;
  std::ofstream(p) << "#!/bin/sh\nexit 0\n";
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

TEST(ChildProcess, FindsNamesInTheFoldersOfPath) {
  const test::TempDir dir("child_process_path");
  const fs::path tool = make_tool(dir.path(), "saunter-test-tool");
  const ScopedEnv path("PATH", "/nonexistent:" + dir.path().string());
  EXPECT_EQ(find_executable("saunter-test-tool"), tool);
  EXPECT_EQ(find_executable(tool.string()), tool);  // a name with '/' is a path
  EXPECT_FALSE(find_executable("saunter-no-such-tool"));
  EXPECT_FALSE(find_executable(dir.path().string()));  // a folder is not an executable
}

// With PATH unset both launchers search confstr(_CS_PATH), as execvp does: find_executable once
// found nothing then (the study's cmark lookup), gnuplot's searched a list of its own.
TEST(ChildProcess, AnUnsetPathMeansTheSystemDefaultPath) {
  const auto sh = on_default_path("sh");
  ASSERT_TRUE(sh) << "no sh on the default path";
  const test::TempDir dir("child_process_unset");
  make_tool(dir.path(), "saunter-test-tool");
  const ScopedEnv path("PATH", std::nullopt);
  EXPECT_EQ(find_executable("sh"), sh);
  EXPECT_FALSE(find_executable("saunter-test-tool"));  // not in the working folder's stead
  const ScopedEnv gnuplot("SAUNTER_GNUPLOT", "sh");
  EXPECT_EQ(find_gnuplot(), sh);
}

TEST(ChildProcess, RunsWithItsStreamsInFilesAndStderrCaptured) {
  const test::TempDir dir("child_process_run");
  const fs::path in = dir.path() / "in.txt", out = dir.path() / "out.txt";
  std::ofstream(in) << "a line\n";
  const auto sh = find_executable("/bin/sh");
  ASSERT_TRUE(sh);
  const ProcessOutcome r = run_process(*sh, {"-c", "cat; pwd -P >&2; exit 3"}, dir.path(), {in, out});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(file_text(out), "a line\n");
  EXPECT_EQ(fs::path(r.errors.substr(0, r.errors.size() - 1)), fs::canonical(dir.path()));
  // Without files both streams are /dev/null.
  const ProcessOutcome q = run_process(*sh, {"-c", "cat; echo done"}, {});
  EXPECT_EQ(q.exit_code, 0);
  EXPECT_EQ(q.errors, "");
}

}  // namespace
}  // namespace saunter::app::detail
