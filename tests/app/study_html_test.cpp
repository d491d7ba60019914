// report.html of a study (app/src/study_html.cpp): report.md as GitHub-flavoured Markdown, so that
// its pipe tables are tables (CommonMark alone left them as text), with text escaped and the
// report's own raw HTML kept, and its figures embedded.
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../../app/src/detail/study_html.hpp"
#include "test_support.hpp"

namespace saunter::app::detail {
namespace {
namespace fs = std::filesystem;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

TEST(StudyHtml, APipeTableIsATableWithItsCells) {
  const std::string html = markdown_html(
      "Before.\n\n| stage | this run |\n|---|--:|\n| orbit | computed in 1.5 s |\n| walks | a \\| b |\n\nAfter.\n");
  EXPECT_EQ(count(html, "<table>"), 1u) << html;
  EXPECT_EQ(count(html, "<tr>"), 3u) << html;
  EXPECT_NE(html.find("<th>stage</th>"), std::string::npos) << html;
  EXPECT_NE(html.find("<th align=\"right\">this run</th>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>orbit</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td align=\"right\">computed in 1.5 s</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td align=\"right\">a | b</td>"), std::string::npos) << html;  // an escaped pipe stays in its cell
  EXPECT_EQ(html.find("|---"), std::string::npos) << html;
  EXPECT_NE(html.find("<p>Before.</p>"), std::string::npos) << html;
  EXPECT_NE(html.find("<p>After.</p>"), std::string::npos) << html;
}

TEST(StudyHtml, TextAndCodeAreEscapedAndTheReportsHtmlIsKept) {
  const std::string html = markdown_html(
      "| claim | verdict |\n|---|---|\n| P(a < b) & \"c\" | `x<y>` |\n\n"
      "Raw: <span class=\"note\">kept</span>\n\n```\nif (a < b && c > d)\n```\n");
  EXPECT_NE(html.find("<td>P(a &lt; b) &amp; &quot;c&quot;</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td><code>x&lt;y&gt;</code></td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<span class=\"note\">kept</span>"), std::string::npos) << html;
  EXPECT_NE(html.find("if (a &lt; b &amp;&amp; c &gt; d)"), std::string::npos) << html;
}

TEST(StudyHtml, InvalidUtf8IsReplacedNotPassedOn) {
  const std::string html = markdown_html("a \xff b\n");
  EXPECT_EQ(html.find('\xff'), std::string::npos);
  EXPECT_NE(html.find("a \xef\xbf\xbd b"), std::string::npos) << html;  // U+FFFD
}

// The extensions are registered once, in a global list: the first calls may come from threads at once.
TEST(StudyHtml, RendersTheSameOnThreadsAtOnce) {
  const std::string md = "| a | b |\n|---|---|\n| 1 | 2 |\n";
  const std::string expected = markdown_html(md);
  std::vector<std::string> got(4);
  std::vector<std::thread> threads;
  for (auto& g : got) threads.emplace_back([&g, &md] { g = markdown_html(md); });
  for (auto& t : threads) t.join();
  for (const auto& g : got) EXPECT_EQ(g, expected);
}

TEST(StudyHtml, ThePageEmbedsItsFiguresAndHasItsTables) {
  const test::TempDir dir("study_html_page");
  fs::create_directories(dir.path() / "orbit");
  std::ofstream(dir.path() / "orbit/orbit.png", std::ios::binary) << "PNGbytes";
  const std::string page = study_html(dir.path(),
      "# Study\n\n![orbit](orbit/orbit.png)\n\n![gone](orbit/missing.png)\n\n| k | v |\n|---|---|\n| 1 | 2 |\n");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\">", 0), 0u) << page;
  EXPECT_NE(page.find("<img src=\"data:image/png;base64," + base64("PNGbytes") + "\" alt=\"orbit\""), std::string::npos) << page;
  EXPECT_NE(page.find("<img src=\"orbit/missing.png\""), std::string::npos) << page;  // left as it was
  EXPECT_EQ(count(page, "<table>"), 1u);
  EXPECT_NE(page.find("<h1>Study</h1>"), std::string::npos);
  EXPECT_EQ(page.substr(page.size() - 15), "</body></html>\n");
}

}  // namespace
}  // namespace saunter::app::detail
