#include "saunter/analysis/metastability_walks.hpp"

#include <algorithm>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/item_distributor.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/parallel.hpp"
#include "saunter/util/section_bytes.hpp"

namespace saunter::analysis {

void MetastabilityWalkOptions::validate() const {
  require_option(walks >= 1, "walks", std::to_string(walks), "must be >= 1");
  require_option(max_steps >= 1, "max_steps", std::to_string(max_steps), "must be >= 1");
  require_option(threads >= 0, "threads", std::to_string(threads), "must be >= 0 (0: all cores)");
  validate_lanes(lanes);
}

void skip_metastability_walks(const MetastabilityWalkHooks& hooks) {
  if (hooks.distributor) distributed_for(0, ParallelOptions{}, hooks.distributor, [](long, int) {}, RemoteItems{});
}

int metastability_lanes(int lanes, const WalkerModel& model, const Controller& ctl, const IntegratorOptions& iopt) {
  validate_lanes(lanes);
  const int l = resolve_lanes(lanes);
  return EnsembleStepMap::supports(model, ctl, iopt, l) ? l : 1;
}

namespace {

// One walk on the scalar step map, chained from the post-impact state as walk() does, keeping
// nothing but the count.
FirstPassage walk_scalar(StepMap& map, const StateVector& start, TerrainStream& slopes, Controller& ctl, long cap) {
  double slope = slopes.next();
  StateVector x = map.model().section_to_state(start, slope);
  FirstPassage out;
  for (long k = 0; k < cap; ++k) {
    if (k > 0) slope = slopes.next();
    const StepResult r = map.step_from_state(x, slope, ctl, k);
    if (!r.walked()) {
      out.fell = true, out.reason = r.reason;
      return out;
    }
    ++out.steps;
    x = r.post_impact;
  }
  return out;
}

// Walks [first, last) on the lanes of `ens`, each lane taking the next walk when its own ends.
void walk_on_lanes(EnsembleStepMap& ens, const StateVector& start, const Terrain& terrain, double slope,
                   const Controller& prototype, const MetastabilityWalkOptions& opt, long first, long last,
                   std::vector<FirstPassage>& out) {
  const auto count = static_cast<std::size_t>(last - first);
  std::vector<TerrainStream> streams;
  streams.reserve(count);
  for (long w = first; w < last; ++w) streams.emplace_back(terrain, slope, opt.seed, static_cast<std::uint64_t>(w));
  std::vector<std::unique_ptr<Controller>> ctls(count);
  std::vector<long> at(static_cast<std::size_t>(ens.lanes()), -1);
  long next = first;
  ens.run(
      [&](int lane) -> std::optional<LaneStart> {
        if (next == last) return std::nullopt;
        const long w = next++;
        const auto i = static_cast<std::size_t>(w - first);
        ctls[i] = prototype.clone();
        at[static_cast<std::size_t>(lane)] = w;
        return LaneStart{start, streams[i].next(), ctls[i].get()};
      },
      [&](int lane, const StepResult& r) {
        const long w = at[static_cast<std::size_t>(lane)];
        const auto i = static_cast<std::size_t>(w - first);
        FirstPassage& fp = out[static_cast<std::size_t>(w)];
        if (!r.walked()) {
          fp.fell = true, fp.reason = r.reason;
        } else if (++fp.steps < opt.max_steps) {
          ens.set_next_slope(lane, streams[i].next());
          return true;
        }
        ctls[i].reset();
        return false;
      },
      /*from_post_impact=*/true);
}

}  // namespace

FirstPassageEstimate estimate_first_passage(const std::vector<FirstPassage>& walks, double confidence) {
  std::vector<WalkOutcome> out;
  out.reserve(walks.size());
  for (const auto& x : walks) out.push_back({x.steps + (x.fell ? 1 : 0), x.fell});
  return estimate_first_passage(out, confidence);
}

std::vector<FirstPassage> metastability_walks(const ModelPtr& model, const IntegratorOptions& iopt,
                                              const Controller& prototype, const StateVector& start,
                                              const Terrain& terrain, double slope,
                                              const MetastabilityWalkOptions& opt, const MetastabilityWalkHooks& hooks) {
  opt.validate();
  terrain.check_length(opt.max_steps);
  TerrainStream first_slope(terrain, slope, opt.seed, 0);
  if (auto why = model->invalid_start(start, first_slope.next()))
    throw std::invalid_argument("metastability: the start cannot start a step: " + *why);
  const int l = metastability_lanes(opt.lanes, *model, prototype, iopt);
  // Blocks of walks (four per lane on the ensemble); a walk's outcome does not depend on its block.
  const int threads = resolve_threads(opt.threads);
  const long per = l > 1 ? lane_block(opt.walks, threads, l) : std::max<long>(1, std::min<long>(64, opt.walks / (4L * threads)));
  const long blocks = (opt.walks + per - 1) / per;
  std::vector<FirstPassage> out(static_cast<std::size_t>(opt.walks));
  const ParallelOptions popt{opt.threads, hooks.stop};
  WorkerLocal<StepMap> maps(popt, l > 1 ? 0 : blocks, [&] { return std::make_unique<StepMap>(model, iopt); });
  WorkerLocal<EnsembleStepMap> ensembles(popt, l > 1 ? blocks : 0, [&] {
    return std::make_unique<EnsembleStepMap>(model, iopt, l, !prototype.is_passive());
  });
  std::mutex mu;
  long done = 0;
  const auto report = [&](long n) {
    if (!hooks.progress) return;
    const std::lock_guard<std::mutex> lock(mu);
    done += n;
    hooks.progress(done);
  };
  // Walks [lo, hi) into out, on worker slot `worker`.
  const auto run_block = [&](long b, int worker) {
    const long lo = b * per, hi = std::min(opt.walks, lo + per);
    if (l > 1) {
      walk_on_lanes(ensembles.get(worker), start, terrain, slope, prototype, opt, lo, hi, out);
    } else {
      for (long w = lo; w < hi; ++w) {
        TerrainStream s(terrain, slope, opt.seed, static_cast<std::uint64_t>(w));
        const auto ctl = prototype.clone();
        out[static_cast<std::size_t>(w)] = walk_scalar(maps.get(worker), start, s, *ctl, opt.max_steps);
      }
    }
    return std::pair{lo, hi};
  };
  // Every process builds the same walks, so a block travels as its index and comes back as its
  // outcomes.
  RemoteItems remote;
  remote.task = id_task("MWBK", [](long b) { return b; });
  remote.run = [&](const std::string& task, int worker) {
    const auto [lo, hi] = run_block(read_id_task(task, "MWBK", blocks, "block"), worker);
    SectionWriter res("MWRS");
    res.pod(static_cast<std::uint64_t>(hi - lo));
    for (long w = lo; w < hi; ++w) {
      const FirstPassage& fp = out[static_cast<std::size_t>(w)];
      res.pod(static_cast<std::int64_t>(fp.steps));
      res.pod(static_cast<std::uint8_t>(fp.fell));
      res.pod(static_cast<std::uint8_t>(fp.reason));
    }
    return section_bytes(res);
  };
  remote.accept = [&](long b, const std::string& result) {
    const long lo = b * per, hi = std::min(opt.walks, lo + per);
    SectionReader res = read_section_bytes(result, "MWRS");
    if (res.count(10) != static_cast<std::uint64_t>(hi - lo)) res.corrupt("not the block's number of walks");
    for (long w = lo; w < hi; ++w) {
      FirstPassage& fp = out[static_cast<std::size_t>(w)];
      fp.steps = static_cast<long>(res.pod<std::int64_t>());
      fp.fell = res.pod<std::uint8_t>() != 0;
      const auto reason = res.pod<std::uint8_t>();
      if (reason > static_cast<std::uint8_t>(FallReason::integrator_failure)) res.corrupt("an unknown fall reason");
      fp.reason = static_cast<FallReason>(reason);
      if (fp.steps < 0 || fp.steps > opt.max_steps) res.corrupt("a walk's steps out of range");
    }
    res.finish();
    report(hi - lo);
  };
  const long ran = distributed_for(blocks, popt, hooks.distributor, [&](long b, int worker) {
    const auto [lo, hi] = run_block(b, worker);
    report(hi - lo);
  }, remote);
  if (hooks.distributor && !hooks.distributor->gathers()) return out;
  out.resize(static_cast<std::size_t>(std::min(opt.walks, ran * per)));
  return out;
}

}  // namespace saunter::analysis
