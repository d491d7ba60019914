// Policy files (saunter-policy JSON, --controller policy:FILE, evaluate --policy): a file that loads
// is evaluated once, so shapes that pass validate() are shapes the network can run.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include <Eigen/Core>

#include "fuzz_support.hpp"
#include "saunter/control/policy_network.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = saunter::fuzz::write_input("policy.json", data, size);
  saunter::fuzz::expect_refusal_or_success([&] {
    const saunter::PolicyNetwork p = saunter::PolicyNetwork::load(file);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p.inputs.size()));
    Eigen::VectorXd g;
    (void)p.clamp_torque(p.evaluate(x, &g));
  });
  return 0;
}
