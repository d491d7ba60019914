// TOML model parameter files (--params, data/models/*.toml): read as `load_model_file` and as
// `make_model(name, file)` do; a model that loads is also built (its parameters validated).
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz_support.hpp"
#include "saunter/io/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = saunter::fuzz::write_input("model.toml", data, size);
  saunter::fuzz::expect_refusal_or_success([&] { (void)saunter::load_model_file(file); });
  for (const char* name : {"arc-foot", "compass-gait", "simplest", "rimless"})
    saunter::fuzz::expect_refusal_or_success([&] { (void)saunter::make_model(name, file); });
  return 0;
}
