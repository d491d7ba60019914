#include "detail/study_html.hpp"

#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>

#include <mutex>
#include <new>
#include <stdexcept>

#include "detail/file_text.hpp"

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

namespace {

// Frees what libcmark-gfm allocated, on every path out (its calls do not throw, ours may).
struct CmarkParts {
  cmark_parser* parser = nullptr;
  cmark_node* doc = nullptr;
  char* html = nullptr;
  ~CmarkParts() {
    if (html) cmark_get_default_mem_allocator()->free(html);
    if (doc) cmark_node_free(doc);
    if (parser) cmark_parser_free(parser);
  }
};

}  // namespace

std::string markdown_html(const std::string& md) {
  // The registration of the core extensions writes a global list: once, whatever the threads.
  static std::once_flag registered;
  std::call_once(registered, [] { cmark_gfm_core_extensions_ensure_registered(); });
  cmark_syntax_extension* table = cmark_find_syntax_extension("table");
  if (!table) throw std::runtime_error("report.html: libcmark-gfm has no table extension");
  // UNSAFE keeps the report's raw HTML, as `cmark --unsafe` did: the report is our own text.
  const int options = CMARK_OPT_UNSAFE | CMARK_OPT_VALIDATE_UTF8;
  CmarkParts c;
  c.parser = cmark_parser_new(options);
  if (!c.parser || !cmark_parser_attach_syntax_extension(c.parser, table)) throw std::bad_alloc();
  cmark_parser_feed(c.parser, md.data(), md.size());
  c.doc = cmark_parser_finish(c.parser);
  if (!c.doc) throw std::bad_alloc();
  c.html = cmark_render_html(c.doc, options, cmark_parser_get_syntax_extensions(c.parser));
  if (!c.html) throw std::bad_alloc();
  return c.html;
}

std::string study_html(const fs::path& root, const std::string& md) {
  const std::string html = embed_images(markdown_html(md), root);
  return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>saunter study</title>\n"
         "<style>body{font-family:sans-serif;max-width:60em;margin:auto}table{border-collapse:collapse}"
         "td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}</style></head><body>\n" +
         html + "</body></html>\n";
}

}  // namespace saunter::app::detail
