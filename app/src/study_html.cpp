#include "detail/study_html.hpp"

#include "detail/child_process.hpp"
#include "detail/file_text.hpp"
#include <fstream>

#include "saunter/util/atomic_file.hpp"
#include "saunter/util/io_error.hpp"

namespace saunter::app::detail {
namespace fs = std::filesystem;

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += {t[v >> 18 & 63], t[v >> 12 & 63], t[v >> 6 & 63], t[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16;
    out += {t[v >> 18 & 63], t[v >> 12 & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += {t[v >> 18 & 63], t[v >> 12 & 63], t[v >> 6 & 63], '='};
  }
  return out;
}

// Replaces every <img src="REL.png"> by a data URI so that report.html stands alone.
std::string embed_images(const std::string& html, const fs::path& root) {
  std::string out;
  std::size_t pos = 0;
  const std::string key = "<img src=\"";
  for (std::size_t at; (at = html.find(key, pos)) != std::string::npos;) {
    const std::size_t start = at + key.size(), end = html.find('"', start);
    if (end == std::string::npos) break;
    out.append(html, pos, start - pos);
    const std::string src = html.substr(start, end - start);
    const fs::path file = root / src;
    if (src.size() > 4 && src.substr(src.size() - 4) == ".png" && fs::exists(file))
      out += "data:image/png;base64," + base64(file_text(file));
    else
      out += src;
    pos = end;
  }
  out.append(html, pos, std::string::npos);
  return out;
}

std::string study_html(const fs::path& root, const std::string& md, std::string& note) {
  const auto cmark = find_executable("cmark");
  if (!cmark) {
    note = "cmark not found: wrote report.md only (install the Debian package cmark)";
    return "";
  }
  const fs::path in = root / "report.html.input.tmp", body = root / "report.html.body.tmp";
  {  // a scratch file cmark reads at once, not an output: written in place (not through the run's OutputSet)
    std::ofstream scratch(in, std::ios::binary | std::ios::trunc);
    scratch << md;
    scratch.close();
    if (!scratch) throw IoError(in.string(), "cannot be written (disk full?)");
  }
  // cmark from the report on stdin to the body on stdout, no shell (paths may hold anything).
  const int code = run_process(*cmark, {"--unsafe"}, {}, {in, body}).exit_code;
  fs::remove(in);
  if (code != 0) {
    fs::remove(body);
    throw IoError((root / "report.html").string(), "cmark failed");
  }
  const std::string html = embed_images(file_text(body), root);
  fs::remove(body);
  return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>saunter study</title>\n"
         "<style>body{font-family:sans-serif;max-width:60em;margin:auto}table{border-collapse:collapse}"
         "td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}</style></head><body>\n" +
         html + "</body></html>\n";
}

}  // namespace saunter::app::detail
