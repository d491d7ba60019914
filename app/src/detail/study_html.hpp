#pragma once
// report.html of a study: report.md rendered as GitHub-flavoured Markdown (libcmark-gfm with its
// table extension, linked in), its figures embedded.
#include <filesystem>
#include <string>

namespace saunter::app::detail {

/// RFC 4648 base64 of the bytes of `in`.
std::string base64(const std::string& in);

/// Replaces every <img src="REL.png"> of `html` whose file exists under `root` by a data URI,
/// so that the page stands alone.
std::string embed_images(const std::string& html, const std::filesystem::path& root);

/// The HTML body of the Markdown text `md`: CommonMark with GitHub's pipe tables. Raw HTML in `md`
/// is kept (the report is our own text); text and code are escaped.
std::string markdown_html(const std::string& md);

/// The text of root/report.html for the report `md` (markdown_html, figures under root embedded).
/// Nothing is written: the caller renames the page into place after report.md, so that a failure
/// leaves the earlier report as it was.
std::string study_html(const std::filesystem::path& root, const std::string& md);

}  // namespace saunter::app::detail
