// report.md to report.html as `saunter study` renders it (app/src/study_html.cpp), without running
// the study: the browser test renders the committed report (docs/study/) with it.
//   saunter_report_html REPORT.md OUT.html      (the figures are found beside REPORT.md)
#include <exception>
#include <filesystem>
#include <iostream>

#include "../../app/src/detail/file_text.hpp"
#include "../../app/src/detail/study_html.hpp"
#include "saunter/util/atomic_file.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc != 3) {
    std::cerr << "usage: saunter_report_html REPORT.md OUT.html\n";
    return 2;
  }
  const fs::path md = argv[1];
  if (!fs::is_regular_file(md)) {
    std::cerr << "saunter_report_html: " << md.string() << " is not a readable file\n";
    return 2;
  }
  try {
    using namespace saunter::app::detail;
    saunter::write_file_atomically(argv[2], study_html(md.parent_path(), file_text(md)));
  } catch (const std::exception& e) {
    std::cerr << "saunter_report_html: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
