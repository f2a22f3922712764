// Replays every checked-in fuzz input (tests/fuzz/corpus/<target>/) through the same
// properties the libFuzzer targets check (tests/fuzz/properties.h), in the ordinary build and
// in the ASan + UBSan build: a crash the fuzzers once found stays fixed everywhere.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "properties.h"
#include "support/test_files.h"

namespace shapetrack::fuzz {
namespace {

using shapetrack::test::Slurp;
namespace fs = std::filesystem;

fs::path Corpus(const std::string& target) {
  return fs::path(SHAPETRACK_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target;
}

TEST(FuzzCorpus, ScenarioLoaderInputs) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(Corpus("scenario_loader"))) {
    if (!e.is_regular_file()) continue;
    ++files;
    const std::string problem = CheckScenarioText(Slurp(e.path()));
    EXPECT_EQ(problem, "") << e.path().filename();
  }
  EXPECT_GE(files, 30) << "the checked-in corpus went missing";
}

TEST(FuzzCorpus, ScansCsvInputs) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(Corpus("scans_csv"))) {
    if (!e.is_regular_file()) continue;
    ++files;
    const std::string bytes = Slurp(e.path());
    const std::string problem = CheckCsvBytes(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    EXPECT_EQ(problem, "") << e.path().filename();
  }
  EXPECT_GE(files, 15);
}

#ifdef SHAPETRACK_HAVE_EVAL
TEST(FuzzCorpus, RecordedLogInputs) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(Corpus("recorded_log"))) {
    if (!e.is_regular_file()) continue;
    ++files;
    const std::string bytes = Slurp(e.path());
    const std::string problem = CheckRecordedLogBytes(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    EXPECT_EQ(problem, "") << e.path().filename();
  }
  EXPECT_GE(files, 8);
}
#endif

#ifdef SHAPETRACK_HAVE_EVAL
TEST(FuzzCorpus, RunFolderInputs) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(Corpus("run_folder"))) {
    if (!e.is_regular_file()) continue;
    ++files;
    const std::string bytes = Slurp(e.path());
    const std::string problem = CheckRunFolderBytes(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    EXPECT_EQ(problem, "") << e.path().filename();
  }
  EXPECT_GE(files, 13) << "one seed per reader";
}
#endif

#ifdef SHAPETRACK_HAVE_EVAL
TEST(FuzzCorpus, SweepInputs) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(Corpus("sweep_file"))) {
    if (!e.is_regular_file()) continue;
    ++files;
    const std::string bytes = Slurp(e.path());
    EXPECT_EQ(CheckSweepBytes(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), "") << e.path().filename();
  }
  EXPECT_GE(files, 5) << "a seed per kind of input";
}
#endif

TEST(FuzzCorpus, TrackerConfigInputs) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(Corpus("tracker_config"))) {
    if (!e.is_regular_file()) continue;
    ++files;
    EXPECT_EQ(CheckTrackerConfigText(Slurp(e.path())), "") << e.path().filename();
  }
  EXPECT_GE(files, 4);
}

#ifdef SHAPETRACK_HAVE_EVAL
// Truncated files: a tracks.csv without rows and a cut metrics.json are refused with an
// InputError that names the file, not with another exception.
TEST(FuzzCorpus, RunFolderReadersRefuseTruncatedFilesByName) {
  const std::string csv = std::string(1, '\0') + "time,tracker\n";
  EXPECT_EQ(CheckRunFolderBytes(reinterpret_cast<const uint8_t*>(csv.data()), csv.size()), "");
  const std::string json = std::string(1, '\x0a') + "{\"not\": metrics";
  EXPECT_EQ(CheckRunFolderBytes(reinterpret_cast<const uint8_t*>(json.data()), json.size()), "");
}
#endif

// Valid inputs pass the properties (they are not trivially failing).
TEST(FuzzCorpus, PropertiesAcceptValidInputs) {
  const std::string ok = "duration: 1\n";
  EXPECT_EQ(CheckScenarioText(ok), "");
  const uint8_t good_csv[] = "\x01time,speed,yaw_rate\n0.04,1,0\n";
  EXPECT_EQ(CheckCsvBytes(good_csv, sizeof good_csv - 1), "");
  EXPECT_GT(BeamsPerScan(*sim::LoadScenarioString(ok, "x.yaml").scenario), 100.0);
}

}  // namespace
}  // namespace shapetrack::fuzz
