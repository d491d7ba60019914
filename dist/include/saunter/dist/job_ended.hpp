#pragma once
/// Thrown on a rank other than 0 when rank 0 ended the job while this rank waited for work (rank 0
/// failed, was stopped, or finished without the loop this rank is in): the rank unwinds its job
/// quietly and exits with rank 0's exit code.
#include <stdexcept>

namespace saunter::dist {

class JobEnded : public std::runtime_error {
 public:
  JobEnded() : std::runtime_error("rank 0 ended the job") {}
};

}  // namespace saunter::dist
