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
