// Comparison checkpoints (compare --resume, the study's compare stage): ComparisonCheckpoint::load
// on the raw bytes, and on the same bytes with every checksum recomputed (fuzz_support.hpp), so
// that mutations reach the description, the slope count and each slope's rows behind them.
//
// The seed corpus is the checkpoint of a two-slope comparison made by this program with the
// options below:
//   SAUNTER_FUZZ_WRITE_SEED=fuzz/corpus/compare_checkpoint/two_slopes.partial ./fuzz_compare_checkpoint
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "fuzz_support.hpp"
#include "saunter/analysis/comparison_checkpoint.hpp"
#include "saunter/io/model_file.hpp"

namespace {

using namespace saunter;

analysis::ComparisonOptions options() {
  analysis::ComparisonOptions o;
  o.controllers = {"passive", "torque:0.01"};
  o.slope_min = 0.07;
  o.slope_max = 0.09;
  o.slopes = 3;
  o.basin_cells = 4;
  o.basin_steps = 10;
  o.walk_steps = 10;
  o.effort_starts = 1;
  o.threads = 1;
  return o;
}

const ModelPtr& model() {
  static const ModelPtr m = make_model("arc-foot");
  return m;
}

void load(const std::string& bytes) {
  const auto file = saunter::fuzz::write_input("c.csv.partial", reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                               bytes.size());
  const auto out = file.parent_path() / "c.csv";
  const auto params = analysis::comparison_parameters(*model(), {}, options());
  saunter::fuzz::expect_refusal_or_success([&] { analysis::ComparisonCheckpoint::load(out, options(), params); });
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seed = std::getenv("SAUNTER_FUZZ_WRITE_SEED")) {
    // Two of the three slopes, as a run stopped part way keeps them.
    const std::string seed_file = seed;
    const std::string out = seed_file.substr(0, seed_file.size() - std::string(".partial").size());
    if (seed_file.size() <= 8 || seed_file.compare(seed_file.size() - 8, 8, ".partial") != 0) {
      std::cerr << "SAUNTER_FUZZ_WRITE_SEED must end in .partial\n";
      std::exit(2);
    }
    auto slopes = analysis::compare_controllers(model(), {}, options(), {}, {});
    analysis::ComparisonCheckpoint c(out, {{"parameters", analysis::comparison_parameters(*model(), {}, options())}}, {});
    c.append(slopes[2]);
    c.append(slopes[0]);
    std::cerr << "wrote " << seed << "\n";
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  load(raw);
  const std::string resealed = saunter::fuzz::reseal_checkpoint(raw);
  if (resealed != raw) load(resealed);
  return 0;
}
