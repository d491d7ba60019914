#pragma once
// report.html of a study: report.md through cmark (a child process), its figures embedded.
#include <filesystem>
#include <string>

namespace saunter::app::detail {

/// RFC 4648 base64 of the bytes of `in`.
std::string base64(const std::string& in);

/// Replaces every <img src="REL.png"> of `html` whose file exists under `root` by a data URI,
/// so that the page stands alone.
std::string embed_images(const std::string& html, const std::filesystem::path& root);

/// The text of root/report.html for the report `md` (cmark on a temporary copy, figures under root
/// embedded), or "" with `note` saying why not (cmark not found). Throws IoError if cmark fails.
/// Nothing is written but temporaries, removed again: the caller renames the page into place
/// after report.md, so that a failure leaves the earlier report as it was.
std::string study_html(const std::filesystem::path& root, const std::string& md, std::string& note);

}  // namespace saunter::app::detail
