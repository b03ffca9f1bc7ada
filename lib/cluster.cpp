#include "lib/cluster.h"

#include <algorithm>
#include <cstdlib>

namespace gaitlab {

namespace {
ClusterBackend* g_backend = nullptr;
}  // namespace

void SetClusterBackend(ClusterBackend* backend) { g_backend = backend; }
ClusterBackend* GetClusterBackend() { return g_backend; }
int ClusterRank() { return g_backend ? g_backend->rank() : 0; }
int ClusterSize() { return g_backend ? g_backend->size() : 1; }

int LaunchedRanks() {
  // Open MPI's mpirun, MPICH's Hydra (PMI); srun with PMIx says the rank, the step its size.
  auto number = [](const char* name) {
    const char* v = std::getenv(name);
    return v ? std::atoi(v) : 0;
  };
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (number(name) >= 1) return number(name);
  if (std::getenv("PMIX_RANK")) return std::max(1, number("SLURM_STEP_NUM_TASKS"));
  return 1;
}

bool LaunchedByMpiStarter() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}

}  // namespace gaitlab
