// Outputs are whole or absent: the temporary-and-rename writer, the campaign's pair of files, an
// unwritable output folder found before any work, and trials.csv cells that hold commas, quotes
// and line breaks; merge trusts no count from a file.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "baton/error.hpp"
#include "baton/sim/campaign.hpp"
#include "baton/sim/output_file.hpp"
#include "support/expect_error.hpp"

namespace baton::sim {
namespace {

using test::expect_error;

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("baton_test_output_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t entries(const std::filesystem::path& dir) {
  return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(dir), {}));
}

TEST(OutputFile, AppearsOnlyWhenCommitted) {
  const auto dir = scratch("commit");
  const auto file = dir / "a.txt";
  {
    OutputFile out(file);
    out.write("partial");
    EXPECT_FALSE(std::filesystem::exists(file));
  }  // not committed: nothing is left
  EXPECT_EQ(entries(dir), 0u);
  write_output_file(file, "old\n");
  {
    OutputFile out(file);
    out.write("new, but abandoned");
  }
  EXPECT_EQ(read(file), "old\n");  // the previous file is untouched
  OutputFile out(file);
  out.write("new\n");
  out.commit();
  EXPECT_EQ(read(file), "new\n");
  EXPECT_EQ(entries(dir), 1u);
  std::filesystem::remove_all(dir);
}

TEST(OutputFile, APairIsReplacedWholeOrNotAtAll) {
  const auto dir = scratch("pair");
  write_output_files({{dir / "trials.csv", "old rows\n"}, {dir / "summary.json", "old\n"}});
  // summary.json cannot be replaced (it is a folder now): trials.csv keeps the old rows.
  std::filesystem::remove(dir / "summary.json");
  std::filesystem::create_directory(dir / "summary.json");
  expect_error(
      [&] {
        write_output_files({{dir / "trials.csv", "new rows\n"}, {dir / "summary.json", "new\n"}});
      },
      {"summary.json", "cannot replace"});
  EXPECT_EQ(read(dir / "trials.csv"), "old rows\n");
  EXPECT_EQ(entries(dir), 2u);  // no temporary file left
  std::filesystem::remove_all(dir);
}

TEST(OutputFile, AnUnusableOutputFolderIsReportedBeforeAnyWork) {
  const auto dir = scratch("folder");
  write_output_file(dir / "file", "x");
  expect_error([&] { check_output_folder(dir / "file" / "out"); },
               {"cannot create the output folder", "file/out"});
  check_output_folder(dir / "new" / "out");
  EXPECT_TRUE(std::filesystem::is_directory(dir / "new" / "out"));
  EXPECT_EQ(entries(dir / "new" / "out"), 0u);
  std::filesystem::remove_all(dir);
}

TrialRow row(std::size_t index, std::string label) {
  TrialRow r;
  r.index = index;
  r.label = std::move(label);
  r.success = true;
  r.handover_time_s = 3.0;
  return r;
}

TEST(OutputFile, CsvCellsHoldCommasQuotesAndLineBreaks) {
  const std::vector<TrialRow> rows = {row(0, "a, \"b\"\nc"), row(1, "\r\n"), row(2, "plain")};
  const std::string csv = rows_csv(rows);
  EXPECT_EQ(rows_from_csv(csv, "trials.csv"), rows);
  // Lines are counted through quoted line breaks: the bad row is named by its first line.
  std::string bad = csv;
  bad.replace(bad.find(",plain,"), 7, ",plain,x,");
  expect_error([&] { rows_from_csv(bad, "trials.csv"); }, {"trials.csv:6:", "columns"});
}

void write_shard(const std::filesystem::path& dir, const std::string& offers,
                 const std::string& trials) {
  CampaignInfo info;
  info.protocol = "t";
  info.offers = 2;
  write_campaign(dir, info, {row(0, "x")}, Shard{1, 2});
  std::string json = read(dir / "summary.json");
  json.replace(json.find("\"offers\": 2"), 11, "\"offers\": " + offers);
  json.replace(json.find("\"trials\": 1"), 11, "\"trials\": " + trials);
  write_output_file(dir / "summary.json", json);
}

TEST(OutputFile, MergeTrustsNoCountFromAFile) {
  const auto dir = scratch("merge");
  write_shard(dir, "2", "1");
  EXPECT_EQ(read_campaigns({dir}).second.size(), 1u);
  write_shard(dir, "18446744073709551615", "1");
  expect_error([&] { read_campaigns({dir}); }, {"summary.json", "'offers'", "at most"});
  write_shard(dir, "2", "1000000");
  expect_error([&] { read_campaigns({dir}); }, {"'trials' is 1000000", "has 1 rows"});
  // A count must be a JSON integer ≥ 0: a float (converting 1e300 to an integer is undefined
  // behaviour), a negative number or a fraction is named, not converted.
  write_shard(dir, "1e300", "1");
  expect_error([&] { read_campaigns({dir}); }, {"'offers' must be an integer ≥ 0, got 1e+300"});
  write_shard(dir, "2", "-1");
  expect_error([&] { read_campaigns({dir}); }, {"'trials' must be an integer ≥ 0, got -1"});
  write_shard(dir, "2.5", "1");
  expect_error([&] { read_campaigns({dir}); }, {"'offers' must be an integer ≥ 0, got 2.5"});
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace baton::sim
