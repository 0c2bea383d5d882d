// The `laserbt` command line as a user runs it: exit codes, diagnostics, JSON output, and the
// checked-in editor schema being what the registry prints.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "apps/csv_file.h"
#include "drivers/recording.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/reference_scene.h"
#include "drivers/sim/textures.h"
#include "perception/aruco_calibration.h"
#include "perception/exposure_check.h"

namespace {

using laserbt::apps::csvFields;

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr, in order
};

RunResult laserbt(const std::string& args) {
  const std::string cmd = std::string(LASERBT_BINARY) + " " + args + " 2>&1";
  RunResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string lastLine(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "laserbt_cli_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

// A fresh folder for one test under the shared temp dir.
std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "laserbt_cli_test" / name;
  std::filesystem::remove_all(dir);
  return dir;
}

const std::string kSource = LASERBT_SOURCE_DIR;

TEST(CliValidate, ShippedTreesAreValid) {
  const RunResult r = laserbt("validate " + kSource + "/trees/bench/tick_bench.xml " + kSource +
                              "/trees/examples/routine_dry_run.xml");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("tick_bench.xml: ok"), std::string::npos) << r.out;
}

TEST(CliValidate, ReportsEveryErrorWithFileAndLine) {
  const std::string file = writeTemp("three_errors.xml", R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <Sleep msec="soon"/>
      <Sequnce/>
      <Inverter>
        <AlwaysSuccess/>
        <AlwaysFailure/>
      </Inverter>
    </Sequence>
  </BehaviorTree>
</root>
)");
  const RunResult r = laserbt("validate " + file);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find(file + ":4: error: port 'msec' of 'Sleep'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(file + ":5: error: unknown node 'Sequnce'; did you mean 'Sequence'?"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(file + ":6: error: Decorator 'Inverter' takes exactly 1 child, it has 2"),
            std::string::npos)
      << r.out;
}

TEST(CliValidate, MissingFileIsAnErrorNotACrash) {
  const RunResult r = laserbt("validate /nonexistent/tree.xml");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("/nonexistent/tree.xml: error: cannot open"), std::string::npos) << r.out;
}

TEST(CliExec, JsonLastLineHasStatusTicksAndBlackboard) {
  const RunResult r =
      laserbt("exec " + kSource + "/trees/examples/routine_dry_run.xml --set hold_ms=1500 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["status"], "SUCCESS");
  // Two grasp attempts of 500 ms, then a 1500 ms hold, at 10 ms per tick.
  EXPECT_EQ(j["ticks"], 251);
  EXPECT_EQ(j["blackboard"]["attempts"], 2);
  EXPECT_EQ(j["blackboard"]["held"], true);
  EXPECT_NE(r.out.find("HoldForCutting/Sequence/RetryUntilSuccessful/TryGrasp  IDLE -> RUNNING"),
            std::string::npos)
      << r.out;
}

TEST(CliExec, FailureExitsOneAndNamesTheNode) {
  const std::string file = writeTemp("fails.xml", R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <ScriptCondition code="x > 2"/>
    </Sequence>
  </BehaviorTree>
</root>
)");
  RunResult r = laserbt("exec " + file + " --set x=1 --json");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(nlohmann::json::parse(lastLine(r.out))["status"], "FAILURE");
  r = laserbt("exec " + file + " --json");  // x missing: the script cannot run
  EXPECT_EQ(r.exit_code, 1) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_NE(j["error"].get<std::string>().find("Main/Sequence/ScriptCondition"), std::string::npos)
      << r.out;
  EXPECT_NE(j["error"].get<std::string>().find("variable 'x' does not exist"), std::string::npos)
      << r.out;
}

TEST(CliExec, MaxTicksAndInvalidFilesExitTwo) {
  const std::string file = writeTemp("forever.xml", R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main"><Sleep msec="100000"/></BehaviorTree>
</root>
)");
  RunResult r = laserbt("exec " + file + " --max-ticks 5 --json");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["status"], "RUNNING");
  EXPECT_EQ(j["ticks"], 5);
  const std::string bad = writeTemp(
      "bad.xml", "<root BTCPP_format=\"4\"><BehaviorTree ID=\"M\"><Nope/></BehaviorTree></root>");
  r = laserbt("exec " + bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(bad + ":1: error: unknown node 'Nope'"), std::string::npos) << r.out;
  r = laserbt("exec " + file + " --set novalue");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--set needs KEY=VALUE"), std::string::npos) << r.out;
}

TEST(CliExec, SetRefusesAValueOfTheWrongType) {
  const std::string file = writeTemp("typed.xml", R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main"><Sleep msec="{wait}"/></BehaviorTree>
</root>
)");
  const RunResult r = laserbt("exec " + file + " --set wait=long");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("'long' is not a valid int"), std::string::npos) << r.out;
}

TEST(CliNodes, CheckedInEditorSchemaIsCurrent) {
  const RunResult model = laserbt("nodes --model");
  ASSERT_EQ(model.exit_code, 0);
  EXPECT_EQ(model.out, readFile(kSource + "/editor_schema/tree_nodes_model.xml"))
      << "editor_schema/tree_nodes_model.xml is stale: regenerate it with `laserbt nodes --model`";
  const RunResult xsd = laserbt("nodes --xsd");
  ASSERT_EQ(xsd.exit_code, 0);
  EXPECT_EQ(xsd.out, readFile(kSource + "/editor_schema/laserbt_trees.xsd"))
      << "editor_schema/laserbt_trees.xsd is stale: regenerate it with `laserbt nodes --xsd`";
}

