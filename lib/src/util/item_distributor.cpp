#include "saunter/util/item_distributor.hpp"

#include <cstdint>
#include <utility>

#include "saunter/util/section_bytes.hpp"

namespace saunter {

std::function<std::string(long)> id_task(std::string tag, std::function<long(long)> id_of) {
  return [tag = std::move(tag), id_of = std::move(id_of)](long item) {
    SectionWriter t(tag);
    t.pod(static_cast<std::int64_t>(id_of(item)));
    return section_bytes(t);
  };
}

long read_id_task(const std::string& task, std::string_view tag, long id_count, std::string_view what) {
  SectionReader t = read_section_bytes(task, tag);
  const auto id = t.pod<std::int64_t>();
  t.finish();
  if (id < 0 || id >= id_count) t.corrupt(std::string(what) + " " + std::to_string(id) + " out of range");
  return static_cast<long>(id);
}

long distributed_for(long count, const ParallelOptions& opt, ItemDistributor* distributor,
                     const std::function<void(long, int)>& body, const RemoteItems& remote) {
  if (!distributor) return parallel_for(count, opt, body);
  return distributor->run(count, opt, body, remote);
}

}  // namespace saunter
