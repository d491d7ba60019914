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

/// Writes root/report.html from root/report.md with cmark; returns why it did not ("" if it did:
/// cmark not found). Throws IoError if cmark fails or the page cannot be written.
std::string write_study_html(const std::filesystem::path& root);

}  // namespace saunter::app::detail
