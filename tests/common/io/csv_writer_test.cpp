#include "common/io/csv_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "common/core/error.hpp"
#include "tests/common/io/temp_folder.hpp"

namespace valvesim::io {
namespace {

using CsvWriterTest = testing::TempFolderTest;

TEST_F(CsvWriterTest, HeaderRowsAndPartialUntilClose) {
  const auto path = dir() / "probe.csv";
  CsvWriter csv(path, {"t [s]", "p [Pa]", "u [m/s]"});
  EXPECT_EQ(csv.partial_path(), dir() / "probe.csv.partial");
  csv.row({0.0, 101325.0, -2.5});
  csv.row({0.1, 1e-300, 3.0});
  // Flushed after each row: the .partial file already holds both rows.
  EXPECT_TRUE(std::filesystem::exists(csv.partial_path()));
  EXPECT_FALSE(std::filesystem::exists(path));
  const std::string expected =
      "t [s],p [Pa],u [m/s]\n"
      "0,101325,-2.5\n"
      "0.10000000000000001,1e-300,3\n";
  EXPECT_EQ(slurp(csv.partial_path()), expected);
  csv.close();
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(csv.partial_path()));
  EXPECT_EQ(slurp(path), expected);
  EXPECT_EQ(csv.rows_written(), 2u);
  csv.close();  // idempotent
  EXPECT_EQ(slurp(path), expected);
}

TEST_F(CsvWriterTest, SeventeenDigitsRoundTripExactly) {
  const auto path = dir() / "values.csv";
  const std::vector<double> values = {1.0 / 3.0, std::numbers::pi * 1e7, -std::nextafter(1.0, 2.0),
                                      std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::max()};
  {
    CsvWriter csv(path, {"v"});
    for (double v : values) csv.row({v});
    csv.close();
  }
  std::istringstream in(slurp(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "v");
  for (double v : values) {
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(std::strtod(line.c_str(), nullptr), v) << line;
  }
}

TEST_F(CsvWriterTest, NonFiniteValuesAndQuotedNames) {
  const auto path = dir() / "nf.csv";
  CsvWriter csv(path, {"a, b", "say \"hi\""});
  csv.row({std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity()});
  csv.close();
  EXPECT_EQ(slurp(path), "\"a, b\",\"say \"\"hi\"\"\"\nnan,-inf\n");
}

TEST_F(CsvWriterTest, WrongRowSizeThrowsAndKeepsRowsWritten) {
  const auto path = dir() / "t.csv";
  CsvWriter csv(path, {"t [s]", "x [m]"});
  csv.row({1.0, 2.0});
  EXPECT_THROW(csv.row({1.0}), std::invalid_argument);
  EXPECT_THROW(csv.row({1.0, 2.0, 3.0}), std::invalid_argument);
  EXPECT_EQ(csv.rows_written(), 1u);
  csv.close();
  EXPECT_EQ(slurp(path), "t [s],x [m]\n1,2\n");
}

TEST_F(CsvWriterTest, InterruptedRunLeavesOnlyPartial) {
  const auto path = dir() / "history.csv";
  {
    CsvWriter csv(path, {"t [s]"});
    csv.row({0.5});
    // destroyed without close(), as when an exception unwinds the time loop
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(slurp(dir() / "history.csv.partial"), "t [s]\n0.5\n");
}

TEST_F(CsvWriterTest, UnwritableLocationIsAnErrorNamingThePath) {
  const auto path = blocker() / "out" / "table.csv";
  try {
    CsvWriter csv(path, {"t [s]"});
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_FALSE(e.fix().empty());
  }
}

}  // namespace
}  // namespace valvesim::io
