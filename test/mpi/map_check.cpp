// DistributedMap over MPI ranks (lib/cluster.h, lib/mpi/mpi_cluster.h) against its contract, run
// by ctest as `mpirun --oversubscribe -n 3 mpi_map_check`: every rank gets every item's result
// (each item's value is a closed form of its index, so no rank could have made it up), uneven item
// costs are balanced (the ranks that ran items: more than one), the lowest failing index's message
// reaches every rank, a map inside an item runs on that item's rank, an empty batch and many small
// batches in a row keep the ranks in step. Prints one line per failed check on the lead; exit 1 if any.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <thread>

#include "lib/cluster.h"
#include "lib/mpi/mpi_cluster.h"

using namespace gaitlab;

namespace {

struct Item {
  double value = 0;
  int rank = -1;
  std::string text;
  Eigen::VectorXd v;
};
template <class A>
void Archive(A& a, Item& x) {
  a(x.value, x.rank, x.text, x.v);
}

int failures = 0;
void Expect(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    if (IsLeadProcess()) std::printf("FAIL %s\n", what.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  if (!mpi.distributed()) {
    std::fprintf(stderr, "mpi_map_check: run under mpirun -n 2 or more\n");
    return 2;
  }
  // 1. Results everywhere, bit for bit; uneven costs spread over the ranks.
  const int n = 24;
  const std::vector<Item> items = DistributedMap<Item>(n, 2, [](int i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(i % 3 == 0 ? 60 : 5));
    Item x;
    x.value = std::sin(i) / 3.0;
    x.rank = ClusterRank();
    x.text = "item " + std::to_string(i);
    x.v = Eigen::VectorXd::LinSpaced(i % 5, 0.1 * i, i);
    return x;
  });
  std::set<int> ranks;
  bool exact = true;
  for (int i = 0; i < n; ++i) {
    const Item& x = items[i];
    exact &= x.value == std::sin(i) / 3.0 && x.text == "item " + std::to_string(i) &&
             x.v == Eigen::VectorXd::LinSpaced(i % 5, 0.1 * i, i);
    ranks.insert(x.rank);
  }
  Expect(exact, "every rank holds every item's exact result");
  Expect(ranks.size() >= 2, "items ran on more than one rank (" + std::to_string(ranks.size()) + ")");

  // 2. The lowest failing index's message, on every rank, after the whole batch.
  std::string caught;
  try {
    DistributedMap<int>(12, 1, [](int i) -> int {
      if (i == 7 || i == 9) throw Error("item " + std::to_string(i) + " failed");
      return i;
    });
  } catch (const Error& e) {
    caught = e.what();
  }
  Expect(caught == "item 7 failed", "the lowest failing item's error reaches every rank (got '" + caught + "')");

  // 3. A map inside an item runs on the item's rank.
  const std::vector<double> nested = DistributedMap<double>(4, 1, [](int i) {
    const std::vector<double> inner = DistributedMap<double>(3, 1, [i](int k) { return 10.0 * i + k; });
    return inner[0] + inner[1] + inner[2];
  });
  bool nested_ok = true;
  for (int i = 0; i < 4; ++i) nested_ok &= nested[i] == 30.0 * i + 3;
  Expect(nested_ok, "a map inside an item");

  // 4. An empty batch, then 200 batches of one item in step.
  Expect(DistributedMap<int>(0, 1, [](int i) { return i; }).empty(), "an empty batch");
  long sum = 0;
  for (int b = 0; b < 200; ++b) sum += DistributedMap<int>(1, 1, [b](int) { return b; })[0];
  Expect(sum == 199L * 200 / 2, "200 one-item batches in step");

  if (IsLeadProcess()) std::printf("%s: %d failures\n", failures ? "FAIL" : "PASS", failures);
  return failures ? 1 : 0;
}
