#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "saunter/learn/trainer.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/util/binary_codec.hpp"

// The trainer's checkpoint file: written and read back section by section.
namespace saunter::learn {

namespace {

// Checkpoint file: the codec's header with this magic and format version, then the sections of
// write_checkpoint() in order (util/binary_codec.hpp). Format 1 (before the codec) began "SNTRtrn1".
constexpr std::string_view kCheckpointMagic = "SNTRckpt";
// 3: the origin (first run's command line) in TRNR; 4: UpdateStats and LogRow carry the gradient
// norms and the mean |TD| (their bytes are written whole)
constexpr std::uint32_t kCheckpointVersion = 4;

}  // namespace

void Trainer::write_checkpoint() const {
  std::ostringstream os(std::ios::binary);
  write_binary_header(os, kCheckpointMagic, kCheckpointVersion);
  {
    SectionWriter w("TRNR");
    w.string(identity_);
    w.string(origin_);
    w.pod(static_cast<std::int64_t>(env_steps_.load()));
    w.pod(static_cast<std::int64_t>(episodes_));
    w.pod(return_sum_);
    w.pod(static_cast<std::int64_t>(returns_));
    w.pod(static_cast<std::int64_t>(falls_));
    w.pod(wall_time());
    w.pod(last_stats_);
    std::ostringstream r;
    r << learner_rng_;
    w.string(r.str());
    w.pod(static_cast<std::uint64_t>(units_.size()));
    for (long k : since_sync_) w.pod(static_cast<std::int64_t>(k));
    w.pod(result_.best);
    w.pod(static_cast<std::int64_t>(result_.best_updates));
    w.write_to(os);
  }
  learner_.save(os);
  replay_->save(os);
  for (const auto& u : units_) u.save(os);
  result_.best_actor.save(os, "BEST");
  {
    SectionWriter w("TLOG");
    w.pod(static_cast<std::uint64_t>(result_.log.size()));
    for (const auto& row : result_.log) w.pod(row);
    w.write_to(os);
  }
  SectionWriter("END.").write_to(os);
  write_file_atomically(checkpoint_file_, os.str());
}

void Trainer::resume(const std::filesystem::path& file) {
  std::ifstream is(file, std::ios::binary);
  if (!is) throw std::invalid_argument("checkpoint " + file.string() + ": cannot be read");
  resume(is, file.string());
}

void Trainer::resume(std::istream& is, const std::string& name) {
  try {
    {
      // The header's bytes are read here first, to recognise a file of format 1 by its opening tags.
      char head[24];
      is.read(head, sizeof head);
      const auto got = static_cast<std::size_t>(is.gcount());
      if (got >= 8 && std::string_view(head, 8) == "SNTRtrn1")
        throw std::invalid_argument("written by an earlier saunter (checkpoint format 1), which this version cannot read; "
                                    "start the run afresh (without --resume, or delete the file)");
      std::istringstream h(std::string(head, got));
      read_binary_header(h, kCheckpointMagic, kCheckpointVersion, "a saunter training checkpoint");
    }
    {
      SectionReader r(is, "TRNR");
      if (r.string() != identity_)
        throw std::invalid_argument("it was written by a run with other options (resume with the same flags, or start afresh)");
      origin_ = r.string();
      env_steps_ = static_cast<long>(r.pod<std::int64_t>());
      episodes_ = static_cast<long>(r.pod<std::int64_t>());
      return_sum_ = r.pod<double>();
      returns_ = static_cast<long>(r.pod<std::int64_t>());
      falls_ = static_cast<long>(r.pod<std::int64_t>());
      wall_offset_ = r.pod<double>();
      last_stats_ = r.pod<UpdateStats>();
      std::istringstream g(r.string());
      g >> learner_rng_;
      if (!g) r.corrupt("generator state");
      const auto n = r.pod<std::uint64_t>();
      if (n != units_.size())
        throw std::invalid_argument("it has " + std::to_string(n) + " interaction units, this run " + std::to_string(units_.size()));
      for (long& k : since_sync_) k = static_cast<long>(r.pod<std::int64_t>());
      result_ = {};
      result_.best = r.pod<EvaluationScore>();
      result_.best_updates = static_cast<long>(r.pod<std::int64_t>());
      r.finish();
    }
    learner_ = DdpgLearner::load(is, opt_.ddpg);
    replay_ = std::make_unique<ReplayBuffer>(ReplayBuffer::load(is, replay_.get()));
    if (replay_->obs_dim() != learner_.obs_dim() || replay_->action_dim() != learner_.action_dim())
      throw std::invalid_argument("the replay's dimensions are not the learner's");
    for (std::size_t i = 0; i < units_.size(); ++i) {
      try {
        units_[i].load(is);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("interaction unit " + std::to_string(i) + ": " + e.what());
      }
    }
    result_.best_actor = Mlp::load(is, "BEST");
    {
      SectionReader r(is, "TLOG");
      const auto rows = r.count(sizeof(LogRow));
      for (std::uint64_t k = 0; k < rows; ++k) result_.log.push_back(r.pod<LogRow>());
      r.finish();
    }
    SectionReader(is, "END.").finish();
    if (is.peek() != std::char_traits<char>::eof()) throw std::invalid_argument("bytes after its end section");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("checkpoint " + name + ": " + e.what());
  }
}

}  // namespace saunter::learn
