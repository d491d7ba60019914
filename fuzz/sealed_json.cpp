// Sealed JSON records (a learning study's finished runs, reused on resume): the raw file, and the
// same object sealed afresh, so that mutations also reach the reader behind the checksum.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "saunter/io/sealed_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using saunter::fuzz::expect_refusal_or_success;
  const auto file = saunter::fuzz::write_input("run.json", data, size);
  expect_refusal_or_success([&] { (void)saunter::read_sealed_json(file); });
  nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_object()) {
    j.erase("checksum");
    saunter::seal_json(j);
    const std::string text = j.dump();
    const auto resealed = saunter::fuzz::write_input(
        "run.sealed.json", reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    nlohmann::json back;
    expect_refusal_or_success([&] { back = saunter::read_sealed_json(resealed); });
    j.erase("checksum");
    // A record sealed here must read back as itself.
    if (back != j) __builtin_trap();
  }
  return 0;
}
