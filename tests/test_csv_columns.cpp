// The command line's CSV column tables (app/output.h): a CSV's header line and rows come from one
// table, and its gnuplot script takes the column numbers from the same table by name (issue 18).
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "output.h"

using namespace rubblequake::app;

namespace {
struct Sample {
  int index;
  double time, value;
};
const std::vector<CsvColumn<Sample>>& sample_columns() {
  static const std::vector<CsvColumn<Sample>> c = {
      {"index", [](std::ostream& o, const Sample& s) { o << s.index; }},
      {"time_s", [](std::ostream& o, const Sample& s) { o << s.time; }},
      {"value", [](std::ostream& o, const Sample& s) { o << s.value; }},
  };
  return c;
}
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}
}  // namespace

TEST(CliCsvColumns, HeaderLineIsTheNamesInOrderAndRowsFollowTheTable) {
  std::ostringstream out;
  write_csv(out, sample_columns(), std::vector<Sample>{{0, 0.5, 2.0}, {1, 1.5, -3.25}});
  std::istringstream in(out.str());
  std::string header, row0, row1, extra;
  ASSERT_TRUE(std::getline(in, header));
  ASSERT_TRUE(std::getline(in, row0));
  ASSERT_TRUE(std::getline(in, row1));
  EXPECT_FALSE(std::getline(in, extra));
  std::vector<std::string> names;
  for (const auto& c : sample_columns()) names.push_back(c.name);
  EXPECT_EQ(split(header), names);
  EXPECT_EQ(header, "index,time_s,value");
  EXPECT_EQ(csv_header(sample_columns()), header);
  EXPECT_EQ(row0, "0,0.5,2");
  EXPECT_EQ(row1, "1,1.5,-3.25");
  EXPECT_EQ(split(row0).size(), names.size());
}

TEST(CliCsvColumns, LookupGivesTheOneBasedColumnNumberOfTheHeader) {
  const auto& c = sample_columns();
  EXPECT_EQ(csv_column(c, "index"), 1);
  EXPECT_EQ(csv_column(c, "time_s"), 2);
  EXPECT_EQ(csv_column(c, "value"), 3);
  const std::vector<std::string> names = split(csv_header(c));
  for (std::size_t k = 0; k < names.size(); ++k) EXPECT_EQ(csv_column(c, names[k]), static_cast<int>(k) + 1);
}

TEST(CliCsvColumns, UnknownNameThrows) {
  EXPECT_THROW(csv_column(sample_columns(), "no_such_column"), std::invalid_argument);
  EXPECT_THROW(csv_column(sample_columns(), ""), std::invalid_argument);
  EXPECT_THROW(csv_column(sample_columns(), "Index"), std::invalid_argument);  // names are exact
  try {
    csv_column(sample_columns(), "ratio");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ratio"), std::string::npos) << e.what();
  }
}
