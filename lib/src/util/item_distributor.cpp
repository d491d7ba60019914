#include "saunter/util/item_distributor.hpp"

namespace saunter {

long distributed_for(long count, const ParallelOptions& opt, ItemDistributor* distributor,
                     const std::function<void(long, int)>& body, const RemoteItems& remote) {
  if (!distributor) return parallel_for(count, opt, body);
  return distributor->run(count, opt, body, remote);
}

}  // namespace saunter
