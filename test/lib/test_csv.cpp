// CsvRows writes what `stream << x` writes with iostream's default format (the independent
// implementation), field for field, and flushes every byte.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "lib/csv.h"

namespace gaitlab {
namespace {

TEST(CsvRows, NumbersReadAsIostreamPrintsThem) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> mantissa(-10, 10);
  std::uniform_int_distribution<int> exponent(-320, 308);
  std::vector<double> values = {0.0, -0.0, 1.0, -1.0, 0.1, 1e-5, 123456.0, 1234567.0, 0.000123456789,
                                std::numeric_limits<double>::max(), std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                9.9999995, 999999.5, 0.00009999995};
  for (int i = 0; i < 20000; ++i) values.push_back(mantissa(rng) * std::pow(10.0, exponent(rng) / 10));
  // Near the ties of six-digit rounding (d.dddddd5 x 10^k and the doubles next to it), where
  // rounding the shortest digits could differ from rounding the exact value; values on the
  // %g switches between fixed and exponent notation; integers; subnormals.
  std::uniform_int_distribution<long long> six(100000, 999999);
  std::uniform_int_distribution<int> decade(-12, 12);
  for (int i = 0; i < 20000; ++i) {
    double tie = (double(six(rng)) + 0.5) * std::pow(10.0, decade(rng) - 5);
    for (int k = 0; k < 3; ++k) tie = std::nextafter(tie, 0.0);
    for (int k = 0; k < 7; ++k, tie = std::nextafter(tie, 1e300)) values.push_back(i % 2 ? tie : -tie);
  }
  for (double edge : {1e-4, 1e-5, 1e5, 1e6, 999999.4, 999999.6, 0.0001, 0.00009999994, 0.00009999996})
    for (double v : {std::nextafter(edge, 0.0), edge, std::nextafter(edge, 1e300)}) values.push_back(v);
  for (int i = 0; i < 2000; ++i) values.push_back(double(six(rng) * six(rng)));
  for (int i = 1; i < 200; ++i) values.push_back(std::numeric_limits<double>::denorm_min() * i * i * i);
  // Rows of seven numbers, an integer and a word.
  std::ostringstream expected, got;
  {
    CsvRows rows(got, 4096);  // small, so that the test crosses many flushes
    for (size_t i = 0; i < values.size(); ++i) {
      expected << values[i] << ',';
      rows.Add(values[i]);
      if (i % 7 == 6 || i + 1 == values.size()) {
        expected << -int(i) << ",name\n";
        rows.Add(-int(i));
        rows.Add("name");
        rows.EndRow();
      }
    }
  }  // the destructor flushes what is left
  EXPECT_EQ(got.str(), expected.str());
}

TEST(CsvRows, NothingIsWrittenUntilTheBufferFillsOrFlushes) {
  std::ostringstream out;
  CsvRows rows(out, 1000);
  rows.Add(1.5);
  rows.EndRow();
  EXPECT_EQ(out.str(), "");
  rows.Flush();
  EXPECT_EQ(out.str(), "1.5\n");
}

}  // namespace
}  // namespace gaitlab
