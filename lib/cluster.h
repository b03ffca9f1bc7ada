// The processes of one run: a single process by default, the ranks of an MPI job when the
// command line is started by `mpirun` (lib/mpi/mpi_cluster.h installs that backend).
//
// Every rank runs the same program on the same inputs (SPMD). The work that costs — rollouts,
// validation runs, stress scenarios — goes through DistributedMap: rank 0 (the lead) hands the
// items out one at a time to whichever thread of whichever rank is free (dynamic load balancing),
// workers return each item's result as bytes (lib/archive.h), and when the batch is complete every
// rank holds every result, bit for bit as if it had computed it. Everything between batches (the
// PI2 update, the speed-model fit) is cheap and runs on every rank alike, so all ranks stay in the
// same state and the results equal a single process's with the same seed, whatever the number of
// ranks or threads: each item depends only on its index, never on who ran it.
//
// Only the lead writes: on a worker rank the file writers of lib/ (WriteFileAtomic,
// AtomicFileWriter, MakeDirectories, DirLock, the plots) do nothing, and its stdout and stderr are
// closed by the CLI. Reading is the same on every rank, so a resumed run reads its checkpoints on a
// file system all ranks share (as on any cluster).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "lib/archive.h"
#include "lib/error.h"
#include "lib/parallel.h"

namespace gaitlab {

/// How a batch of work items is spread: over local threads (the default) or over MPI ranks.
class ClusterBackend {
 public:
  virtual ~ClusterBackend() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Runs fn(i) for every i in [0, n) somewhere in the job with up to `threads` threads per rank
  /// and fills, on every rank, results[i] with fn(i)'s bytes, or errors[i] with the message of
  /// what it threw (results[i] then empty). on_done(i) is called on the lead as item i finishes
  /// (from any thread; may be empty).
  virtual void Map(int n, int threads, const std::function<std::string(int)>& fn,
                   const std::function<void(int)>& on_done, std::vector<std::string>* results,
                   std::vector<std::string>* errors) = 0;
};

/// Installs the job's backend (null: back to one process). Not thread-safe: call before any work.
void SetClusterBackend(ClusterBackend* backend);
/// The backend installed, or null for a single process.
ClusterBackend* GetClusterBackend();

/// This process's rank (0 for a single process) and the number of ranks (1).
int ClusterRank();
int ClusterSize();
/// The number of ranks an MPI starter (Open MPI's or MPICH's mpirun, SLURM's srun) launched this
/// process among, read from the environment it sets; 1 when no starter did. A build without MPI
/// uses it to refuse running N independent copies of one job into the same folder.
int LaunchedRanks();
/// True if an MPI starter launched this process (whatever the number of ranks).
bool LaunchedByMpiStarter();
/// True on rank 0, the only process that writes files or prints.
inline bool IsLeadProcess() { return ClusterRank() == 0; }

/// results[i] = fn(i) for i in [0, n), on every rank, however the items were spread; on_done(i)
/// runs on the lead once item i is finished. With one process this is ParallelFor on `threads`
/// threads (0 = one per core), results kept as they are; across ranks each result travels as
/// the bytes of its Archive function, so R needs one (lib/archive.h). If items throw, the lowest
/// index's error reaches the caller on every rank after the batch (a gaitlab::Error carrying its
/// message when it was thrown on another rank).
template <class R>
std::vector<R> DistributedMap(int n, int threads, const std::function<R(int)>& fn,
                              const std::function<void(int)>& on_done = {}) {
  std::vector<R> out(n > 0 ? n : 0);
  ClusterBackend* backend = GetClusterBackend();
  if (!backend || backend->size() <= 1) {
    ParallelFor(n, threads, [&](int i, int) {
      out[i] = fn(i);
      if (on_done) on_done(i);
    });
    return out;
  }
  std::vector<std::string> bytes, errors;
  backend->Map(n, threads, [&fn](int i) { return ToBytes(fn(i)); }, on_done, &bytes, &errors);
  for (int i = 0; i < n; ++i) {
    if (!errors[i].empty()) throw Error(errors[i]);
    out[i] = FromBytes<R>(bytes[i], "result " + std::to_string(i) + " from another rank");
  }
  return out;
}

}  // namespace gaitlab
