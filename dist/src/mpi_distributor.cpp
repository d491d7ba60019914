#include "saunter/dist/mpi_distributor.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "saunter/dist/job_ended.hpp"
#include "saunter/dist/lost_rank.hpp"

namespace saunter::dist {
namespace {

// Tags: a worker thread's request (with the result of its previous item), rank 0's reply (an item,
// the end of the loop, or the end of the job), a rank's "job over", rank 0's exit code.
constexpr int kRequest = 11, kReply = 12, kDone = 13, kExit = 14;
// The message channel's tag; its messages begin with one byte: data, or rank 0's end of the job.
constexpr int kMessage = 15;
enum Message : std::uint8_t { kData = 0, kJobOver = 1 };
enum Status : std::uint8_t { kHello = 0, kResult = 1, kError = 2 };
enum Reply : std::uint8_t { kTask = 0, kEndLoop = 1, kEndJob = 2 };

struct Out {
  std::string b;
  template <class T>
  void put(T v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
};

struct In {
  const std::string& b;
  std::size_t pos = 0;
  template <class T>
  T get() {
    if (pos + sizeof(T) > b.size()) throw std::logic_error("MPI message too short");
    T v;
    std::memcpy(&v, b.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  std::string rest() const { return b.substr(pos); }
};

void check(int rc, int peer, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char msg[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, msg, &len);
  throw LostRank(peer, std::string(what) + ": " + std::string(msg, static_cast<std::size_t>(len)));
}

// Waits for a message without spinning: OpenMPI's blocking calls poll at full speed, which would
// take a core from the work on a machine whose cores all compute. The pause grows to 1 ms while
// nothing comes (items take milliseconds), and starts short again for each message.
void wait_message(int source, int tag, MPI_Status* st) {
  auto pause = std::chrono::microseconds(10);
  for (;;) {
    int flag = 0;
    check(MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, st), source, "waiting for a message");
    if (flag) return;
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(1000));
  }
}

std::string mpi_receive(const MPI_Status& st) {
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::string b(static_cast<std::size_t>(n), '\0');
  check(MPI_Recv(b.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE), st.MPI_SOURCE,
        "receiving");
  return b;
}

void mpi_send(const std::string& b, int dest, int tag) {
  if (b.size() > static_cast<std::size_t>(INT32_MAX)) throw std::length_error("an MPI message of more than 2 GiB");
  check(MPI_Send(b.data(), static_cast<int>(b.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD), dest, "sending");
}

}  // namespace

struct MpiDistributor::State {
  int rank = 0, size = 1;
  std::uint64_t loops = 0;  // distributed loops entered: every rank counts alike
  // Rank 0: the ranks whose job is over, with their exit code and error line.
  std::vector<char> done;
  std::vector<int> done_code;
  std::vector<std::string> done_message;
  // Rank 0: rank r's "job over" message (its exit code and error line).
  void take_done(std::size_t r, const std::string& msg) {
    In in{msg};
    done[r] = 1;
    done_code[r] = in.get<std::int32_t>();
    done_message[r] = in.rest();
  }
  std::string worker_error;
  // Other ranks: one exchange with rank 0 at a time (MPI_THREAD_SERIALIZED), and whether rank 0
  // has ended the job.
  std::mutex mpi;
  bool ended = false;
  // Whether the job asked for the channel (the other ranks may then wait in it for rank 0).
  bool channel_used = false;
  // Rank 0: requests of ranks that already went on to a later loop (they ended every slot of the
  // loop rank 0 still serves, for a slower rank): (rank, message), served when rank 0 gets there.
  std::vector<std::pair<int, std::string>> early;
};

bool MpiDistributor::launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

MpiDistributor::MpiDistributor(int* argc, char*** argv) : s_(std::make_unique<State>()) {
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("MPI could not start (MPI_Init_thread)");
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("this MPI library does not support MPI_THREAD_SERIALIZED");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &s_->rank);
  MPI_Comm_size(MPI_COMM_WORLD, &s_->size);
  s_->done.assign(static_cast<std::size_t>(s_->size), 0);
  s_->done_code.assign(static_cast<std::size_t>(s_->size), 0);
  s_->done_message.assign(static_cast<std::size_t>(s_->size), "");
}

MpiDistributor::~MpiDistributor() { MPI_Finalize(); }

bool MpiDistributor::gathers() const { return s_->rank == 0; }
int MpiDistributor::processes() const { return s_->size; }
int MpiDistributor::rank() const { return s_->rank; }

long MpiDistributor::run(long count, const ParallelOptions& opt, const std::function<void(long, int)>& body,
                         const RemoteItems& remote) {
  State& s = *s_;
  const std::uint64_t loop = ++s.loops;
  const int nw = workers(opt, count);
  const ParallelOptions local{opt.threads, nullptr};

  if (s.rank != 0) {
    // Each worker slot asks for an item, runs it, and asks again with the result.
    parallel_for(nw, local, [&](long, int w) {
      long item = -1;
      Status status = kHello;
      std::string payload;
      for (;;) {
        Out req;
        req.put(loop);
        req.put(static_cast<std::int32_t>(nw));
        req.put(static_cast<std::int64_t>(item));
        req.put(static_cast<std::uint8_t>(status));
        req.b += payload;
        std::string rep;
        {
          std::lock_guard<std::mutex> lock(s.mpi);
          if (s.ended) throw JobEnded();
          mpi_send(req.b, 0, kRequest);
          MPI_Status st;
          wait_message(0, kReply, &st);
          rep = mpi_receive(st);
          if (!rep.empty() && static_cast<std::uint8_t>(rep[0]) == kEndJob) s.ended = true;
        }
        In in{rep};
        const auto kind = in.get<std::uint8_t>();
        item = static_cast<long>(in.get<std::int64_t>());
        if (kind == kEndLoop) return;
        if (kind == kEndJob) throw JobEnded();
        try {
          payload = remote.run(in.rest(), w);
          status = kResult;
        } catch (const std::exception& e) {
          payload = e.what();
          status = kError;
        }
      }
    });
    return 0;
  }

  // Rank 0: one counter hands items out in index order, to its own threads and to the requests
  // of the other ranks, which a thread of its own serves.
  std::mutex mu;
  long next = 0;
  bool halt = false;
  std::exception_ptr error;
  auto take = [&]() -> long {
    std::lock_guard<std::mutex> lock(mu);
    if (halt || next >= count || (opt.stop && opt.stop->load())) return -1;
    return next++;
  };
  auto fail = [&](std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(mu);
    if (!error) error = e;
    halt = true;
  };
  std::thread service([&] {
    try {
      const auto n = static_cast<std::size_t>(s.size);
      std::vector<int> slots(n, -1), ended(n, 0);
      std::vector<long> busy(n, 0);
      auto over = [&] {
        for (std::size_t r = 1; r < n; ++r)
          if (!s.done[r] && (slots[r] < 0 || ended[r] < slots[r])) return false;
        return true;
      };
      // The requests of this loop that came early, in the order they came, then new messages.
      std::vector<std::pair<int, std::string>> queued;
      for (auto& e : s.early) queued.push_back(std::move(e));
      s.early.clear();
      std::size_t next_queued = 0;
      while (!over()) {
        int r = 0, tag = kRequest;
        std::string msg;
        if (next_queued < queued.size()) {
          r = queued[next_queued].first, msg = std::move(queued[next_queued].second);
          ++next_queued;
        } else {
          MPI_Status st;
          wait_message(MPI_ANY_SOURCE, MPI_ANY_TAG, &st);
          r = st.MPI_SOURCE, tag = st.MPI_TAG;
          msg = mpi_receive(st);
        }
        const auto ru = static_cast<std::size_t>(r);
        In in{msg};
        if (tag == kDone) {  // its job ended before or in this loop (an error on that rank)
          s.take_done(ru, msg);
          if (busy[ru] > 0) throw LostRank(r, "its job ended with items unfinished: " + s.done_message[ru]);
          continue;
        }
        if (tag != kRequest) throw std::logic_error("unexpected MPI message tag " + std::to_string(tag));
        const auto l = in.get<std::uint64_t>();
        if (l > loop) {  // that rank is done with this loop and waits in the next: answer it there
          s.early.emplace_back(r, std::move(msg));
          continue;
        }
        slots[ru] = in.get<std::int32_t>();
        const long item = static_cast<long>(in.get<std::int64_t>());
        const auto status = in.get<std::uint8_t>();
        if (l != loop)
          throw std::logic_error("rank " + std::to_string(r) + " is in distributed loop " + std::to_string(l) +
                                 ", rank 0 in loop " + std::to_string(loop));
        if (status == kResult) {
          --busy[ru];
          try {
            remote.accept(item, in.rest());
          } catch (...) {
            fail(std::current_exception());
          }
        } else if (status == kError) {
          --busy[ru];
          fail(std::make_exception_ptr(std::runtime_error("rank " + std::to_string(r) + ": " + in.rest())));
        }
        Out rep;
        long i = take();
        std::string task;
        if (i >= 0) {
          try {
            task = remote.task(i);
          } catch (...) {
            fail(std::current_exception());
            i = -1;
          }
        }
        if (i >= 0) {
          rep.put(static_cast<std::uint8_t>(kTask));
          rep.put(static_cast<std::int64_t>(i));
          rep.b += task;
          ++busy[ru];
        } else {
          rep.put(static_cast<std::uint8_t>(kEndLoop));
          rep.put(static_cast<std::int64_t>(-1));
          ++ended[ru];
        }
        mpi_send(rep.b, r, kReply);
      }
    } catch (...) {
      fail(std::current_exception());
    }
  });
  try {
    parallel_for(nw, local, [&](long, int w) {
      for (long i; (i = take()) >= 0;) body(i, w);
    });
  } catch (...) {
    fail(std::current_exception());
  }
  service.join();
  if (error) std::rethrow_exception(error);
  return std::min(next, count);
}

void MpiDistributor::send(int dest, const std::string& bytes) {
  std::string m(1, static_cast<char>(kData));
  m += bytes;
  mpi_send(m, dest, kMessage);
}

std::string MpiDistributor::receive(int source) {
  State& s = *s_;
  for (;;) {
    MPI_Status st;
    wait_message(source, MPI_ANY_TAG, &st);
    std::string msg = mpi_receive(st);
    if (st.MPI_TAG == kMessage) {
      if (msg.empty()) throw std::logic_error("an empty channel message");
      if (static_cast<std::uint8_t>(msg[0]) == kJobOver) {
        s.ended = true;
        throw JobEnded();
      }
      return msg.substr(1);
    }
    if (s.rank != 0 && st.MPI_TAG == kReply && !msg.empty() && static_cast<std::uint8_t>(msg[0]) == kEndJob) {
      s.ended = true;
      throw JobEnded();
    }
    if (s.rank == 0 && st.MPI_TAG == kDone) {  // its job ended while rank 0 waits for its messages
      const auto r = static_cast<std::size_t>(st.MPI_SOURCE);
      s.take_done(r, msg);
      throw LostRank(st.MPI_SOURCE, "its job ended: " + (s.done_message[r].empty() ? std::string("no message")
                                                                                   : s.done_message[r]));
    }
    throw std::logic_error("rank " + std::to_string(st.MPI_SOURCE) + " sent MPI tag " + std::to_string(st.MPI_TAG) +
                           " where a channel message was expected");
  }
}

int MpiDistributor::finish(int exit_code, const std::string& error) {
  State& s = *s_;
  if (s.rank != 0) {
    Out done;
    done.put(static_cast<std::int32_t>(exit_code));
    done.b += error;
    mpi_send(done.b, 0, kDone);
    for (;;) {  // rank 0's end-of-job note to the channel may come first: it is for a rank that waits there
      MPI_Status st;
      wait_message(0, MPI_ANY_TAG, &st);
      const std::string msg = mpi_receive(st);
      if (st.MPI_TAG != kExit) continue;
      In in{msg};
      return in.get<std::int32_t>();
    }
  }
  // Ranks still waiting in a loop rank 0 has left (it failed or was stopped before reaching it)
  // are told the job is over; so are those that may wait for a channel message (a job that uses
  // the channel, or one that failed before it could: they all begin by waiting for rank 0).
  const auto n = static_cast<std::size_t>(s.size);
  if (s.channel_used) {
    const std::string over(1, static_cast<char>(kJobOver));
    for (std::size_t r = 1; r < n; ++r)
      if (!s.done[r]) mpi_send(over, static_cast<int>(r), kMessage);
  }
  for (;;) {
    if (std::count(s.done.begin() + 1, s.done.end(), 1) == static_cast<long>(n) - 1) break;
    MPI_Status st;
    wait_message(MPI_ANY_SOURCE, MPI_ANY_TAG, &st);
    const std::string msg = mpi_receive(st);
    const auto r = static_cast<std::size_t>(st.MPI_SOURCE);
    if (st.MPI_TAG == kDone) {
      s.take_done(r, msg);
    } else if (st.MPI_TAG == kRequest) {
      Out rep;
      rep.put(static_cast<std::uint8_t>(kEndJob));
      rep.put(static_cast<std::int64_t>(-1));
      mpi_send(rep.b, st.MPI_SOURCE, kReply);
    }
  }
  // Rank 0's code, unless it succeeded where another rank did not.
  int code = exit_code;
  for (std::size_t r = 1; r < n && code == 0; ++r)
    if (s.done_code[r] != 0) {
      code = s.done_code[r];
      s.worker_error = "rank " + std::to_string(r) + ": " + s.done_message[r];
    }
  Out c;
  c.put(static_cast<std::int32_t>(code));
  for (std::size_t r = 1; r < n; ++r) mpi_send(c.b, static_cast<int>(r), kExit);
  return code;
}

MessageChannel* MpiDistributor::channel() {
  s_->channel_used = true;
  return this;
}

std::string MpiDistributor::worker_error() const { return s_->worker_error; }

}  // namespace saunter::dist
