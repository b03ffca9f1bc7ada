// Keyed, counter-based random streams: every number is a pure function of its key.
//
// Parallel rollouts must not share a generator, or the result would depend on which thread ran
// first.  Here a stream is named by (seed, a, b, c) -- for PI2: (seed, purpose, update, rollout)
// -- and its i-th number is computed from that name and i alone, with the Philox4x32-10 block
// function (Salmon, Moraes, Dror, Shaw, "Parallel random numbers: as easy as 1, 2, 3", SC 2011).
// Two streams with different names are statistically independent; the same name always gives
// the same numbers, whatever thread, order or process draws them.
//
// Layout: the 64-bit seed is the Philox key; the 128-bit counter is (block, a, b, c), where
// `block` counts the 4-word blocks drawn so far from this stream (so a stream holds 2^32 blocks
// = 2^33 doubles; drawing more is an error).
//
// Header-only on purpose: no state besides the stream's own, no allocation, no locks.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "lib/error.h"
#include "lib/math.h"

namespace gaitlab {

/// One Philox4x32-10 block: 4 output words from a 4-word counter and a 2-word key.
/// Matches the Random123 reference (its known-answer vectors are in test/lib/test_random.cpp).
inline std::array<std::uint32_t, 4> Philox4x32_10(std::array<std::uint32_t, 4> ctr,
                                                  std::array<std::uint32_t, 2> key) {
  constexpr std::uint64_t kMul0 = 0xD2511F53u;  // multiplier of words 0 and 1
  constexpr std::uint64_t kMul1 = 0xCD9E8D57u;  // multiplier of words 2 and 3
  constexpr std::uint32_t kWeyl0 = 0x9E3779B9u;  // key increments (golden ratio, sqrt(3)-1)
  constexpr std::uint32_t kWeyl1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      key[0] += kWeyl0;
      key[1] += kWeyl1;
    }
    const std::uint64_t p0 = kMul0 * ctr[0];
    const std::uint64_t p1 = kMul1 * ctr[2];
    ctr = {static_cast<std::uint32_t>(p1 >> 32) ^ ctr[1] ^ key[0], static_cast<std::uint32_t>(p1),
           static_cast<std::uint32_t>(p0 >> 32) ^ ctr[3] ^ key[1], static_cast<std::uint32_t>(p0)};
  }
  return ctr;
}

/// A stream of random numbers named by (seed, a, b, c). Cheap to construct: make one per
/// rollout where it is needed instead of passing generators around.
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed, std::uint32_t a = 0, std::uint32_t b = 0,
                        std::uint32_t c = 0)
      : key_{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)},
        a_(a), b_(b), c_(c) {}

  /// The next 32 random bits.
  std::uint32_t NextU32() {
    if (used_ == 4) Refill();
    return words_[used_++];
  }

  /// The next 64 random bits (two words).
  std::uint64_t NextU64() {
    const std::uint64_t lo = NextU32();
    const std::uint64_t hi = NextU32();
    return lo | (hi << 32);
  }

  /// Uniform on [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

  /// Uniform on (0, 1): never 0, so safe under log().
  double UniformOpen() { return (static_cast<double>(NextU64() >> 11) + 0.5) * 0x1.0p-53; }

  /// Standard normal N(0, 1) by the Box-Muller transform (pairs; the second is kept for the
  /// next call).  Uses only log/sqrt/cos/sin, so it is the same on every run of a build.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = UniformOpen();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double angle = kTwoPi * u2;
    spare_ = r * std::sin(angle);
    has_spare_ = true;
    return r * std::cos(angle);
  }

  /// n independent standard normals.
  Eigen::VectorXd NormalVector(int n) {
    Eigen::VectorXd z(n);
    for (int i = 0; i < n; ++i) z[i] = Normal();
    return z;
  }

  /// Number of 4-word blocks drawn so far.
  std::uint64_t blocks_drawn() const { return block_; }

 private:
  void Refill() {
    Require(block_ <= 0xFFFFFFFFu, "RandomStream: more than 2^32 blocks drawn from one stream");
    words_ = Philox4x32_10({static_cast<std::uint32_t>(block_), a_, b_, c_}, key_);
    ++block_;
    used_ = 0;
  }

  std::array<std::uint32_t, 2> key_;
  std::uint32_t a_, b_, c_;
  std::uint64_t block_ = 0;
  std::array<std::uint32_t, 4> words_{};
  int used_ = 4;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace gaitlab