TEST(CliNodes, ShippedTreesValidateAgainstTheXsd) {
  if (std::system("command -v xmllint >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "xmllint not installed";
  for (const char* tree : {"/trees/bench/tick_bench.xml", "/trees/examples/routine_dry_run.xml"}) {
    const std::string cmd = "xmllint --noout --schema " + kSource +
                            "/editor_schema/laserbt_trees.xsd " + kSource + tree +
                            " >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << tree;
  }
  // And the XSD rejects what the validator rejects structurally: a decorator with two children.
  const std::string bad = writeTemp("two_children.xml", R"(<root BTCPP_format="4">
  <BehaviorTree ID="M"><Inverter><AlwaysSuccess/><AlwaysSuccess/></Inverter></BehaviorTree>
</root>
)");
  const std::string cmd = "xmllint --noout --schema " + kSource +
                          "/editor_schema/laserbt_trees.xsd " + bad + " >/dev/null 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
}

TEST(CliBench, TickPrintsTheFiguresAsJson) {
  const RunResult r = laserbt("bench tick --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["nodes"], 100);
  EXPECT_GT(j["ns_per_node_tick"].get<double>(), 0.0);
  EXPECT_GT(j["load_ms"].get<double>(), 0.0);
  const RunResult unknown = laserbt("bench nothing");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.out.find("unknown benchmark 'nothing'"), std::string::npos);
}

// The daemon end to end on rendered frames: the spot rests on z_plus until the jog starts, then
// leaves it, every cycle. Counts only (the timings are the benchmark's figures, not a test).
TEST(CliBench, LatencyJogsAndStopsEveryCycle) {
  const RunResult r = laserbt("bench latency --cycles 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["cycles"], 2);
  EXPECT_EQ(j["jog_cycles"], 2) << r.out;
  EXPECT_EQ(j["missed"], 0) << r.out;
}

// Every stage, for the classical and the daemon's default detector, on the same frames.
// Structure and accuracy counts only (the timings are the benchmark's figures, not a test).
TEST(CliBench, PerceptionTimesTheClassicalAndTheDefaultDetector) {
  const RunResult r = laserbt("bench perception --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["frames"], 120);
  for (const char* stage : {"detection", "point_and_smoothing", "spot_path", "cloud_filters",
                            "occupancy_update", "total"}) {
    EXPECT_GT(j[stage]["cpu_mean_ms"].get<double>(), 0.0) << stage;
  }
  const auto& d = j["default_detector"];
  EXPECT_EQ(d["name"], "combined");
  for (const char* stage : {"detection", "point_and_smoothing", "spot_path", "total"}) {
    EXPECT_GT(d[stage]["cpu_mean_ms"].get<double>(), 0.0) << stage;
  }
  // The whole path holds the detection and the cloud stages.
  EXPECT_GT(d["total"]["cpu_mean_ms"].get<double>(), d["detection"]["cpu_mean_ms"].get<double>());
  EXPECT_GT(d["frames_placed"].get<int>(), 60);
  // Held-out figures rank the detectors so (perception/DETECTOR.md); 120 frames keep the order.
  EXPECT_GT(d["recall"].get<double>(), j["classical"]["recall"].get<double>());
  EXPECT_GT(j["classical"]["recall"].get<double>(), j["hsv_baseline"]["recall"].get<double>());
  EXPECT_LT(d["false_positive_rate"].get<double>(), j["hsv_baseline"]["false_positive_rate"]);
}

// Named detectors timed side by side on the same rendered frames: the figures of each, in the
// given order. Structure and ranges only (the timings are the benchmark's figures, not a test).
TEST(CliBench, DetectorsTimesNamedDetectorsInTheGivenOrder) {
  const RunResult r = laserbt(
      "bench detectors --detector classical --detector hsv_baseline --frames 6 --rounds 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("thread CPU time"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["frames"], 6);
  EXPECT_EQ(j["rounds"], 2);
  EXPECT_EQ(j["source"], "rendered hard frames, seed 777");
  ASSERT_EQ(j["detectors"].size(), 2u);
  EXPECT_EQ(j["detectors"][0]["name"], "classical");
  EXPECT_EQ(j["detectors"][1]["name"], "hsv_baseline");
  for (const auto& d : j["detectors"]) {
    const double median = d["cpu_ms_per_frame"].get<double>();
    const double min = d["cpu_ms_per_frame_min"].get<double>();
    const double p95 = d["cpu_p95_ms"].get<double>();
    for (const double ms : {median, min, p95}) {
      EXPECT_TRUE(std::isfinite(ms)) << d;
      EXPECT_GT(ms, 0.0) << d;
    }
    EXPECT_LE(min, median) << d;
    for (const char* rate : {"recall", "false_positive_rate"}) {
      EXPECT_GE(d[rate].get<double>(), 0.0) << d;
      EXPECT_LE(d[rate].get<double>(), 1.0) << d;
    }
    EXPECT_EQ(d["frames_with_spot"].get<int>() + d["frames_without_spot"].get<int>(), 6) << d;
  }
}

// The daemon's default detector (the network) goes through the same loop.
TEST(CliBench, DetectorsTimesTheCombinedDetector) {
  const RunResult r = laserbt("bench detectors --detector combined --frames 3 --rounds 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  ASSERT_EQ(j["detectors"].size(), 1u);
  EXPECT_EQ(j["detectors"][0]["name"], "combined");
  EXPECT_GT(j["detectors"][0]["cpu_ms_per_frame"].get<double>(), 0.0);
  EXPECT_EQ(j["detectors"][0]["cpu_ms_per_frame_min"], j["detectors"][0]["cpu_ms_per_frame"]);
}

// --dataset folders are preloaded and pooled: every image is a frame; the source names them.
TEST(CliBench, DetectorsTimesTheImagesOfDatasets) {
  const std::string a = tempDir("bench_detectors_a").string();
  const std::string b = tempDir("bench_detectors_b").string();
  RunResult r = laserbt("render --out " + a + " --set hard --frames 4 --seed 3 --no-depth");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = laserbt("render --out " + b + " --set hard --frames 2 --seed 5 --no-depth");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = laserbt("bench detectors --dataset " + a + " --dataset " + b +
              " --detector classical --rounds 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["frames"], 6);
  EXPECT_EQ(j["source"], a + ", " + b);
  ASSERT_EQ(j["detectors"].size(), 1u);
  EXPECT_EQ(j["detectors"][0]["frames_with_spot"].get<int>() +
                j["detectors"][0]["frames_without_spot"].get<int>(),
            6);
  // --frames keeps the first frames of the pooled folders.
  r = laserbt("bench detectors --dataset " + a + " --dataset " + b +
              " --detector classical --frames 5 --rounds 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(lastLine(r.out))["frames"], 5);
}

// Setup mistakes stop the bench before any timing, with exit 2 and what is wrong named: an
// unknown detector, no rounds or frames, a labels.csv that names a missing image or is bad.
TEST(CliBench, DetectorsRefusesBadOptionsAndDatasets) {
  RunResult r = laserbt("bench detectors --detector classical --detector nothing --frames 2");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("laserbt bench detectors: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'nothing'"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("bench detectors: 2 frames"), std::string::npos) << r.out;
  r = laserbt("bench detectors --detector classical --rounds 0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--rounds must be at least 1, got 0"), std::string::npos) << r.out;
  r = laserbt("bench detectors --detector classical --frames 0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--frames must be at least 1, got 0"), std::string::npos) << r.out;
  const auto dir = tempDir("bench_detectors_missing");
  r = laserbt("render --out " + dir.string() + " --set hard --frames 2 --seed 7 --no-depth");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ofstream(dir / "labels.csv", std::ios::app) << "absent.png,10,20,1\n";
  r = laserbt("bench detectors --detector classical --dataset " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cannot read image " + (dir / "absent.png").string()), std::string::npos)
      << r.out;
  std::ofstream(dir / "labels.csv") << "image,x,y,visible\n000001.png,1,2,3\n";
  r = laserbt("bench detectors --detector classical --dataset " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("labels.csv:2: error: visible must be 0 or 1, got '3'"), std::string::npos)
      << r.out;
}

TEST(CsvFile, QuotesOnlyFieldsThatNeedIt) {
  EXPECT_EQ(laserbt::apps::csvQuoted("combined"), "combined");
  EXPECT_EQ(laserbt::apps::csvQuoted("combined,verifier=none"), "\"combined,verifier=none\"");
  EXPECT_EQ(laserbt::apps::csvQuoted("a \"b\""), "\"a \"\"b\"\"\"");
  EXPECT_EQ(laserbt::apps::csvQuoted("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(laserbt::apps::csvQuoted(""), "");
}

// A detector name with options holds a comma: the per-frame file quotes it, so the row keeps
// its 14 fields for a CSV reader.
TEST(CliEvalDetector, PerFrameFileQuotesADetectorNameWithOptions) {
  const auto dir = tempDir("eval_quoted");
  ASSERT_EQ(laserbt("render --out " + dir.string() + " --set hard --frames 2 --seed 37 --no-depth")
                .exit_code,
            0);
  const std::string csv = (dir / "per_frame.csv").string();
  const RunResult r = laserbt("eval-detector --dataset " + dir.string() +
                              " --detector learned,verifier=none --per-frame " + csv + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(lastLine(r.out))["detector"], "learned,verifier=none");
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_EQ(line.rfind(dir.string() + ",000", 0), 0u) << line;
    EXPECT_NE(line.find(",\"learned,verifier=none\","), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 2);
}

// Without --detector, eval-detector judges what the daemon runs when its config names no
// detector (DESIGN.md, "The command line").
TEST(CliEvalDetector, WithoutADetectorJudgesTheDaemonsDefault) {
  const auto dir = tempDir("eval_default");
  ASSERT_EQ(laserbt("render --out " + dir.string() + " --set hard --frames 2 --seed 37 --no-depth")
                .exit_code,
            0);
  const RunResult r = laserbt("eval-detector --dataset " + dir.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(lastLine(r.out))["detector"], "combined");
  EXPECT_NE(r.out.find("eval-detector combined on"), std::string::npos) << r.out;
}

// eval-detector on a small rendered folder: several detectors side by side on the same frames,
// and a per-frame file whose outcomes add up to the summary.
TEST(CliEvalDetector, ComparesDetectorsAndWritesPerFrameOutcomes) {
  const auto dir = tempDir("eval_set");
  const RunResult render =
      laserbt("render --out " + dir.string() + " --set hard --frames 10 --seed 31 --no-depth");
  ASSERT_EQ(render.exit_code, 0) << render.out;
  const std::string csv = (dir / "per_frame.csv").string();
  const RunResult r =
      laserbt("eval-detector --dataset " + dir.string() +
              " --detector classical --detector hsv_baseline --per-frame " + csv + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("recall"), std::string::npos);
  const auto j = nlohmann::json::parse(lastLine(r.out));
  ASSERT_EQ(j["detectors"].size(), 2u);
  EXPECT_EQ(j["detectors"][0]["detector"], "classical");
  EXPECT_EQ(j["detectors"][1]["detector"], "hsv_baseline");
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "dataset,image,detector,visible,label_x,label_y,candidates,reported,x,y,confidence,"
            "error_px,outcome,all_candidates");
  std::map<std::string, std::map<std::string, int>> outcomes;  // detector -> outcome -> count
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    const std::vector<std::string> cells = csvFields(line);
    ASSERT_EQ(cells.size(), 14u) << line;
    EXPECT_EQ(cells[0], dir.string()) << line;
    outcomes[cells[2]][cells[12]]++;
    // As many "x y confidence" entries as candidates, the first one the best guess.
    const int n = std::stoi(cells[6]);
    EXPECT_EQ(n == 0 ? 0 : std::count(cells[13].begin(), cells[13].end(), ';') + 1, n) << line;
    if (n > 0) {
      std::stringstream first(cells[13]);
      double x = 0.0, y = 0.0;
      first >> x >> y;
      EXPECT_NEAR(x, std::stod(cells[8]), 1e-3) << line;
      EXPECT_NEAR(y, std::stod(cells[9]), 1e-3) << line;
    }
  }
  EXPECT_EQ(rows, 20);
  for (const auto& d : j["detectors"]) {
    const auto& o = outcomes[d["detector"].get<std::string>()];
    const int with_spot = d["frames_with_spot"].get<int>();
    EXPECT_EQ(d["frames"], 10);
    const auto count = [&](const char* k) { return o.count(k) ? o.at(k) : 0; };
    EXPECT_EQ(count("hit") + count("miss") + count("wrong_place"), with_spot);
    EXPECT_EQ(count("false_positive") + count("rejected"), 10 - with_spot);
    EXPECT_EQ(count("false_positive"), d["false_positives"].get<int>());
    EXPECT_NEAR(d["recall"].get<double>(), with_spot ? count("hit") / double(with_spot) : 0.0,
                1e-9);
    // Other gates: the reference's 0.55 gives the summary, a stricter gate never reports more.
    const auto& points = d["operating_points"];
    ASSERT_GE(points.size(), 5u);
    int at_reference_gate = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (std::abs(points[i]["gate"].get<double>() - 0.55) < 1e-12) {
        ++at_reference_gate;
        EXPECT_EQ(points[i]["recall"], d["recall"]);
        EXPECT_EQ(points[i]["false_positive_rate"], d["false_positive_rate"]);
      }
      if (i == 0) continue;
      EXPECT_GT(points[i]["gate"].get<double>(), points[i - 1]["gate"].get<double>());
      EXPECT_LE(points[i]["recall"].get<double>(), points[i - 1]["recall"].get<double>());
      EXPECT_LE(points[i]["false_positive_rate"].get<double>(),
                points[i - 1]["false_positive_rate"].get<double>());
    }
    EXPECT_EQ(at_reference_gate, 1);
  }
  const RunResult unknown =
      laserbt("eval-detector --dataset " + dir.string() + " --detector nothing");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.out.find("nothing"), std::string::npos) << unknown.out;
  std::ofstream(dir / "labels.csv") << "image,x,y,visible\n000001.png,1,2,3\n";
  const RunResult bad = laserbt("eval-detector --dataset " + dir.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("labels.csv:2: error: visible must be 0 or 1, got '3'"), std::string::npos)
      << bad.out;
}

// Several --dataset folders are one pooled set: a folder with spots and one without, counted as
// the sum of the two runs alone, the per-frame rows in the order the folders were given.
TEST(CliEvalDetector, PoolsSeveralDatasets) {
  const std::string a = tempDir("pool_with_spots").string();
  const std::string b = tempDir("pool_without_spots").string();
  RunResult r = laserbt("render --out " + a + " --set hard --frames 6 --seed 41 --no-depth");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = laserbt("render --out " + b +
              " --set hard --no-spot-fraction 1.0 --frames 5 --seed 43 --no-depth");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto evaluate = [](const std::string& args) {
    // The HSV baseline reports something in most frames without a spot, so the false-positive
    // sums below are not 0 = 0 + 0.
    const RunResult run = laserbt("eval-detector " + args + " --detector hsv_baseline --json");
    EXPECT_EQ(run.exit_code, 0) << run.out;
    return nlohmann::json::parse(lastLine(run.out));
  };
  const auto ja = evaluate("--dataset " + a);
  const auto jb = evaluate("--dataset " + b);
  EXPECT_EQ(ja["dataset"], a);  // one folder: a string, as before
  EXPECT_EQ(jb["frames_with_spot"], 0);
  EXPECT_GT(jb["false_positives"].get<int>(), 0);
  const std::string csv = (std::filesystem::path(b) / "pooled.csv").string();
  const auto j = evaluate("--dataset " + a + " --dataset " + b + " --per-frame " + csv);
  EXPECT_EQ(j["dataset"], nlohmann::json::array({a, b}));
  EXPECT_EQ(j["frames"], 11);
  for (const char* key : {"frames_with_spot", "false_positives", "misses"}) {
    EXPECT_EQ(j[key].get<int>(), ja[key].get<int>() + jb[key].get<int>()) << key;
  }
  const int spots = j["frames_with_spot"].get<int>();
  ASSERT_GT(spots, 0);
  const int hits = spots - j["misses"].get<int>();
  EXPECT_NEAR(j["recall"].get<double>(), static_cast<double>(hits) / spots, 1e-9);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> folders;
  while (std::getline(in, line)) folders.push_back(csvFields(line).at(0));
  const std::vector<std::string> expected = {a, a, a, a, a, a, b, b, b, b, b};
  EXPECT_EQ(folders, expected);
}

// Every labels.csv is read before any detector runs: a later folder without one stops the run
// with the file named, and nothing is evaluated or written.
TEST(CliEvalDetector, MissingLabelsInALaterFolderStopsBeforeEvaluating) {
  const std::string a = tempDir("labels_present").string();
  const auto b = tempDir("labels_missing");
  std::filesystem::create_directories(b);
  const RunResult render =
      laserbt("render --out " + a + " --set hard --frames 2 --seed 47 --no-depth");
  ASSERT_EQ(render.exit_code, 0) << render.out;
  const std::string csv = (b / "per_frame.csv").string();
  const RunResult r =
      laserbt("eval-detector --dataset " + a + " --dataset " + b.string() + " --per-frame " + csv);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find((b / "labels.csv").string() + ": error: cannot open"), std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("eval-detector combined on"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(csv));
}

// A clip folder (render --set dwell_clips) is also judged clip by clip through the gate, depth
// and the two dwell trackers; the counts add up, and a clip that runs past the images, or a
// missing depth image, stops the run with the file named.
TEST(CliEvalDetector, JudgesDwellClipsThroughTheSpotPath) {
  const auto dir = tempDir("dwell_clips");
  RunResult r = laserbt("render --out " + dir.string() +
                        " --set dwell_clips --clips 3 --clip-frames 40 --seed 53 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto rendered = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(rendered["clips"], 3);
  EXPECT_EQ(rendered["frames"], 120);
  ASSERT_TRUE(std::filesystem::exists(dir / "clips.csv"));
  ASSERT_TRUE(std::filesystem::exists(dir / "depth" / "000120.png"));
  const std::string per_clip = (dir / "per_clip.csv").string();
  r = laserbt("eval-detector --dataset " + dir.string() + " --detector classical --per-clip " +
              per_clip + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("clips, dwell_1s: selected"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["frames"], 120);
  const auto& c = j["clips"];
  EXPECT_EQ(c["clips"], 3);
  EXPECT_EQ(c["spot_clips"], rendered["spot_clips"]);
  EXPECT_EQ(c["spot_clips"].get<int>() + c["laser_off_clips"].get<int>(), 3);
  EXPECT_EQ(c["frames"], 120);
  EXPECT_EQ(c["steady_s"], 0.5);  // the daemon's default steady-light filter
  EXPECT_EQ(c["steady_px"], 0.1);
  // The per-frame counts of the spot path: every labelled spot frame, reported or not.
  EXPECT_EQ(c["spot_frames"], j["frames_with_spot"]);
  const double tracked = c["tracked_recall"].get<double>();
  EXPECT_GE(tracked, 0.0);
  EXPECT_LE(tracked, 1.0);
  // Every reported frame is right (within 8 px of a labelled spot) or wrong.
  EXPECT_EQ(c["wrong_frames"].get<long>() + std::lround(tracked * c["spot_frames"].get<int>()),
            c["frames_reported"].get<long>());
  EXPECT_NEAR(c["wrong_frame_rate"].get<double>(), c["wrong_frames"].get<double>() / 120.0, 1e-12);
  for (const char* key : {"dwell_1s", "dwell_3s"}) {
    const auto& t = c[key];
    EXPECT_EQ(t["selected"].get<int>() + t["wrong_place"].get<int>() + t["missed"].get<int>(),
              c["spot_clips"].get<int>())
        << key;
    EXPECT_LE(t["false_selections"].get<int>(), c["laser_off_clips"].get<int>()) << key;
  }
  // 40 frames are 1.33 s: no 3 s dwell can have completed.
  EXPECT_EQ(c["dwell_3s"]["missed"], c["spot_clips"]);
  EXPECT_EQ(c["dwell_3s"]["false_selections"], 0);
  // One row per clip whose outcomes add up to the summary.
  std::ifstream rows(per_clip);
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line,
            "dataset,clip,detector,spot,arrive_s,frames,reported,no_depth,outcome_3s,"
            "after_arrival_3s,error_m_3s,outcome_1s,after_arrival_1s,error_m_1s,spot_frames,"
            "right_frames,wrong_frames,false_frames,retractions");
  std::map<std::string, int> outcomes_1s;
  int n = 0, spot_rows = 0, spot_frames = 0, wrong_frames = 0, false_frames = 0;
  int retractions = 0, laser_off_retractions = 0;
  while (std::getline(rows, line)) {
    const std::vector<std::string> cells = csvFields(line);
    ASSERT_EQ(cells.size(), 19u) << line;
    EXPECT_LE(std::stoi(cells[17]), std::stoi(cells[16])) << line;  // false frames are wrong
    false_frames += std::stoi(cells[17]);
    spot_frames += std::stoi(cells[14]);
    wrong_frames += std::stoi(cells[16]);
    (cells[3] == "1" ? retractions : laser_off_retractions) += std::stoi(cells[18]);
    EXPECT_EQ(std::stoi(cells[15]) + std::stoi(cells[16]), std::stoi(cells[6])) << line;
    ++n;
    EXPECT_EQ(cells[1], std::to_string(n)) << line;
    EXPECT_EQ(cells[2], "classical") << line;
    EXPECT_EQ(cells[8], cells[3] == "1" ? "missed" : "none") << line;
    spot_rows += cells[3] == "1" ? 1 : 0;
    outcomes_1s[cells[11]]++;
  }
  EXPECT_EQ(n, 3);
  EXPECT_EQ(spot_rows, c["spot_clips"].get<int>());
  EXPECT_EQ(spot_frames, c["spot_frames"].get<int>());
  EXPECT_EQ(wrong_frames, c["wrong_frames"].get<int>());
  EXPECT_EQ(false_frames, c["false_frames"].get<int>());
  EXPECT_EQ(retractions, c["retractions"].get<int>());
  EXPECT_EQ(laser_off_retractions, c["laser_off_retractions"].get<int>());
  EXPECT_NEAR(c["tracked_false_positive_rate"].get<double>(),
              false_frames / (120.0 - c["spot_frames"].get<double>()), 1e-12);
  EXPECT_EQ(outcomes_1s["selected"], c["dwell_1s"]["selected"].get<int>());
  EXPECT_EQ(outcomes_1s["wrong_place"], c["dwell_1s"]["wrong_place"].get<int>());
  EXPECT_EQ(outcomes_1s["missed"], c["dwell_1s"]["missed"].get<int>());
  EXPECT_EQ(outcomes_1s["false_selection"], c["dwell_1s"]["false_selections"].get<int>());

  // The steady-light filter is the daemon's unless told otherwise; 0 turns it off.
  r = laserbt("eval-detector --dataset " + dir.string() +
              " --detector classical --steady-s 0 --steady-px 0.2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto off = nlohmann::json::parse(lastLine(r.out))["clips"];
  EXPECT_EQ(off["steady_s"], 0.0);
  EXPECT_EQ(off["steady_px"], 0.2);
  EXPECT_GE(off["frames_reported"].get<int>(), c["frames_reported"].get<int>());
  // The gate is the daemon's unless told otherwise, for the summary and the clips' spot path.
  EXPECT_EQ(j["gate"], 0.55);
  r = laserbt("eval-detector --dataset " + dir.string() +
              " --detector classical --gate 0.99 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("at gate 0.99: recall"), std::string::npos) << r.out;
  const auto strict = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(strict["gate"], 0.99);
  EXPECT_LE(strict["recall"].get<double>(), j["recall"].get<double>());
  EXPECT_LE(strict["false_positive_rate"].get<double>(), j["false_positive_rate"].get<double>());
  EXPECT_LT(strict["clips"]["frames_reported"].get<int>(), c["frames_reported"].get<int>());
  for (const char* bad : {" --steady-s -1", " --steady-px 0", " --gate 0", " --gate 1.5"}) {
    r = laserbt("eval-detector --dataset " + dir.string() + bad);
    EXPECT_NE(r.exit_code, 0) << bad;
    const std::string option = std::string(bad).substr(1, std::string(bad).rfind(' ') - 1);
    EXPECT_NE(r.out.find(option), std::string::npos) << r.out;
  }

  std::filesystem::remove(dir / "depth" / "000077.png");
  r = laserbt("eval-detector --dataset " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find((dir / "depth" / "000077.png").string()), std::string::npos) << r.out;
  std::string clips = readFile(dir / "clips.csv");
  const auto last_row = clips.rfind("\n3,000081.png,40,");
  ASSERT_NE(last_row, std::string::npos) << clips;
  clips.replace(last_row, 17, "\n3,000081.png,41,");
  std::ofstream(dir / "clips.csv") << clips;
  r = laserbt("eval-detector --dataset " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find((dir / "clips.csv").string() + ": error: clip 3 (000081.png, 41 frames)"),
            std::string::npos)
      << r.out;
}

// A recording (drivers/README.md, "Recording format") of `count` frames of a rendered folder
// from image number `first` (1-based, as render names them), colour and depth copied, frame
// k stamped at `stamps_s[k]` seconds.
void writeRecording(const std::filesystem::path& rendered, int first,
                    const std::vector<double>& stamps_s, const std::filesystem::path& out) {
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out / "frames");
  std::ofstream(out / "recording.json") << R"({"format": "laserbt-recording", "version": 1})";
  for (std::size_t k = 0; k < stamps_s.size(); ++k) {
    char image[24], stem[24];
    std::snprintf(image, sizeof image, "%06d.png", first + static_cast<int>(k));
    std::snprintf(stem, sizeof stem, "%06zu", k);
    const std::string s(stem);
    std::filesystem::copy_file(rendered / image, out / "frames" / (s + ".color.png"));
    std::filesystem::copy_file(rendered / "depth" / image, out / "frames" / (s + ".depth.png"));
    nlohmann::json m;
    m["index"] = k;
    m["stamp_ns"] = 1'000'000'000LL + std::llround(stamps_s[k] * 1e9);
    m["sequence"] = k + 1;
    m["intrinsics"] = {{"width", 640}, {"height", 480}, {"fx", 615.0},
                       {"fy", 615.0},  {"cx", 320.0},   {"cy", 240.0}};
    m["color"] = {{"file", s + ".color.png"}, {"width", 640}, {"height", 480}};
    m["depth"] = {{"file", s + ".depth.png"}, {"width", 640}, {"height", 480}, {"unit", "mm"}};
    std::ofstream(out / "frames" / (s + ".json")) << m.dump();
  }
}

std::vector<double> everyThirtieth(int frames) {
  std::vector<double> t;
  for (int k = 0; k < frames; ++k) t.push_back(k / 30.0);
  return t;
}

// A recording taken with the laser off is judged without labels: every frame is one without a
// spot, and the spot path runs on it in clips of --clip-s seconds of its own frame times.
TEST(CliEvalDetector, JudgesARecordingTakenWithTheLaserOff) {
  const auto dir = tempDir("recordings");
  // Seed 53: two clips with the laser off; seed 54: two clips with a spot held on a target.
  RunResult r = laserbt("render --out " + (dir / "off").string() +
                        " --set dwell_clips --clips 2 --clip-frames 45 --seed 53 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_EQ(nlohmann::json::parse(lastLine(r.out))["spot_clips"], 0);
  r = laserbt("render --out " + (dir / "on").string() +
              " --set dwell_clips --clips 2 --clip-frames 45 --seed 54 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_EQ(nlohmann::json::parse(lastLine(r.out))["with_spot"], 90);
  const auto off = dir / "rec_off", on = dir / "rec_on";
  writeRecording(dir / "off", 1, everyThirtieth(90), off);
  // The second clip with a spot (images 46 to 90), with 1.5 s missing after frame 10 (a camera
  // that stalled).
  std::vector<double> stalled = everyThirtieth(45);
  for (std::size_t k = 11; k < stalled.size(); ++k) stalled[k] += 1.5;
  writeRecording(dir / "on", 46, stalled, on);

  // A recording has no labels: the user must say the laser was off.
  r = laserbt("eval-detector --dataset " + off.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(off.string() + " is a recording, which has no labels: give --laser-off"),
            std::string::npos)
      << r.out;
  r = laserbt("eval-detector --dataset " + (dir / "off").string() + " --laser-off");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--laser-off is for recordings"), std::string::npos) << r.out;

  r = laserbt("eval-detector --dataset " + off.string() +
              " --laser-off --clip-s 1 --detector classical --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j_off = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j_off["frames"], 90);
  EXPECT_EQ(j_off["frames_with_spot"], 0);
  EXPECT_EQ(j_off["clips"]["clips"], 3);  // 3 s of frames in clips of 1 s
  EXPECT_EQ(j_off["clips"]["laser_off_clips"], 3);
  EXPECT_EQ(j_off["clips"]["frames"], 90);
  // How brightly the recorded frames are exposed: their bright levels (the images' own,
  // perception::readExposure) summed up, and said in a line of its own.
  std::vector<int> levels;
  for (int k = 1; k <= 90; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", k);
    const cv::Mat bgr = cv::imread((dir / "off" / name).string());
    ASSERT_FALSE(bgr.empty()) << name;
    laserbt::drivers::ColorImage image;
    image.width = bgr.cols;
    image.height = bgr.rows;
    image.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
    levels.push_back(laserbt::perception::readExposure(image).bright_level);
  }
  const auto& exposure = j_off["recording_exposure"];
  EXPECT_EQ(exposure["frames"], 90) << exposure.dump();
  EXPECT_EQ(exposure["overexposed_frames"].get<long>(),
            std::count_if(levels.begin(), levels.end(), [](int l) { return l >= 250; }))
      << exposure.dump();
  EXPECT_GE(exposure["bright_level_median"].get<int>(),
            *std::min_element(levels.begin(), levels.end()));
  EXPECT_LE(exposure["bright_level_median"].get<int>(),
            *std::max_element(levels.begin(), levels.end()));
  EXPECT_LE(exposure["bright_level_p5"].get<int>(), exposure["bright_level_median"].get<int>());
  EXPECT_LE(exposure["bright_level_median"].get<int>(), exposure["bright_level_p95"].get<int>());
  EXPECT_NE(r.out.find("recordings: exposure: the brightest 2 % of a frame reach level " +
                       std::to_string(exposure["bright_level_median"].get<int>()) + " of 255"),
            std::string::npos)
      << r.out;

  // The same frames as the labelled folder they came from give the same per-frame detections.
  const std::string per_frame = (dir / "per_frame_on.csv").string();
  const std::string per_clip = (dir / "per_clip_on.csv").string();
  r = laserbt("eval-detector --dataset " + on.string() +
              " --laser-off --clip-s 1 --detector classical --json --per-frame " + per_frame +
              " --per-clip " + per_clip);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j_on = nlohmann::json::parse(lastLine(r.out));
  const std::string on_text = r.out;
  const std::string labelled_frames = (dir / "per_frame_labelled.csv").string();
  r = laserbt("eval-detector --dataset " + (dir / "on").string() +
              " --detector classical --json --per-frame " + labelled_frames);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j_labelled = nlohmann::json::parse(lastLine(r.out));
  // Of the labelled folder's images 46 to 90, those in which a spot was reported.
  std::istringstream labelled(readFile(labelled_frames));
  std::string line;
  std::getline(labelled, line);
  int reported_in_second_clip = 0;
  for (int k = 0; k < 90 && std::getline(labelled, line); ++k) {
    if (k >= 45) reported_in_second_clip += csvFields(line).at(7) == "1" ? 1 : 0;
  }
  EXPECT_GT(j_labelled["recall"].get<double>(), 0.3);
  EXPECT_EQ(j_on["false_positives"].get<int>(), reported_in_second_clip);
  EXPECT_GT(j_on["false_positive_rate"].get<double>(), 0.5);
  // The held spot is what the spot path and the dwells make of a light with nobody pointing.
  EXPECT_GT(j_on["clips"]["false_frames"].get<int>(), 0);
  // Where a fixed camera's false positives are: where the spot came to rest (the clip's last
  // image) is the first place, with half of them or more (a site looks there for the lamp or
  // LED).
  const auto& places = j_on["false_positive_places"];
  ASSERT_FALSE(places.empty()) << j_on.dump();
  EXPECT_GE(places[0]["frames"].get<int>() * 2, j_on["false_positives"].get<int>())
      << places.dump();
  std::istringstream labels(readFile(dir / "on" / "labels.csv"));
  std::getline(labels, line);
  for (int k = 0; k < 90; ++k) std::getline(labels, line);  // image 90
  const std::vector<std::string> spot = csvFields(line);
  EXPECT_LT(std::hypot(places[0]["x"].get<double>() - std::stod(spot.at(1)),
                       places[0]["y"].get<double>() - std::stod(spot.at(2))),
            16.0)
      << line << " " << places.dump();
  EXPECT_TRUE(j_off["false_positive_places"].is_array());
  // The spot path's false frames, by place, add up to its false frames when they fit in five.
  const auto& path_places = j_on["spot_path_false_places"];
  ASSERT_FALSE(path_places.empty()) << j_on.dump();
  int in_places = 0;
  for (const auto& p : path_places) in_places += p["frames"].get<int>();
  EXPECT_LE(in_places, j_on["clips"]["false_frames"].get<int>());
  if (path_places.size() < 5) {
    EXPECT_EQ(in_places, j_on["clips"]["false_frames"].get<int>());
  }
  EXPECT_NE(on_text.find("recordings: the spot path's false frames by place"), std::string::npos)
      << on_text;
  std::istringstream rows(readFile(per_frame));
  std::getline(rows, line);
  std::getline(rows, line);
  EXPECT_EQ(csvFields(line).at(1), "frames/000000.color.png");
  EXPECT_EQ(csvFields(line).at(3), "0");  // labelled "no spot"
  // Clips are cut in the frames' own times: 11 frames, 1.5 s missing, then 30 and 4 frames.
  std::istringstream clips(readFile(per_clip));
  std::getline(clips, line);
  const std::vector<std::string> header = csvFields(line);
  const auto frames_col = std::find(header.begin(), header.end(), "frames") - header.begin();
  std::vector<std::string> frames;
  while (std::getline(clips, line)) frames.push_back(csvFields(line).at(frames_col));
  EXPECT_EQ(frames, (std::vector<std::string>{"11", "30", "4"}));

  // The camera pose from a calibration file (for the split-beam rule's "up"): the same
  // detections; a file that is not one is named.
  const std::string cal =
      writeTemp("recording_calibration.xml",
                "<?xml version=\"1.0\"?>\n<calibration>\n  <camera_pose parent=\"base_link\" "
                "child=\"camera_optical\" x=\"0.4\" y=\"-0.9\" z=\"0.9\" qw=\"-0.38\" qx=\"0.925\" "
                "qy=\"0\" qz=\"0\"/>\n</calibration>\n");
  r = laserbt("eval-detector --dataset " + on.string() +
              " --laser-off --clip-s 1 --detector classical --json --calibration " + cal);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(lastLine(r.out))["false_positives"], j_on["false_positives"]);
  const std::string not_cal = writeTemp("recording_not_calibration.xml", "<calibration>\n");
  r = laserbt("eval-detector --dataset " + on.string() + " --laser-off --calibration " + not_cal);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(not_cal), std::string::npos) << r.out;
  r = laserbt("eval-detector --dataset " + (dir / "on").string() + " --calibration " + cal);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--calibration is for recordings"), std::string::npos) << r.out;

  // A broken recording names the file.
  std::filesystem::remove(on / "frames" / "000007.color.png");
  r = laserbt("eval-detector --dataset " + on.string() + " --laser-off");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("000007"), std::string::npos) << r.out;
  r = laserbt("eval-detector --dataset " + off.string() + " --laser-off --clip-s 0.5");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("--clip-s"), std::string::npos) << r.out;
}

// Another camera mode: the images have its size, and the spots lie where a D435 in that mode
// (focal length 615 px per 480 rows) would see them: the same scene at 720 rows is 1.5 times
// as large about the centre.
TEST(CliRender, ResolutionGivesTheImagesOfAnotherCameraMode) {
  const auto small = tempDir("render_480");
  const auto large = tempDir("render_720");
  RunResult r = laserbt("render --out " + small.string() + " --set easy --frames 3 --seed 4");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = laserbt("render --out " + large.string() +
              " --set easy --frames 3 --seed 4 --resolution 1280x720");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const cv::Mat image = cv::imread((large / "000001.png").string());
  EXPECT_EQ(image.cols, 1280);
  EXPECT_EQ(image.rows, 720);
  const cv::Mat depth = cv::imread((large / "depth" / "000001.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(depth.cols, 1280);
  EXPECT_EQ(depth.rows, 720);
  const std::string labels_480 = readFile(small / "labels.csv");
  const std::string labels_720 = readFile(large / "labels.csv");
  std::istringstream a(labels_480), b(labels_720);
  std::string row_a, row_b;
  std::getline(a, row_a);
  std::getline(b, row_b);
  int compared = 0;
  while (std::getline(a, row_a) && std::getline(b, row_b)) {
    const std::vector<std::string> fa = csvFields(row_a), fb = csvFields(row_b);
    ASSERT_EQ(fa.size(), 4u) << row_a;
    ASSERT_EQ(fb.size(), 4u) << row_b;
    if (fa[3] != "1" || fb[3] != "1") continue;
    // (u - 320) * 1.5 + 640 and (v - 240) * 1.5 + 360, up to the labels' two decimals
    EXPECT_NEAR((std::stod(fa[1]) - 320.0) * 1.5 + 640.0, std::stod(fb[1]), 0.02) << row_b;
    EXPECT_NEAR((std::stod(fa[2]) - 240.0) * 1.5 + 360.0, std::stod(fb[2]), 0.02) << row_b;
    ++compared;
  }
  EXPECT_GE(compared, 2);
}

TEST(CliRender, ExposureTargetTakesDarkerPicturesOfTheSameScenes) {
  const auto full = tempDir("render_exposure_full");
  const auto dark = tempDir("render_exposure_dark");
  RunResult r =
      laserbt("render --out " + full.string() + " --set hard --frames 4 --seed 6 --no-depth");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = laserbt("render --out " + dark.string() +
              " --set hard --frames 4 --seed 6 --no-depth --exposure-target 0.5");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // conditions.csv: the same surfaces and light (columns 1-3), a gain (column 4) at most
  // 0.5 / (0.85 (ambient + key)) and never above the auto exposure's.
  std::istringstream a(readFile(full / "conditions.csv")), b(readFile(dark / "conditions.csv"));
  std::string row_a, row_b;
  std::getline(a, row_a);
  std::getline(b, row_b);
  int rows = 0;
  while (std::getline(a, row_a) && std::getline(b, row_b)) {
    const std::vector<std::string> fa = csvFields(row_a), fb = csvFields(row_b);
    ASSERT_GE(fa.size(), 5u) << row_a;
    ASSERT_GE(fb.size(), 5u) << row_b;
    EXPECT_EQ(fa[1], fb[1]);
    EXPECT_EQ(fa[2], fb[2]);
    EXPECT_EQ(fa[3], fb[3]);
    const double light = std::stod(fa[2]) + std::stod(fa[3]);
    EXPECT_NEAR(std::stod(fb[4]), std::min(std::stod(fa[4]), 0.5 / (0.85 * light)), 1e-4) << row_b;
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  for (const char* bad : {"0.1", "1.5"}) {
    r = laserbt("render --out " + dark.string() + " --set hard --frames 1 --exposure-target " +
                bad);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find("--exposure-target"), std::string::npos) << r.out;
  }
}

TEST(CliRender, DwellClipsTakeClipsNotFrames) {
  const auto dir = tempDir("dwell_clips_args");
  const std::string only_clips =
      "--clips, --tremor, --changing-leds and --moving-objects are for --set dwell_clips";
  const std::string not_easy =
      "--flicker and --light-changes are for the hard, no_spot_mix and dwell_clips sets";
  // Each refused with exit code 2 and a message that names what is wrong.
  const std::pair<const char*, std::string> refused[] = {
      {"--set dwell_clips --frames 10", "--clips"},
      {"--set hard --clips 3", only_clips},
      {"--set hard --frames 2 --tremor 0.001", only_clips},
      {"--set hard --frames 2 --changing-leds 0.5", only_clips},
      {"--set hard --frames 2 --moving-objects 1", only_clips},
      {"--set easy --frames 2 --flicker 0.5", not_easy},
      {"--set easy --frames 2 --light-changes 1", not_easy},
      {"--set hard --frames 2 --flicker 1.5", "--flicker"},
      {"--set no_spot_mix --frames 2 --light-changes -1", "--light-changes"},
      {"--set dwell_clips --clips 1 --flicker 2", "--flicker"},
      {"--set dwell_clips --clips 1 --light-changes -0.1", "--light-changes"},
      {"--set dwell_clips --clips 1 --moving-objects -1", "--moving-objects"},
      {"--set dwell_clips --clips 1 --changing-leds 1.5", "--changing-leds"},
      {"--set dwell_clips --clips 1 --tremor -1", "--tremor"},
      {"--set dwell_clips --clips 1 --clip-frames 1", "frames_per_clip must be >= 2"},
      {"--set hard --frames 2 --resolution 1280x71", "--resolution must be WIDTHxHEIGHT, even"},
      {"--set dwell_clips --clips 1 --resolution 1280", "got '1280'"},
      {"--set easy --frames 1 --resolution 32x24", "from 64x48 to 4096x4096"},
  };
  for (const auto& [args, message] : refused) {
    const RunResult r = laserbt("render --out " + dir.string() + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.out.find(message), std::string::npos) << args << ": " << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "clips.csv"));
}

// A 640x480 picture of the simulated table from the simulated camera, with an ArUco marker of
// dictionary 0 (id `marker_id`, 0.15 m square) lying at `X_BaseMarker` unless `marker_id` < 0;
// written to `path`. Returns the camera's true pose in base_link.
Eigen::Isometry3d writeTablePicture(const std::filesystem::path& path, int marker_id,
                                    const Eigen::Isometry3d& X_BaseMarker) {
  using namespace laserbt::drivers::sim;
  ReferenceSceneOptions options;
  options.objects = false;
  Scene scene = makeReferenceScene(options);
  if (marker_id >= 0) addArucoMarker(scene, X_BaseMarker, 0.15, 0, marker_id);
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(5);
  RenderedFrame f = renderer.render(scene, std::nullopt, rng);
  const cv::Mat bgr(f.frame.color.height, f.frame.color.width, CV_8UC3, f.frame.color.bgr.data());
  std::filesystem::create_directories(path.parent_path());
  EXPECT_TRUE(cv::imwrite(path.string(), bgr)) << path;
  return renderer.params().X_BaseCamera;
}

// A recording (drivers/recording.h) of the simulated camera: one frame per entry of
// `marker_ids` (the marker as in writeTablePicture, or none for -1), each with its own noise.
// Returns the camera's true pose.
Eigen::Isometry3d writeTableRecording(const std::filesystem::path& dir,
                                      const std::vector<int>& marker_ids,
                                      const Eigen::Isometry3d& X_BaseMarker) {
  using namespace laserbt::drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  laserbt::drivers::Recorder recorder(dir);
  std::mt19937_64 rng(17);
  for (std::size_t i = 0; i < marker_ids.size(); ++i) {
    ReferenceSceneOptions options;
    options.objects = false;
    Scene scene = makeReferenceScene(options);
    if (marker_ids[i] >= 0) addArucoMarker(scene, X_BaseMarker, 0.15, 0, marker_ids[i]);
    RenderedFrame f = renderer.render(scene, std::nullopt, rng);
    f.frame.sequence = i;
    f.frame.stamp = laserbt::Timestamp(std::chrono::milliseconds(33 * static_cast<int>(i)));
    EXPECT_TRUE(recorder.writeFrame(f.frame).ok());
  }
  return renderer.params().X_BaseCamera;
}

// The marker lies on the table at (0.45, 0, 0.001) m, turned by 0.3 rad about the vertical.
Eigen::Isometry3d markerOnTheTable() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.45, 0.0, 0.001);
  X.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}
const std::string kMarkerPose = "--marker-pose 0.45,0,0.001,0,0,0.3 --marker-side 0.15";

// The perception issue's calibration, as a user runs it: from one image of a marker whose pose
// on the table is known, the camera pose within 5 mm and 0.5 degrees, printed and written to
// the file the daemon reads.
TEST(CliCalibrate, WritesTheCameraPoseOfAMarkerImageForTheDaemon) {
  const auto dir = tempDir("calibrate");
  const Eigen::Isometry3d truth = writeTablePicture(dir / "marker.png", 7, markerOnTheTable());
  const auto out = dir / "calibration.xml";
  const RunResult r = laserbt("calibrate --image " + (dir / "marker.png").string() + " " +
                              kMarkerPose + " --marker-id 7 --out " + out.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("X_BaseCamera: position [m]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote " + out.string()), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(lastLine(r.out));
  const Eigen::Vector3d position(j["position"][0].get<double>(), j["position"][1].get<double>(),
                                 j["position"][2].get<double>());
  const Eigen::Quaterniond q(
      j["quaternion_wxyz"][0].get<double>(), j["quaternion_wxyz"][1].get<double>(),
      j["quaternion_wxyz"][2].get<double>(), j["quaternion_wxyz"][3].get<double>());
  EXPECT_LT((position - truth.translation()).norm(), 0.005) << position.transpose();
  const double angle_deg =
      Eigen::AngleAxisd(q.toRotationMatrix().transpose() * truth.rotation()).angle() * 180.0 / M_PI;
  EXPECT_LT(angle_deg, 0.5);
  EXPECT_GE(j["edge_points"].get<int>(), 24);
  EXPECT_EQ(j["out"], out.string());
  // The daemon's reader gets the pose that was printed.
  const laserbt::perception::Calibration c = laserbt::perception::loadCalibration(out.string());
  EXPECT_LT((c.X_BaseCamera.translation() - position).norm(), 1e-9);
  EXPECT_LT(Eigen::AngleAxisd(c.X_BaseCamera.rotation().transpose() * q.toRotationMatrix()).angle(),
            1e-9);
}

// Each way a calibration cannot be made says what is wrong and writes no file.
TEST(CliCalibrate, SaysWhyNoPoseCameOfTheImage) {
  const auto dir = tempDir("calibrate_errors");
  const auto out = dir / "calibration.xml";
  const std::string marker = (dir / "marker.png").string();
  writeTablePicture(marker, 7, markerOnTheTable());
  const auto run = [&](const std::string& image, const std::string& more) {
    return laserbt("calibrate --image " + image + " " + kMarkerPose + " " + more + " --out " +
                   out.string());
  };
  RunResult r = run(marker, "--marker-id 3");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("laserbt calibrate: error: " + marker +
                       ": marker 3 of dictionary 0 is not in the image; it shows marker 7 of "
                       "dictionary 0 (check --marker-id)"),
            std::string::npos)
      << r.out;

  const std::string bare = (dir / "no_marker.png").string();
  writeTablePicture(bare, -1, markerOnTheTable());
  r = run(bare, "--marker-id 7");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find(bare + ": marker 7 of dictionary 0 is not in the image; it shows no "
                              "marker of that dictionary"),
            std::string::npos)
      << r.out;

  r = run((dir / "missing.png").string(), "--marker-id 7");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("error: cannot read image '" + (dir / "missing.png").string() + "'"),
            std::string::npos)
      << r.out;

  const std::string small = (dir / "small.png").string();
  ASSERT_TRUE(cv::imwrite(small, cv::Mat(240, 320, CV_8UC3, cv::Scalar(200, 200, 200))));
  r = run(small, "--marker-id 7");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("image is 320x240; the default intrinsics are for 640x480, pass "
                       "--intrinsics"),
            std::string::npos)
      << r.out;

  r = laserbt("calibrate --image " + marker + " --marker-pose 0.45,0,0.001,0,0 --out " +
              out.string());
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("--marker-pose: At least 6 required but received 5"), std::string::npos)
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));

  // A marker pose that turns the printed face down puts the camera under the table.
  r = laserbt("calibrate --image " + marker +
              " --marker-pose 0.45,0,0.001,3.14159265,0,0.3 --marker-side 0.15 --marker-id 7 "
              "--out " +
              (dir / "upside_down.xml").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("warning: --marker-pose turns the printed face down, so the camera "
                       "comes out "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(" m below the marker; roll and pitch are 0 for a marker lying face up"),
            std::string::npos)
      << r.out;
  r = laserbt("calibrate --image " + marker + " " + kMarkerPose + " --marker-id 7 --out " +
              out.string());
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  std::filesystem::remove(out);

  r = laserbt("calibrate --image " + marker + " " + kMarkerPose + " --marker-id 7 --out " +
              (dir / "no_such_dir" / "calibration.xml").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("error: cannot write '" + (dir / "no_such_dir").string()), std::string::npos)
      << r.out;
}

