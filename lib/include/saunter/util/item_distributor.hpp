#pragma once
/// The seam between a parallel loop and other processes (MPI ranks): a loop whose items can also
/// run elsewhere gives, besides its body, how an item is described to another process, how that
/// process runs it, and how its result is taken back. The distributor (saunter::dist, over MPI)
/// hands the items out; this header knows no MPI, so every layer may offer its loops to it.
///
/// Every process runs the same program (SPMD): each reaches the same distributed loops in the
/// same order. One process gathers: it owns the item list (it may have resumed some items from a
/// checkpoint that the others never read), hands items out on request, runs some itself and sees
/// every result through the loop's usual commit path. The others only run what they are sent.
#include <functional>
#include <string>
#include <string_view>

#include "saunter/util/message_channel.hpp"
#include "saunter/util/parallel.hpp"

namespace saunter {

/// How the items of one loop run in another process. Results travel as bytes, so that what the
/// gatherer takes in is exactly what the other process computed (doubles bit for bit).
struct RemoteItems {
  /// On the gatherer, when item `item` is handed to another process: all that process needs to run
  /// it (which slope, which row, the attractors known so far, ...).
  std::function<std::string(long item)> task;
  /// On another process: runs one task on worker slot `worker` (as a parallel_for body would be
  /// called) and returns its result.
  std::function<std::string(const std::string& task, int worker)> run;
  /// On the gatherer: takes in the result of `item` as if the body had computed it here (commit it,
  /// call the loop's hooks). Called from one thread at a time, concurrently with the local bodies.
  std::function<void(long item, const std::string& result)> accept;
};

class ItemDistributor {
 public:
  virtual ~ItemDistributor() = default;
  /// Whether this process gathers the results and writes the outputs (exactly one process does).
  virtual bool gathers() const = 0;
  /// How many processes share the loops.
  virtual int processes() const = 0;
  /// The gatherer: runs items [0, count) with parallel_for's guarantees (items handed out in index
  /// order, one at a time; opt.stop ends the handing out; the first exception is rethrown once
  /// every item handed out has come back) and returns how many items ran. Any other process: runs
  /// the tasks it is sent, on opt.threads threads and at most workers(opt, count) at a time, until
  /// the gatherer ends the loop; returns 0.
  virtual long run(long count, const ParallelOptions& opt, const std::function<void(long item, int worker)>& body,
                   const RemoteItems& remote) = 0;
  /// Messages between the same processes, for work that is not a loop of items (Ape-X's units on
  /// other processes); null if this distributor has none.
  virtual MessageChannel* channel() { return nullptr; }
};

/// The task of a loop whose item i stands for id `id_of(i)` of a set every process knows (a grid
/// slope, a run of a study) while only the gatherer knows which ids are left (it read the
/// checkpoint): the id itself, in a codec section tagged `tag` (4 characters).
std::function<std::string(long item)> id_task(std::string tag, std::function<long(long item)> id_of);
/// The id of a task made by id_task; throws std::invalid_argument (the section is corrupt) unless it
/// is in [0, id_count). `what` names the ids in that message ("slope", "run").
long read_id_task(const std::string& task, std::string_view tag, long id_count, std::string_view what);

/// parallel_for(count, opt, body), with the items shared over the processes of `distributor` if it
/// is set. Every process must call it for the same loops in the same order (with an empty loop too).
long distributed_for(long count, const ParallelOptions& opt, ItemDistributor* distributor,
                     const std::function<void(long item, int worker)>& body, const RemoteItems& remote);

}  // namespace saunter
