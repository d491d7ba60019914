#include "saunter/sim/ensemble_step_map.hpp"

#include <algorithm>
#include <stdexcept>

#include "saunter/control/controller.hpp"
#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/util/option_error.hpp"
#include "detail/ensemble_swing_integrator.hpp"  // private: xsimd stays out of the installed headers

namespace saunter {
namespace {

// The widest instruction set this translation unit was compiled for (-march: AVX2 + FMA with the
// default SAUNTER_ARCH), checked against the running processor.
using Arch = xsimd::default_arch;
constexpr int kWidth = static_cast<int>(xsimd::batch<double, Arch>::size);

bool cpu_runs_arch() {
  // xsimd orders x86 instruction sets by version, so the best available covers ours if not older.
  static const bool ok = xsimd::available_architectures().best >= Arch::version();
  return ok;
}

template <int B>
std::unique_ptr<EnsembleStepMap::Engine> make_engine_b(const ArcFootBiped& m, const IntegratorOptions& opt, bool controlled) {
  // Passive walkers skip the two quadrature rows: a third less arithmetic in every stage.
  if (controlled) return std::make_unique<sim::detail::EnsembleSwingIntegrator<ArcFootBiped, B, Arch, true>>(m, opt);
  return std::make_unique<sim::detail::EnsembleSwingIntegrator<ArcFootBiped, B, Arch, false>>(m, opt);
}

}  // namespace

int simd_lane_width() { return kWidth > 1 && cpu_runs_arch() ? kWidth : 0; }

std::vector<int> allowed_lane_counts() {
  std::vector<int> v{1};
  if (const int w = simd_lane_width())
    for (int b : {1, 2, 4}) v.push_back(b * w);
  return v;
}

int resolve_lanes(int lanes) {
  if (lanes != 0) return lanes;
  // Two registers per group: measured level with one on the basin workload (and better than
  // four, which leave more lanes idle at the end of a row); docs/performance.md.
  const int w = simd_lane_width();
  return w ? 2 * w : 1;
}

void validate_lanes(int lanes) {
  const std::vector<int> allowed = allowed_lane_counts();
  if (lanes == 0 || std::find(allowed.begin(), allowed.end(), lanes) != allowed.end()) return;
  std::string list;
  for (std::size_t i = 1; i < allowed.size(); ++i) list += (i > 1 ? (i + 1 == allowed.size() ? " or " : ", ") : "") + std::to_string(allowed[i]);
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
  const int w = simd_lane_width();
  if (!arc || opt.kind != IntegratorKind::fast || w == 0 || lanes % w != 0)
    throw std::invalid_argument("EnsembleStepMap: needs an arc-foot model, the fast integrator and a lane count in " +
                                std::to_string(w) + " x {1, 2, 4} (got " + std::to_string(lanes) + ")");
  switch (lanes / w) {
    case 1: engine_ = make_engine_b<1>(*arc, opt, controlled); break;
    case 2: engine_ = make_engine_b<2>(*arc, opt, controlled); break;
    case 4: engine_ = make_engine_b<4>(*arc, opt, controlled); break;
    default: throw std::invalid_argument("EnsembleStepMap: lanes must be " + std::to_string(w) + " x {1, 2, 4}");
  }
}

EnsembleStepMap::~EnsembleStepMap() = default;

int EnsembleStepMap::lanes() const { return engine_->lanes(); }

void EnsembleStepMap::run(const NextJob& next, const OnStep& on_step, bool from_post_impact) {
  engine_->run(next, on_step, from_post_impact);
}

void EnsembleStepMap::set_next_slope(int lane, double slope) { engine_->set_next_slope(lane, slope); }

}  // namespace saunter