// A recording of the camera, as the daemon's <record> writes it: every frame solved with the
// intrinsics it was recorded with, the poses averaged, frames without the marker counted.
TEST(CliCalibrate, AveragesTheFramesOfARecording) {
  const auto dir = tempDir("calibrate_recording");
  const Eigen::Isometry3d truth =
      writeTableRecording(dir / "rec", {7, 7, -1, 7, 7}, markerOnTheTable());
  const auto out = dir / "calibration.xml";
  const std::string args = "calibrate --recording " + (dir / "rec").string() + " " + kMarkerPose +
                           " --marker-id 7 --out " + out.string() + " --json";
  RunResult r = laserbt(args);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("from 4 of 5 frames (1 without a solved marker); they agree within"),
            std::string::npos)
      << r.out;
  nlohmann::json j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["frames_read"], 5);
  EXPECT_EQ(j["frames_used"], 4);
  EXPECT_EQ(j["frames_without_marker"], 1);
  EXPECT_EQ(j["frames_left_out"], 0);
  EXPECT_LT(j["position_spread_m"].get<double>(), 0.002);
  EXPECT_LT(j["angle_spread_deg"].get<double>(), 0.2);
  const laserbt::perception::Calibration c = laserbt::perception::loadCalibration(out.string());
  EXPECT_LT((c.X_BaseCamera.translation() - truth.translation()).norm(), 0.005);
  EXPECT_LT(Eigen::AngleAxisd(c.X_BaseCamera.rotation().transpose() * truth.rotation()).angle() *
                180.0 / M_PI,
            0.5);

  r = laserbt(args + " --frames 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  j = nlohmann::json::parse(lastLine(r.out));
  EXPECT_EQ(j["frames_read"], 2);
  EXPECT_EQ(j["frames_used"], 2);

  r = laserbt("calibrate --recording " + (dir / "rec").string() + " " + kMarkerPose +
              " --marker-id 3 --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("error: recording '" + (dir / "rec").string() +
                       "': marker 3 of dictionary 0 is not in any of its frames; it shows "
                       "marker 7 of dictionary 0 (check --marker-id)"),
            std::string::npos)
      << r.out;

  const std::vector<std::pair<std::string, std::string>> refused = {
      {"--recording " + (dir / "rec").string() + " --image x.png",
       "give either --image or --recording"},
      {"", "give either --image or --recording"},
      {"--recording " + (dir / "rec").string() + " --intrinsics 600,600,320,240",
       "--intrinsics is for --image; a recording's frames carry the intrinsics"},
      {"--recording " + (dir / "rec").string() + " --frames 0", "--frames must be at least 1"},
      {"--recording " + (dir / "none").string(), (dir / "none" / "recording.json").string()},
  };
  for (const auto& [given, says] : refused) {
    r = laserbt("calibrate " + given + " " + kMarkerPose + " --out " +
                (dir / "refused.xml").string());
    EXPECT_EQ(r.exit_code, 2) << given << "\n" << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << given << "\n" << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "refused.xml"));
}

}  // namespace
