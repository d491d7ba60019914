#include "saunter/app/shipped_data.hpp"

#include <link.h>

#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <vector>


#ifndef SAUNTER_DATA_SUBDIR
#define SAUNTER_DATA_SUBDIR "share/saunter"  // CMAKE_INSTALL_DATADIR/saunter, relative to the prefix
#endif

namespace fs = std::filesystem;

namespace saunter::app {
namespace {

// The file of the loaded object (executable or shared object) that holds this function.
fs::path this_binary() {
  struct Search {
    std::uintptr_t address;
    fs::path file;
  } s{reinterpret_cast<std::uintptr_t>(&this_binary), {}};
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) {
        auto* s = static_cast<Search*>(data);
        for (int i = 0; i < info->dlpi_phnum; ++i) {
          const auto& ph = info->dlpi_phdr[i];
          const std::uintptr_t begin = info->dlpi_addr + ph.p_vaddr;
          if (ph.p_type != PT_LOAD || s->address < begin || s->address >= begin + ph.p_memsz) continue;
          // The main program has no name here: its file is /proc/self/exe.
          s->file = info->dlpi_name && info->dlpi_name[0] ? fs::path(info->dlpi_name) : fs::path();
          return 1;
        }
        return 0;
      },
      &s);
  std::error_code ec;
  if (s.file.empty()) s.file = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : fs::weakly_canonical(s.file, ec);
}

bool holds_data(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "models", ec) && fs::is_directory(dir / "policies", ec);
}

}  // namespace

fs::path shipped_data_dir() {
  std::vector<fs::path> looked;
  if (const char* env = std::getenv("SAUNTER_DATA_DIR"); env && *env) {
    if (holds_data(env)) return fs::canonical(env);
    throw std::invalid_argument("SAUNTER_DATA_DIR=" + std::string(env) +
                                ": not saunter's shipped data (a folder with models/ and policies/)");
  }
  const fs::path binary = this_binary();
  for (fs::path dir = binary.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    const fs::path candidate = dir / SAUNTER_DATA_SUBDIR;
    if (holds_data(candidate)) return fs::canonical(candidate);
    looked.push_back(candidate);
    if (dir == dir.root_path()) break;
  }
  std::string where;
  for (const auto& p : looked) where += (where.empty() ? "" : ", ") + p.string();
  throw std::invalid_argument("saunter's shipped data (a folder with models/ and policies/) not found beside " +
                              (binary.empty() ? std::string("this program") : binary.string()) + ": looked in " +
                              (where.empty() ? std::string("no folder") : where) +
                              "; install saunter (share/saunter) or set SAUNTER_DATA_DIR to the data folder");
}

fs::path shipped_data_path(const fs::path& relative) { return shipped_data_dir() / relative; }

}  // namespace saunter::app
