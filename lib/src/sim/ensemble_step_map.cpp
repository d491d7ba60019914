#include "saunter/sim/ensemble_step_map.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "saunter/control/controller.hpp"
#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/sim/simd_target.hpp"
#include "saunter/util/choice_list.hpp"
#include "saunter/util/option_error.hpp"
#include "detail/ensemble_engines.hpp"  // private: xsimd stays out of this file and the installed headers

namespace saunter {
namespace {

sim::detail::EngineFactory factory_for(SimdTarget t) {
  switch (t) {
#if defined(SAUNTER_SIMD_KERNEL_sse2)
    case SimdTarget::sse2: return &sim::detail::make_ensemble_engine_sse2;
#endif
#if defined(SAUNTER_SIMD_KERNEL_avx2)
    case SimdTarget::avx2: return &sim::detail::make_ensemble_engine_avx2;
#endif
#if defined(SAUNTER_SIMD_KERNEL_avx512)
    case SimdTarget::avx512: return &sim::detail::make_ensemble_engine_avx512;
#endif
    default: return nullptr;
  }
}

}  // namespace

constexpr int kDefaultLanes = 8;

int simd_lane_width() { return simd_width(active_simd_target()); }

std::vector<int> allowed_lane_counts() {
  std::vector<int> v{1};
  if (const int w = simd_lane_width())
    for (int b : {1, 2, 4}) v.push_back(b * w);
  return v;
}

int resolve_lanes(int lanes) {
  if (lanes != 0) return lanes;
  // 8 lanes on every target: one AVX-512 register, two of AVX2, four of SSE2. One register per
  // group is fastest on each (docs/performance.md: AVX-512 523k steps/s per core at 8 lanes, 492k
  // at 16; AVX2 346k at 4, 309k at 8), but the lane count orders the walkers that share a basin's
  // row, and so which walker first polishes an attractor, whose last bits decide cells at the edge
  // of the convergence tolerance. The same count everywhere gives the same results on every target.
  const int w = simd_lane_width();
  return w ? std::max(w, kDefaultLanes) : 1;
}

void validate_lanes(int lanes) {
  const std::vector<int> allowed = allowed_lane_counts();
  if (lanes == 0 || std::find(allowed.begin(), allowed.end(), lanes) != allowed.end()) return;
  std::vector<std::string> counts;  // after 1, which the message names with its meaning
  for (std::size_t i = 1; i < allowed.size(); ++i) counts.push_back(std::to_string(allowed[i]));
  const std::string list = or_list(counts);
  throw OptionError("lanes", std::to_string(lanes),
                    allowed.size() > 1 ? "must be 0 (auto), 1 (the scalar path), " + list
                                       : "must be 0 (auto) or 1: this processor has no SIMD lanes for the ensemble");
}

long lane_block(long count, int threads, int lanes) {
  return lanes > 1 ? std::clamp<long>(count / (4L * std::max(threads, 1)), 1, 4L * lanes) : 1;
}

bool EnsembleStepMap::supports(const WalkerModel& model, const Controller& ctl, const IntegratorOptions& opt, int lanes) {
  const int w = simd_lane_width();
  return lanes > 1 && w > 0 && lanes % w == 0 && lanes / w <= 4 && opt.kind == IntegratorKind::fast &&
         (ctl.is_passive() || ctl.step_torque().has_value()) && dynamic_cast<const ArcFootBiped*>(&model) != nullptr;
}

EnsembleStepMap::EnsembleStepMap(ModelPtr model, const IntegratorOptions& opt, int lanes, bool controlled)
    : model_(std::move(model)) {
  const auto* arc = dynamic_cast<const ArcFootBiped*>(model_.get());
  const SimdTarget target = active_simd_target();
  const int w = simd_width(target);
  const sim::detail::EngineFactory make = factory_for(target);
  if (!arc || opt.kind != IntegratorKind::fast || w == 0 || !make || lanes % w != 0)
    throw std::invalid_argument("EnsembleStepMap: needs an arc-foot model, the fast integrator and a lane count in " +
                                std::to_string(w) + " x {1, 2, 4} (got " + std::to_string(lanes) + ")");
  engine_ = make(*arc, opt, lanes / w, controlled);
}

EnsembleStepMap::~EnsembleStepMap() = default;

int EnsembleStepMap::lanes() const { return engine_->lanes(); }

void EnsembleStepMap::run(const NextJob& next, const OnStep& on_step, bool from_post_impact) {
  engine_->run(next, on_step, from_post_impact);
}

void EnsembleStepMap::set_next_slope(int lane, double slope) { engine_->set_next_slope(lane, slope); }

}  // namespace saunter
