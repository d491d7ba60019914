// --controller specs (passive, torque:U, energy:k=K,eref=E[,umax=U], linear:FILE, policy:FILE) for
// each built-in model, and the key=value lists they are made of (util parse_key_values), through
// the grammar of the analysis layer (analysis::make_closed_loop). Specs whose building searches gaits first (energy
// without eref=, energy-best) are left out: each would cost a continuation per input.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/util/parse_number.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const saunter::ModelPtr models[] = {saunter::make_model("arc-foot"), saunter::make_model("rimless")};
  const std::string spec(reinterpret_cast<const char*>(data), size);
  const bool searches = (spec.rfind("energy:", 0) == 0 && spec.find("eref=") == std::string::npos) ||
                        spec == "energy-best" || spec.rfind("energy-best:", 0) == 0;
  if (!searches)
    for (const auto& m : models)
      saunter::fuzz::expect_refusal_or_success(
          [&] { (void)saunter::analysis::make_closed_loop(spec, m, {}, std::nullopt); });
  saunter::fuzz::expect_refusal_or_success([&] { (void)saunter::parse_key_values(spec, "fuzz"); });
  return 0;
}
