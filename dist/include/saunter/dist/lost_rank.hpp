#pragma once
/// A rank that stopped answering (killed, crashed, its node lost): the job ends with one line
/// naming it; finished work is in rank 0's checkpoint, so the run resumes with --resume.
#include <stdexcept>
#include <string>

namespace saunter::dist {

class LostRank : public std::runtime_error {
 public:
  LostRank(int rank, const std::string& what)
      : std::runtime_error("lost rank " + std::to_string(rank) + " (" + what + ")"), rank_(rank) {}
  int rank() const { return rank_; }

 private:
  int rank_;
};

}  // namespace saunter::dist
