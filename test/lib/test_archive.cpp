// Byte archives (lib/archive.h) and DistributedMap's single-process path (lib/cluster.h): values
// come back bit for bit (NaN payloads, signed zeros, denormals, strings with NULs, nested
// vectors, Eigen vectors), and a message cut short or with bytes left over is an Error, not a
// misread; with no backend DistributedMap is ParallelFor with the results kept per index.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "lib/archive.h"
#include "lib/cluster.h"

namespace gaitlab {
namespace {

enum class Colour { kRed = 3, kBlue = -7 };

struct Inner {
  int id = 0;
  std::string name;
};
template <class A>
void Archive(A& a, Inner& x) {
  a(x.id, x.name);
}

struct Outer {
  double d = 0;
  bool flag = false;
  long long big = 0;
  Colour colour = Colour::kRed;
  std::array<double, 3> triple{};
  std::vector<Inner> inners;
  Eigen::VectorXd v;
};
template <class A>
void Archive(A& a, Outer& x) {
  a(x.d, x.flag, x.big, x.colour, x.triple, x.inners, x.v);
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Archive, DoublesComeBackBitForBit) {
  const double quiet_nan_with_payload = [] {
    unsigned long long bits = 0x7ff8000000000123ULL;
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }();
  for (double d : {0.1, -0.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::infinity(),
                   std::nextafter(1.0, 2.0), quiet_nan_with_payload}) {
    EXPECT_TRUE(SameBits(FromBytes<double>(ToBytes(d), "d"), d)) << d;
  }
}

TEST(Archive, NestedStructsRoundTrip) {
  Outer x;
  x.d = std::sqrt(2.0);
  x.flag = true;
  x.big = -(1LL << 60);
  x.colour = Colour::kBlue;
  x.triple = {1.0 / 3, -2.5, 1e300};
  x.inners = {{1, "one"}, {2, std::string("nul\0inside", 10)}, {3, ""}};
  x.v = Eigen::VectorXd::LinSpaced(7, -1, 1);
  const Outer y = FromBytes<Outer>(ToBytes(x), "outer");
  EXPECT_TRUE(SameBits(y.d, x.d));
  EXPECT_EQ(y.flag, x.flag);
  EXPECT_EQ(y.big, x.big);
  EXPECT_EQ(y.colour, Colour::kBlue);
  EXPECT_EQ(y.triple, x.triple);
  ASSERT_EQ(y.inners.size(), 3u);
  EXPECT_EQ(y.inners[1].name, x.inners[1].name);
  EXPECT_EQ(y.inners[1].name.size(), 10u);
  EXPECT_EQ(y.inners[2].id, 3);
  EXPECT_EQ(y.v, x.v);
  // the size is the sum of the parts: nothing padded, nothing added
  const size_t strings = 3 + 10 + 0, counts = 8 * (1 + 3) + 8;  // vector and string lengths, Eigen size
  EXPECT_EQ(ToBytes(x).size(), 8 + 1 + 8 + sizeof(Colour) + 3 * 8 + 3 * 4 + strings + counts + 7 * 8);
}

TEST(Archive, ACutOrOverlongMessageIsAnError) {
  Outer x;
  x.inners = {{1, "one"}};
  x.v = Eigen::VectorXd::Ones(4);
  const std::string bytes = ToBytes(x);
  for (size_t cut : {size_t{0}, size_t{5}, bytes.size() - 1}) {
    EXPECT_THROW(FromBytes<Outer>(bytes.substr(0, cut), "outer"), Error) << cut;
  }
  EXPECT_THROW(FromBytes<Outer>(bytes + "x", "outer"), Error);
  // a length field claiming more than the message holds is refused before any allocation
  std::string huge = ToBytes(static_cast<unsigned long long>(1) << 62);
  EXPECT_THROW(FromBytes<std::string>(huge, "string"), Error);
  EXPECT_THROW(FromBytes<std::vector<double>>(huge, "vector"), Error);
}

TEST(DistributedMap, OneProcessKeepsResultsPerIndexAtAnyThreadCount) {
  ASSERT_EQ(ClusterSize(), 1);
  ASSERT_TRUE(IsLeadProcess());
  for (int threads : {1, 3, 8}) {
    std::vector<int> done(50, 0);
    const std::vector<std::string> out = DistributedMap<std::string>(
        50, threads, [](int i) { return std::string(static_cast<size_t>(i % 7), 'a' + i % 26); },
        [&done](int i) { ++done[i]; });
    ASSERT_EQ(out.size(), 50u);
    for (int i = 0; i < 50; ++i) {
      EXPECT_EQ(out[i], std::string(static_cast<size_t>(i % 7), 'a' + i % 26));
      EXPECT_EQ(done[i], 1) << "on_done once per item";
    }
  }
  EXPECT_TRUE(DistributedMap<int>(0, 2, [](int i) { return i; }).empty());
  EXPECT_THROW(DistributedMap<int>(5, 2, [](int i) -> int { throw Error("item " + std::to_string(i)); }), Error);
}

}  // namespace
}  // namespace gaitlab
