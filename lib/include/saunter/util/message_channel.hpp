#pragma once
/// Point-to-point messages between the processes of one job (MPI ranks), for work that is not a
/// loop of items: Ape-X's interaction units on other ranks feed the learner on process 0. The
/// channel (saunter::dist, over MPI) delivers messages between two processes in the order they
/// were sent; this header knows no MPI, so the learning layer can use it.
#include <string>

namespace saunter {

class MessageChannel {
 public:
  virtual ~MessageChannel() = default;
  /// This process (0: the one that gathers results and writes files).
  virtual int rank() const = 0;
  virtual int processes() const = 0;
  /// Sends `bytes` to process `dest`.
  virtual void send(int dest, const std::string& bytes) = 0;
  /// Waits (without spinning) for the next message from process `source`. Throws if that process
  /// is lost, or (on a process other than 0) if process 0 ended the job meanwhile.
  virtual std::string receive(int source) = 0;
};

}  // namespace saunter
