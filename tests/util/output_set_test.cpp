// A run's files are committed as one set: nothing is renamed until every file is written, a failed
// write leaves every earlier file as it was, and the meta.json records the set so that a reader can
// tell a whole set from a mixed one (issue 31, item 3).
#include "saunter/util/output_set.hpp"

#include <signal.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "saunter/util/atomic_file.hpp"
#include "saunter/util/io_error.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::size_t entries(const fs::path& d) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
}

TEST(OutputSet, NothingIsRenamedBeforeTheCommitAndTheMetaRecordsTheSet) {
  const test::TempDir dir("output_set_commit");
  const fs::path a = dir.path() / "a.csv", b = dir.path() / "b.csv", meta = dir.path() / "a.meta.json";
  bool removed = false;
  {
    OutputSet set;
    write_file_atomically(a, "1,2\n");
    write_file_atomically(b, "3,4\n");
    write_file_atomically(meta, R"({"kind": "steps"})");
    OutputSet::after_commit([&] { removed = true; });
    EXPECT_FALSE(fs::exists(a));
    EXPECT_FALSE(fs::exists(meta));
    EXPECT_FALSE(removed);
    set.commit();
  }
  EXPECT_TRUE(removed);
  EXPECT_EQ(slurp(a), "1,2\n");
  EXPECT_EQ(slurp(b), "3,4\n");
  const auto j = nlohmann::json::parse(slurp(meta));
  EXPECT_EQ(j["kind"], "steps");
  ASSERT_EQ(j["output_set"]["files"].size(), 2u) << j.dump();
  EXPECT_TRUE(j["output_set"]["files"].contains("a.csv"));
  EXPECT_TRUE(j["output_set"]["files"].contains("b.csv"));
  EXPECT_EQ(check_output_set(meta), "");
  EXPECT_EQ(entries(dir.path()), 3u) << "a temporary was left";

  // Another run's b.csv beside this run's record (a crash between two renames) is told apart.
  std::ofstream(b) << "5,6\n";
  EXPECT_NE(check_output_set(meta).find("b.csv was changed or belongs to another run"), std::string::npos);
  fs::remove(b);
  EXPECT_EQ(check_output_set(meta), "b.csv is missing");
}

TEST(OutputSet, AWriteThatFailsLeavesEveryEarlierFileAndNoTemporary) {
  const test::TempDir dir("output_set_fail");
  const fs::path a = dir.path() / "a.csv", b = dir.path() / "b.csv";
  write_file_atomically(a, "earlier a\n");
  write_file_atomically(b, "earlier b\n");
  bool removed = false;
  ::signal(SIGXFSZ, SIG_IGN);  // a file-size limit stands in for a full disk
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit small = old;
  small.rlim_cur = 4096;
  std::string error;
  try {
    OutputSet set;
    write_file_atomically(a, "new a\n");  // whole, but not renamed
    OutputSet::after_commit([&] { removed = true; });
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    write_file_atomically(b, std::string(1 << 20, 'x'));
    set.commit();
  } catch (const IoError& e) {
    error = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, SIG_DFL);
  EXPECT_NE(error.find(b.string()), std::string::npos) << error;
  EXPECT_EQ(slurp(a), "earlier a\n");
  EXPECT_EQ(slurp(b), "earlier b\n");
  EXPECT_FALSE(removed) << "the checkpoint would be gone with the results not in place";
  EXPECT_EQ(entries(dir.path()), 2u) << "a temporary was left";
}

TEST(OutputSet, AnInnerSetJoinsTheOuterOne) {
  const test::TempDir dir("output_set_nested");
  const fs::path a = dir.path() / "a.csv";
  OutputSet outer;
  {
    OutputSet inner;
    write_file_atomically(a, "x\n");
    inner.commit();
  }
  EXPECT_FALSE(fs::exists(a));
  outer.commit();
  EXPECT_EQ(slurp(a), "x\n");
}

}  // namespace
}  // namespace saunter
