#include "lib/mpi/mpi_cluster.h"

#include <fcntl.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>

#include "lib/cluster.h"

namespace gaitlab {

namespace {

constexpr int kTagRequest = 1;  // worker -> lead: {batch, threads, index or -1, error, bytes}
constexpr int kTagAssign = 2;   // lead -> worker: {batch, index or -1 = no more}
constexpr int kTagResults = 3;  // lead -> worker: {batch, results, errors}

void Check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw Error(std::string("MPI: ") + what + " failed (error " + std::to_string(rc) + ")");
}

// Polls instead of MPI's blocking calls, which spin a core: the sleep grows from 20 us to 2 ms
// while nothing arrives (a rollout takes 0.1-1 s, so the latency is noise).
class Backoff {
 public:
  void Reset() { us_ = 20; }
  void Wait() {
    std::this_thread::sleep_for(std::chrono::microseconds(us_));
    us_ = std::min(2000, 2 * us_);
  }

 private:
  int us_ = 20;
};

// A message from `source` (MPI_ANY_SOURCE: anyone) with `tag`, if one is waiting.
bool TryReceive(int source, int tag, std::string* bytes, int* from) {
  int flag = 0;
  MPI_Status st;
  Check(MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
  if (!flag) return false;
  int count = 0;
  Check(MPI_Get_count(&st, MPI_BYTE, &count), "MPI_Get_count");
  bytes->assign(static_cast<size_t>(count), '\0');
  Check(MPI_Recv(bytes->data(), count, MPI_BYTE, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  if (from) *from = st.MPI_SOURCE;
  return true;
}

std::string Receive(int source, int tag) {
  std::string bytes;
  Backoff backoff;
  while (!TryReceive(source, tag, &bytes, nullptr)) backoff.Wait();
  return bytes;
}

void Send(const std::string& bytes, int dest, int tag) {
  MPI_Request req;
  Check(MPI_Isend(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD, &req), "MPI_Isend");
  Backoff backoff;
  for (int done = 0;;) {
    Check(MPI_Test(&req, &done, MPI_STATUS_IGNORE), "MPI_Test");
    if (done) return;
    backoff.Wait();
  }
}

struct Request {
  long long batch = 0;
  int threads = 0, index = -1;
  bool failed = false;
  std::string bytes;  // the result, or the error's message
};
template <class A>
void Archive(A& a, Request& r) {
  a(r.batch, r.threads, r.index, r.failed, r.bytes);
}

struct Assignment {
  long long batch = 0;
  int index = -1;
};
template <class A>
void Archive(A& a, Assignment& x) {
  a(x.batch, x.index);
}

struct Results {
  long long batch = 0;
  std::vector<std::string> results, errors;
};
template <class A>
void Archive(A& a, Results& x) {
  a(x.batch, x.results, x.errors);
}

// Joins a batch's threads however the scope ends (after `stop` tells them to finish), so an error
// of the MPI exchange reaches the caller instead of std::terminate.
class Joiner {
 public:
  explicit Joiner(std::function<void()> stop) : stop_(std::move(stop)) {}
  ~Joiner() { Join(); }
  std::vector<std::thread>& threads() { return threads_; }
  void Join() {
    if (threads_.empty()) return;
    stop_();
    for (std::thread& th : threads_) th.join();
    threads_.clear();
  }

 private:
  std::function<void()> stop_;
  std::vector<std::thread> threads_;
};

// Runs item i into (bytes, error message).
void RunItem(const std::function<std::string(int)>& fn, int i, std::string* bytes, std::string* error) {
  try {
    *bytes = fn(i);
  } catch (const std::exception& e) {
    *error = e.what()[0] ? e.what() : "error without a message";
  } catch (...) {
    *error = "unknown exception";
  }
}

class MpiBackend : public ClusterBackend {
 public:
  MpiBackend(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void Map(int n, int threads, const std::function<std::string(int)>& fn, const std::function<void(int)>& on_done,
           std::vector<std::string>* results, std::vector<std::string>* errors) override {
    results->assign(n > 0 ? n : 0, {});
    errors->assign(n > 0 ? n : 0, {});
    if (n <= 0) return;  // every rank sees the same n: nothing to exchange
    const int t = threads > 0 ? threads : HardwareThreads();
    if (in_batch_.exchange(true)) {
      // A map inside an item runs on the rank that runs the item.
      ParallelFor(n, t, [&](int i, int) {
        RunItem(fn, i, &(*results)[i], &(*errors)[i]);
        if (on_done) on_done(i);
      });
      return;
    }
    struct Reset {
      std::atomic<bool>& flag;
      ~Reset() { flag = false; }
    } reset{in_batch_};
    ++batch_;
    if (rank_ == 0) {
      Lead(n, t, fn, on_done, results, errors);
    } else {
      Work(t, fn, results, errors);
    }
  }

 private:
  void Lead(int n, int t, const std::function<std::string(int)>& fn, const std::function<void(int)>& on_done,
            std::vector<std::string>* results, std::vector<std::string>* errors) {
    std::atomic<int> next{0}, finished{0};
    auto finish = [&](int i) {
      if (on_done) on_done(i);
      ++finished;
    };
    // The lead's own threads take items from the same counter as the workers.
    Joiner pool([&] {});  // they stop by themselves once the counter passes n
    for (int k = 0; k < t; ++k)
      pool.threads().emplace_back([&] {
        for (int i = next++; i < n; i = next++) {
          RunItem(fn, i, &(*results)[i], &(*errors)[i]);
          finish(i);
        }
      });
    // Serve the workers until every item is in and every worker thread has been told "no more".
    std::vector<int> heard(size_, 0), closed(size_, 0);
    auto all_closed = [&] {
      for (int w = 1; w < size_; ++w)
        if (heard[w] == 0 || closed[w] < heard[w]) return false;
      return true;
    };
    Backoff backoff;
    std::string bytes;
    int from = 0;
    struct StopOnError {  // an exception below: no new items for the lead's threads
      std::atomic<int>& next;
      int n;
      bool done = false;
      ~StopOnError() {
        if (!done) next = n;
      }
    } stop_on_error{next, n};
    while (!(finished == n && all_closed())) {
      if (!TryReceive(MPI_ANY_SOURCE, kTagRequest, &bytes, &from)) {
        backoff.Wait();
        continue;
      }
      backoff.Reset();
      const Request req = FromBytes<Request>(bytes, "MPI request from rank " + std::to_string(from));
      Require(req.batch == batch_, "MPI: rank " + std::to_string(from) + " is at batch " + std::to_string(req.batch) +
                                       ", the lead at " + std::to_string(batch_) + " (ranks run different work)");
      heard[from] = req.threads;
      if (req.index >= 0) {
        Require(req.index < n, "MPI: rank " + std::to_string(from) + " returned item " + std::to_string(req.index) +
                                   " of a batch of " + std::to_string(n));
        (req.failed ? (*errors)[req.index] : (*results)[req.index]) = req.bytes;
        finish(req.index);
      }
      Assignment a{batch_, next++};
      if (a.index >= n) a.index = -1, ++closed[from];
      Send(ToBytes(a), from, kTagAssign);
    }
    stop_on_error.done = true;
    pool.Join();
    const std::string all = ToBytes(Results{batch_, *results, *errors});
    for (int w = 1; w < size_; ++w) Send(all, w, kTagResults);
  }

  void Work(int t, const std::function<std::string(int)>& fn, std::vector<std::string>* results,
            std::vector<std::string>* errors) {
    // The main thread talks to the lead; t threads compute what it is given.
    std::mutex m;
    std::condition_variable cv;
    std::deque<int> todo;
    std::vector<Request> done;
    bool stop = false;
    Joiner pool([&] {
      {
        std::lock_guard<std::mutex> lock(m);
        stop = true;
      }
      cv.notify_all();
    });
    for (int k = 0; k < t; ++k)
      pool.threads().emplace_back([&] {
        for (;;) {
          int i = -1;
          {
            std::unique_lock<std::mutex> lock(m);
            cv.wait(lock, [&] { return stop || !todo.empty(); });
            if (todo.empty()) return;
            i = todo.front();
            todo.pop_front();
          }
          Request r{batch_, t, i, false, {}};
          std::string error;
          RunItem(fn, i, &r.bytes, &error);
          if (!error.empty()) r.failed = true, r.bytes = error;
          std::lock_guard<std::mutex> lock(m);
          done.push_back(std::move(r));
        }
      });
    for (int k = 0; k < t; ++k) Send(ToBytes(Request{batch_, t, -1, false, {}}), 0, kTagRequest);
    int open = t;  // slots (one per thread) not yet told "no more"
    Backoff backoff;
    std::string bytes;
    while (open > 0) {
      bool busy = false;
      std::vector<Request> out;
      {
        std::lock_guard<std::mutex> lock(m);
        out.swap(done);
      }
      for (const Request& r : out) Send(ToBytes(r), 0, kTagRequest), busy = true;
      if (TryReceive(0, kTagAssign, &bytes, nullptr)) {
        const Assignment a = FromBytes<Assignment>(bytes, "MPI assignment from the lead");
        Require(a.batch == batch_, "MPI: the lead is at batch " + std::to_string(a.batch) + ", rank " +
                                       std::to_string(rank_) + " at " + std::to_string(batch_));
        if (a.index < 0) {
          --open;
        } else {
          std::lock_guard<std::mutex> lock(m);
          todo.push_back(a.index);
          cv.notify_one();
        }
        busy = true;
      }
      if (busy) {
        backoff.Reset();
      } else {
        backoff.Wait();
      }
    }
    pool.Join();
    Results all = FromBytes<Results>(Receive(0, kTagResults), "MPI results from the lead");
    Require(all.batch == batch_ && all.results.size() == results->size(), "MPI: the lead's results are for another batch");
    *results = std::move(all.results);
    *errors = std::move(all.errors);
  }

  const int rank_, size_;
  long long batch_ = 0;
  std::atomic<bool> in_batch_{false};
};

MpiBackend* g_mpi = nullptr;

}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  if (!LaunchedByMpiStarter()) return;
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    std::fprintf(stderr, "gaitlab: error: MPI_Init_thread failed\n");
    std::exit(2);
  }
  started_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (size_ <= 1) return;  // one rank: the plain single-process path
  g_mpi = new MpiBackend(rank_, size_);
  SetClusterBackend(g_mpi);
  if (rank_ > 0) {
    std::fflush(stdout);
    std::fflush(stderr);
    stderr_fd_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::close(null);
    }
  }
}

MpiSession::~MpiSession() {
  if (!started_) return;
  if (size_ > 1) {
    // Wait for the others (the lead may still be writing its report) without spinning a core:
    // MPI_Finalize's own barrier busy-waits.
    MPI_Request req;
    if (MPI_Ibarrier(MPI_COMM_WORLD, &req) == MPI_SUCCESS) {
      Backoff backoff;
      for (int done = 0; MPI_Test(&req, &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && !done;) backoff.Wait();
    }
  }
  SetClusterBackend(nullptr);
  delete g_mpi;
  g_mpi = nullptr;
  MPI_Finalize();
}

bool MpiSession::distributed() const { return started_ && size_ > 1; }

void MpiSession::Abort(const std::string& line, int code) {
  if (rank_ == 0) {
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  } else {
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const std::string text = line + " (on MPI rank " + std::to_string(rank_) + ")\n";
    if (stderr_fd_ >= 0 && ::write(stderr_fd_, text.data(), text.size()) < 0) {
      // nothing more to do: the job ends below either way
    }
  }
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

}  // namespace gaitlab
