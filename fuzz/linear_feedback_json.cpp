// Linear-feedback files (--controller linear:FILE, docs/control.md): a file that loads is also
// made into a controller, which validates its parameters.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "saunter/control/linear_feedback_controller.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = saunter::fuzz::write_input("linear.json", data, size);
  saunter::fuzz::expect_refusal_or_success([&] {
    const auto p = saunter::LinearFeedbackParameters::load(file);
    saunter::LinearFeedbackController c(p);
    (void)c.describe();
  });
  return 0;
}
