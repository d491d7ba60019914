// --controller specs (passive, torque:U, energy:k=K,eref=E[,umax=U], linear:FILE, policy:FILE) for
// each built-in model, and the key=value lists they are made of.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "saunter/control/make_controller.hpp"
#include "saunter/io/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const saunter::ModelPtr models[] = {saunter::make_model("arc-foot"), saunter::make_model("rimless")};
  const std::string spec(reinterpret_cast<const char*>(data), size);
  for (const auto& m : models)
    saunter::fuzz::expect_refusal_or_success([&] { (void)saunter::make_controller(spec, m); });
  saunter::fuzz::expect_refusal_or_success([&] { (void)saunter::parse_key_values(spec, "fuzz"); });
  return 0;
}
