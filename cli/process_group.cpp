#include "process_group.hpp"

#include <iostream>
#include <sstream>

#ifdef SAUNTER_HAVE_MPI
#include "saunter/dist/mpi_distributor.hpp"
#endif

namespace saunter::cli {
namespace {

ItemDistributor* g_distributor = nullptr;

#ifdef SAUNTER_HAVE_MPI
// The last non-empty line of what a rank would have printed on stderr.
std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  const std::string prefix = "saunter: ";
  return last.rfind(prefix, 0) == 0 ? last.substr(prefix.size()) : last;
}
#endif

}  // namespace

struct ProcessGroup::Impl {
#ifdef SAUNTER_HAVE_MPI
  std::unique_ptr<dist::MpiDistributor> mpi;
#endif
  std::ostringstream out, err;
  std::streambuf* cout_buf = nullptr;
  std::streambuf* cerr_buf = nullptr;
};

ProcessGroup::ProcessGroup(int* argc, char*** argv) : impl_(std::make_unique<Impl>()) {
#ifdef SAUNTER_HAVE_MPI
  if (dist::MpiDistributor::launched()) {
    impl_->mpi = std::make_unique<dist::MpiDistributor>(argc, argv);
    g_distributor = impl_->mpi.get();
    if (!impl_->mpi->gathers()) {
      impl_->cout_buf = std::cout.rdbuf(impl_->out.rdbuf());
      impl_->cerr_buf = std::cerr.rdbuf(impl_->err.rdbuf());
    }
  }
#else
  (void)argc;
  (void)argv;
#endif
}

ProcessGroup::~ProcessGroup() {
  if (impl_->cout_buf) std::cout.rdbuf(impl_->cout_buf);
  if (impl_->cerr_buf) std::cerr.rdbuf(impl_->cerr_buf);
  g_distributor = nullptr;
}

ItemDistributor* ProcessGroup::distributor() const { return g_distributor; }

bool ProcessGroup::primary() const {
#ifdef SAUNTER_HAVE_MPI
  if (impl_->mpi) return impl_->mpi->gathers();
#endif
  return true;
}

bool ProcessGroup::run_alone() {
  g_distributor = nullptr;
  return primary();
}

int ProcessGroup::finish(int exit_code) {
#ifdef SAUNTER_HAVE_MPI
  if (impl_->mpi) {
    if (exit_code == kExitJobEnded) return impl_->mpi->finish(0);
    const int code = impl_->mpi->finish(exit_code, exit_code ? last_line(impl_->err.str()) : std::string());
    if (const std::string why = impl_->mpi->worker_error(); !why.empty()) std::cerr << "saunter: " << why << "\n";
    return code;
  }
#endif
  return exit_code == kExitJobEnded ? 0 : exit_code;
}

ItemDistributor* current_distributor() { return g_distributor; }

}  // namespace saunter::cli
