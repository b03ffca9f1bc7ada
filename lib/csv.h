// Fast CSV rows: numbers formatted once, straight into a buffer, as iostream's default format
// prints them (6 significant digits, printf's %g), so a file reads the same as one written
// through `stream << x`, at a fraction of the cost (FormatG6's integer rounding, std::to_chars
// where it cannot decide; no locale, no virtual calls).
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace gaitlab {

/// x as printf's %g (6 significant digits) prints it, into [out, end) (32 bytes suffice); returns
/// the end of the text. For 1e-5 <= |x| < 1e15 the six digits come from the integer nearest to
/// y = |x| 10^(5 - X) (X the decimal exponent), which one double product gives to within 1e-9:
/// it is the correctly rounded significand unless y lies within 1e-4 of a rounding tie. Those,
/// and every other x, take the exact conversion (std::to_chars with precision 6, ~1.6x the time).
inline char* FormatG6(char* out, char* end, double x) {
  // 10^i for i = -10 .. 16 (those below 1 inexact: only a misjudged exponent, caught below, or
  // an error of 1e-10 in y can follow).
  static constexpr double kPow10[] = {1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2,
                                      1e-1,  1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,   1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16};
  constexpr int kZero = 10;  // kPow10[kZero + i] = 10^i
  const double ax = x < 0 ? -x : x;
  if (!(ax >= 1e-5 && ax < 1e15)) return std::to_chars(out, end, x, std::chars_format::general, 6).ptr;
  // X = floor(log10 |x|): from the binary exponent, corrected by one comparison.
  std::uint64_t bits;
  std::memcpy(&bits, &ax, sizeof bits);
  const int e2 = int(bits >> 52) - 1023;  // ax = 1.m 2^e2 (ax is normal here)
  int X = (e2 * 78913) >> 18;             // floor(e2 log10 2), exact for |e2| < 2^11
  if (ax >= kPow10[kZero + X + 1]) ++X;
  const double y = ax * kPow10[kZero + 5 - X];  // in [1e5, 1e6) but for a misjudged X
  const long long whole = static_cast<long long>(y);
  const double frac = y - double(whole);
  if (frac > 0.4999 && frac < 0.5001) return std::to_chars(out, end, x, std::chars_format::general, 6).ptr;
  long long r = whole + (frac > 0.5 ? 1 : 0);
  if (r < 100000 || r > 1000000) return std::to_chars(out, end, x, std::chars_format::general, 6).ptr;
  if (r == 1000000) {  // 9.999995... rounds up to the next decade
    r = 100000;
    ++X;
  }
  char digit[6];
  for (int i = 5; i >= 0; --i, r /= 10) digit[i] = char('0' + r % 10);
  int n = 6;
  while (n > 1 && digit[n - 1] == '0') --n;  // %g drops trailing zeros
  char* o = out;
  if (x < 0) *o++ = '-';
  if (X < -4 || X >= 6) {
    *o++ = digit[0];
    if (n > 1) {
      *o++ = '.';
      for (int i = 1; i < n; ++i) *o++ = digit[i];
    }
    *o++ = 'e';
    *o++ = X < 0 ? '-' : '+';
    const int e = X < 0 ? -X : X;
    *o++ = char('0' + e / 10);
    *o++ = char('0' + e % 10);
  } else if (X >= 0) {
    for (int i = 0; i <= X; ++i) *o++ = i < n ? digit[i] : '0';
    if (n > X + 1) {
      *o++ = '.';
      for (int i = X + 1; i < n; ++i) *o++ = digit[i];
    }
  } else {
    *o++ = '0';
    *o++ = '.';
    for (int i = 0; i < -X - 1; ++i) *o++ = '0';
    for (int i = 0; i < n; ++i) *o++ = digit[i];
  }
  return o;
}

class CsvRows {
 public:
  /// Rows go to `out` whenever the buffer holds more than `flush_bytes`, and on Flush().
  explicit CsvRows(std::ostream& out, std::size_t flush_bytes = std::size_t{1} << 20)
      : out_(out), flush_bytes_(flush_bytes), buf_(flush_bytes_ + 4096) {}
  ~CsvRows() { Flush(); }
  CsvRows(const CsvRows&) = delete;
  CsvRows& operator=(const CsvRows&) = delete;

  /// One field (a comma first, unless it opens the row).
  void Add(double x) {
    char* p = Field(33);
    len_ = std::size_t(FormatG6(p, p + 32, x) - buf_.data());
  }
  void Add(int x) {
    char* p = Field(12);
    len_ = std::size_t(std::to_chars(p, p + 11, x).ptr - buf_.data());
  }
  void Add(std::string_view text) {
    char* p = Field(text.size());
    std::memcpy(p, text.data(), text.size());
    len_ += text.size();
  }
  void EndRow() {
    Room(1)[0] = '\n';
    ++len_;
    row_open_ = false;
    if (len_ > flush_bytes_) Flush();
  }
  void Flush() {
    out_.write(buf_.data(), std::streamsize(len_));
    len_ = 0;
  }

 private:
  // Where the next n bytes go, the buffer grown if they do not fit.
  char* Room(std::size_t n) {
    if (len_ + n > buf_.size()) buf_.resize(2 * (len_ + n));
    return buf_.data() + len_;
  }
  // Room for a separator and n bytes, the separator written: where the field's text goes.
  char* Field(std::size_t n) {
    char* p = Room(n + 1);
    if (row_open_) {
      *p++ = ',';
      ++len_;
    }
    row_open_ = true;
    return p;
  }
  std::ostream& out_;
  std::size_t flush_bytes_;
  std::vector<char> buf_;  // bytes [0, len_) are the pending text
  std::size_t len_ = 0;
  bool row_open_ = false;
};

/// The comma-separated cells of one line (no quoting: the project's CSVs have none).
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  return cells;
}

}  // namespace gaitlab
