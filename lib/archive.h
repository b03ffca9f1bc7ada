// Byte archives: the exact binary image of a result, for shipping it between processes (MPI ranks).
//
//     ByteWriter w;  Archive(w, summary);  std::string bytes = w.str();
//     ByteReader r(bytes);  TrotSummary s;  Archive(r, s);  r.Finish("summary");
//
// One function per struct lists its fields once for both directions: `template <class A> void
// Archive(A& a, T& x) { a(x.field1, x.field2, ...); }` (found by argument-dependent lookup).
// Numbers travel as their bytes (a double comes back bit for bit, NaN and signed zero included),
// which is what makes a result computed on another rank identical to one computed here. Both ends
// run the same binary, so byte order and type sizes agree. A reader that runs out of bytes, or
// has bytes left in Finish(), throws Error: a message cut short or a struct listed differently.
#pragma once

#include <array>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "lib/error.h"

namespace gaitlab {

class ByteWriter {
 public:
  static constexpr bool kReading = false;
  template <class... T>
  void operator()(const T&... x) {
    (Put(x), ...);
  }
  const std::string& str() const { return bytes_; }

 private:
  template <class T>
  void Put(const T& x) {
    if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
      bytes_.append(reinterpret_cast<const char*>(&x), sizeof x);
    } else {
      Archive(*this, const_cast<T&>(x));
    }
  }
  void Put(const std::string& s) {
    Put(static_cast<unsigned long long>(s.size()));
    bytes_ += s;
  }
  template <class T, size_t N>
  void Put(const std::array<T, N>& a) {
    for (const T& x : a) Put(x);
  }
  template <class T>
  void Put(const std::vector<T>& v) {
    Put(static_cast<unsigned long long>(v.size()));
    for (const T& x : v) Put(x);
  }
  void Put(const Eigen::VectorXd& v) {
    Put(static_cast<long long>(v.size()));
    bytes_.append(reinterpret_cast<const char*>(v.data()), sizeof(double) * static_cast<size_t>(v.size()));
  }
  std::string bytes_;
};

class ByteReader {
 public:
  static constexpr bool kReading = true;
  explicit ByteReader(const std::string& bytes) : bytes_(bytes) {}
  template <class... T>
  void operator()(T&... x) {
    (Get(x), ...);
  }
  /// Throws Error naming `what` unless every byte has been read.
  void Finish(const std::string& what) const {
    Require(pos_ == bytes_.size(), what + ": " + std::to_string(bytes_.size() - pos_) + " bytes left over");
  }

 private:
  void Take(void* out, size_t n) {
    Require(n <= bytes_.size() - pos_, "byte archive: message cut short");
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
  }
  template <class T>
  void Get(T& x) {
    if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
      Take(&x, sizeof x);
    } else {
      Archive(*this, x);
    }
  }
  void Get(std::string& s) {
    unsigned long long n = 0;
    Get(n);
    Require(n <= bytes_.size() - pos_, "byte archive: message cut short");
    s.assign(bytes_.data() + pos_, n);
    pos_ += n;
  }
  template <class T, size_t N>
  void Get(std::array<T, N>& a) {
    for (T& x : a) Get(x);
  }
  template <class T>
  void Get(std::vector<T>& v) {
    unsigned long long n = 0;
    Get(n);
    Require(n <= bytes_.size() - pos_, "byte archive: message cut short");
    v.assign(n, T{});
    for (T& x : v) Get(x);
  }
  void Get(Eigen::VectorXd& v) {
    long long n = 0;
    Get(n);
    Require(n >= 0 && static_cast<size_t>(n) <= (bytes_.size() - pos_) / sizeof(double), "byte archive: message cut short");
    v.resize(n);
    Take(v.data(), sizeof(double) * static_cast<size_t>(n));
  }
  const std::string& bytes_;
  size_t pos_ = 0;
};

/// The bytes of x (its Archive function, or the value itself for a number).
template <class T>
std::string ToBytes(const T& x) {
  ByteWriter w;
  w(x);
  return w.str();
}

/// x from ToBytes(x); throws Error naming `what` if the bytes do not hold exactly one T.
template <class T>
T FromBytes(const std::string& bytes, const std::string& what) {
  T x{};
  ByteReader r(bytes);
  r(x);
  r.Finish(what);
  return x;
}

}  // namespace gaitlab
