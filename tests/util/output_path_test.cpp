// An output replaces regular files only: a device node, a FIFO or a symbolic link at an output
// path is refused before any work, and again at the rename (issue 31, item 6).
#include "saunter/util/output_path.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "saunter/util/atomic_file.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;

std::string refusal(const fs::path& p) {
  try {
    check_output_path("out", p);
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "out");
    return e.reason();
  }
  return "";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(OutputPath, ADeviceNodeIsRefusedNotReplaced) {
  ASSERT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_NE(refusal("/dev/null").find("is a character device"), std::string::npos) << refusal("/dev/null");
  EXPECT_NE(refusal("/dev/full").find("is a character device"), std::string::npos);
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST(OutputPath, AFifoAndASymbolicLinkAreRefused) {
  const test::TempDir dir("output_path_nodes");
  const fs::path fifo = dir.path() / "pipe.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_NE(refusal(fifo).find("is a FIFO"), std::string::npos) << refusal(fifo);

  const fs::path target = dir.path() / "kept.csv", link = dir.path() / "link.csv";
  std::ofstream(target) << "kept\n";
  fs::create_symlink(target, link);
  EXPECT_NE(refusal(link).find("is a symbolic link"), std::string::npos) << refusal(link);
  // A dangling link too: writing through it would create a file elsewhere.
  const fs::path dangling = dir.path() / "dangling.csv";
  fs::create_symlink(dir.path() / "nowhere.csv", dangling);
  EXPECT_NE(refusal(dangling).find("is a symbolic link"), std::string::npos);

  EXPECT_EQ(refusal(target), "");
  EXPECT_EQ(refusal(dir.path() / "new.csv"), "");
}

TEST(OutputPath, TheCommitRefusesANodeThatAppearedSinceTheChecks) {
  const test::TempDir dir("output_path_commit");
  const fs::path target = dir.path() / "kept.csv", link = dir.path() / "out.csv";
  std::ofstream(target) << "kept\n";
  AtomicFile f(link);
  f.stream() << "new\n";
  fs::create_symlink(target, link);
  try {
    f.commit();
    ADD_FAILURE() << "the rename replaced a symbolic link";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("symbolic link"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(slurp(target), "kept\n");
}

}  // namespace
}  // namespace saunter
