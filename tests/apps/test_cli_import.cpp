// `wmrid import` end to end on synthetic files in the BorealTC layout (tests/data/import/).
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_util.hpp"
#include "wmrid/datasets/run_log.hpp"

namespace wmrid {
namespace {

using test::RunWmrid;

const std::string kMapping = "datasets/borealtc/mapping.yaml";

// The fixture files are stored as *.csv.fixture, so that no file of the project is named like a
// real BorealTC log (pro_NN.csv, imu_NN.csv); each test imports a copy under the real names.
std::string FixtureFolder(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path to = test::ScratchDir(name) / "borealtc_like";
  for (const auto& e : fs::recursive_directory_iterator("tests/data/import/borealtc_like")) {
    const fs::path rel = fs::relative(e.path(), "tests/data/import/borealtc_like");
    if (e.is_directory()) {
      fs::create_directories(to / rel);
    } else {
      fs::path target = to / rel;
      if (target.extension() == ".fixture") target.replace_extension();
      fs::create_directories(target.parent_path());
      fs::copy_file(e.path(), target, fs::copy_options::overwrite_existing);
    }
  }
  return to.string();
}

TEST(CliImport, ConvertsEveryRunAndReportsItsQuality) {
  const auto dir = test::ScratchDir("import_ok");
  const auto r = RunWmrid("import --mapping " + kMapping + " --in " + FixtureFolder("import_in") + " --out " + (dir / "logs").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  // JSON alone on stdout; the report as text on stderr.
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_NE(r.out.find("\"name\":\"ASPHALT_00\""), std::string::npos);
  EXPECT_NE(r.out.find("\"name\":\"FLOORING_04\""), std::string::npos);
  EXPECT_NE(r.out.find("imu_04.csv is absent: imported without its columns"), std::string::npos);
  EXPECT_NE(r.err.find("unsigned current: never negative while the left wheel turns backwards"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("quantized: step 0.06057"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("exact zeros (dropouts?): 3 samples"), std::string::npos) << r.err;
  const RunLog a = ReadRunLog((dir / "logs" / "ASPHALT_00.csv").string());
  EXPECT_FALSE(a.has_dac());
  EXPECT_NE(a.Extra("imu_yaw_rate_radps"), nullptr);
  const RunLog f = ReadRunLog((dir / "logs" / "FLOORING_04.csv").string());
  EXPECT_EQ(f.size(), 30u);
  EXPECT_EQ(f.Extra("imu_yaw_rate_radps"), nullptr);
  // Text mode prints the report on stdout.
  const auto t = RunWmrid("import --mapping " + kMapping + " --in " + FixtureFolder("import_in") + " --out " + (dir / "logs").string());
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("data quality of ASPHALT_00"), std::string::npos);
}

TEST(CliImport, BadInputExitsTwoAndWritesNothing) {
  const auto dir = test::ScratchDir("import_bad");
  const auto out = (dir / "logs").string();
  auto r = RunWmrid("import --mapping " + kMapping + " --in " + FixtureFolder("import_in") + "/NOPE --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("NOPE: no such file or folder"), std::string::npos) << r.err;
  r = RunWmrid("import --mapping datasets/concic3/nominal.yaml --in " + FixtureFolder("import_in") + " --out " + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown key"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // An output folder that holds inputs is fine while no output would replace one (the library
  // test ImportCsv.NeverOverwritesAnInput covers the refusal).
  const auto same = dir / "same";
  std::filesystem::create_directories(same / "X");
  std::filesystem::copy_file(FixtureFolder("import_in") + "/FLOORING/pro_04.csv", same / "X" / "pro_04.csv");
  r = RunWmrid("import --mapping " + kMapping + " --in " + same.string() + " --out " + (same / "X").string());
  EXPECT_EQ(r.status, 0) << r.err;  // X_04.csv is not an input
  EXPECT_TRUE(std::filesystem::exists(same / "X" / "X_04.csv"));
}

}  // namespace
}  // namespace wmrid
