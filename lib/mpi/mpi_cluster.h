// The MPI backend of lib/cluster.h (optional: built when CMake finds MPI, e.g. Debian's OpenMPI).
//
// MpiSession, made first thing in main(), starts MPI when the process was launched by an MPI
// starter (mpirun / mpiexec of Open MPI or MPICH, SLURM's srun) and installs the backend; a plain
// `gaitlab ...` never touches MPI. Rank 0 (the lead) serves the items of each DistributedMap batch
// one at a time, first come first served, to the threads of every rank, computing with its own
// threads as well; workers send each result back with their next request; when the batch is done
// the lead sends every rank all the results. Only each rank's main thread calls MPI (FUNNELED), and
// every wait polls with a sleep of at most 2 ms instead of MPI's busy wait, so a rank waiting for
// the others leaves its core to them (ranks may outnumber cores: `mpirun --oversubscribe`).
//
// A rank that dies (killed, out of memory) takes the job with it: the MPI starter stops the other
// ranks and names the dead one ("mpirun noticed that process rank 2 ... exited on signal 9"). The
// lead's checkpoints are written atomically after every update, so `--resume` under any number of
// ranks continues to exactly the uninterrupted result.
#pragma once

#include <string>

namespace gaitlab {

class MpiSession {
 public:
  /// Starts MPI if this process was launched by an MPI starter (else does nothing). On a worker
  /// rank, stdout and stderr then go to /dev/null (only the lead prints).
  MpiSession(int* argc, char*** argv);
  /// Finalises MPI (when it was started) and removes the backend.
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  /// True when MPI was started and the job has more than one rank.
  bool distributed() const;
  /// Ends the whole job for an error on this rank with exit code `code`: the lead prints `line`
  /// and aborts the job at once; a worker waits 3 s (the lead, failing on the same input, aborts
  /// first, so such an error is printed once), then prints `line` naming its rank and aborts.
  [[noreturn]] void Abort(const std::string& line, int code);

 private:
  bool started_ = false;
  int rank_ = 0, size_ = 1;
  int stderr_fd_ = -1;  ///< a worker's own stderr, kept for Abort
};

}  // namespace gaitlab
