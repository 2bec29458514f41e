// validation/csv_table.cc: the run folder's CSV files read back. RFC 4180
// quoting, columns by name, unknown (empty) fields as NaN, and a missing file
// as absent (never an error the report cannot name).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "validation/run_reader.h"

namespace safecell::validation {
namespace {

namespace fs = std::filesystem;

TEST(CsvTable, QuotedFieldsKeepTheirCommasAndQuotes) {
  EXPECT_EQ(SplitCsvLine("a,b,,c"), (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_EQ(SplitCsvLine("1.5,\"wo1 <-> chest: depth 2.0 mm, critical\",x"),
            (std::vector<std::string>{"1.5", "wo1 <-> chest: depth 2.0 mm, critical", "x"}));
  EXPECT_EQ(SplitCsvLine("\"she said \"\"stop\"\"\""), (std::vector<std::string>{"she said \"stop\""}));
  EXPECT_EQ(SplitCsvLine(""), (std::vector<std::string>{""}));
  EXPECT_EQ(SplitCsvLine(","), (std::vector<std::string>{"", ""}));
}

TEST(CsvTable, ColumnsByNameWithUnknownAsNaN) {
  const fs::path p = fs::temp_directory_path() / ("safecell_csv_" + std::to_string(getpid()) + ".csv");
  {
    std::ofstream out(p);
    out << "t,state,clr_human\n0.000,nominal,1.25\n0.010,scaling,\n\n0.020,scaling,inf\n0.030\r\n";
  }
  const CsvTable t = ReadCsv(p);
  fs::remove(p);
  ASSERT_TRUE(t.present);
  EXPECT_EQ(t.header, (std::vector<std::string>{"t", "state", "clr_human"}));
  ASSERT_EQ(t.rows.size(), 4u);  // the blank line skipped
  EXPECT_EQ(t.Find("state"), 1);
  EXPECT_EQ(t.Find("no_such"), -1);
  EXPECT_FALSE(t.Has("no_such"));
  const std::vector<double> clr = t.Numbers("clr_human");
  ASSERT_EQ(clr.size(), 4u);
  EXPECT_EQ(clr[0], 1.25);
  EXPECT_TRUE(std::isnan(clr[1]));  // empty: unknown, never 0
  EXPECT_TRUE(std::isnan(clr[2]));  // inf is not a number a figure can draw
  EXPECT_TRUE(std::isnan(clr[3]));  // a short row's missing field is unknown
  EXPECT_EQ(t.Numbers("t")[3], 0.03);  // the trailing \r dropped
  EXPECT_EQ(t.Texts("state"), (std::vector<std::string>{"nominal", "scaling", "scaling", ""}));
  EXPECT_TRUE(t.Numbers("no_such").empty());
  EXPECT_EQ(t.Field(3, 2), "");
}

TEST(CsvTable, AMissingFileIsAbsentNotAnError) {
  const CsvTable t = ReadCsv("/nonexistent/safecell/timeseries.csv");
  EXPECT_FALSE(t.present);
  EXPECT_TRUE(t.header.empty());
  EXPECT_TRUE(t.rows.empty());
}

}  // namespace
}  // namespace safecell::validation
