#pragma once
/// The ItemDistributor of a job started by mpirun or srun: rank 0 gathers (reads checkpoints,
/// writes files, hands out items on request and runs items itself); every other rank asks for an
/// item, runs it on one of its threads, sends the result back with its next request. Requests come
/// per worker thread, so the load is balanced item by item across ranks and threads alike.
/// MPI stays out of this header (mpi.h is included by the source only).
#include <memory>
#include <string>

#include "saunter/util/item_distributor.hpp"

namespace saunter::dist {

class MpiDistributor final : public ItemDistributor, public MessageChannel {
 public:
  /// Whether an MPI launcher started this process (OpenMPI's mpirun, a PMI or PMIx launcher such
  /// as srun): only then is MPI initialised, so that a plain run stays the single-process program.
  static bool launched();

  /// MPI_Init_thread (MPI_THREAD_SERIALIZED: rank 0 serves requests on a thread of its own while
  /// its other threads compute). Errors return instead of aborting (MPI_ERRORS_RETURN), so that a
  /// lost rank ends the job with a line naming it and the checkpoint written so far.
  /// Throws std::runtime_error if MPI cannot start.
  MpiDistributor(int* argc, char*** argv);
  /// MPI_Finalize.
  ~MpiDistributor() override;
  MpiDistributor(const MpiDistributor&) = delete;
  MpiDistributor& operator=(const MpiDistributor&) = delete;

  bool gathers() const override;
  int processes() const override;
  int rank() const override;
  /// This distributor's channel; a job that asks for it is one whose ranks may wait in it, so
  /// finish() tells them when rank 0 ends the job.
  MessageChannel* channel() override;
  // MessageChannel: messages of their own tag; a rank that waits for rank 0 throws JobEnded if
  // rank 0 ends the job meanwhile, rank 0 throws LostRank if the rank it waits for ended its job.
  void send(int dest, const std::string& bytes) override;
  std::string receive(int source) override;
  long run(long count, const ParallelOptions& opt, const std::function<void(long item, int worker)>& body,
           const RemoteItems& remote) override;

  /// The end of the job on every rank, with the exit code this rank's job ended with: rank 0 ends
  /// the loops the others may still wait in (they throw JobEnded), waits until every rank is done
  /// and sends them its code; another rank says it is done and waits for rank 0's code. Returns
  /// the code this process exits with (rank 0's, on every rank).
  /// `error`: the line this rank's job ended with ("" if none).
  int finish(int exit_code, const std::string& error = "");
  /// Rank 0, after finish(): "rank <r>: <error>" of the first other rank whose job failed where
  /// rank 0's did not (its code is then the one finish() returned); "" if none.
  std::string worker_error() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace saunter::dist
