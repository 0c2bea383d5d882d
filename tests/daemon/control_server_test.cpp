// The HTTP/JSON control API in-process: the daemon's threads on a SteadyClock, the server on
// 127.0.0.1 with an ephemeral port, the example plugin's devices.

#include "apps/daemon/control_server.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <thread>

#include "apps/daemon/devices.h"
#include "daemon_test_support.h"

namespace laserbt::daemon {
namespace {

using nlohmann::json;
using test::treeXml;

class ControlServerTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::testDir(); }
  void TearDown() override {
    server_.reset();
    if (daemon_) daemon_->shutdown();
  }

  void make(const std::string& token = "", const std::string& extra = "") {
    const auto tree = dir_ / "tree.xml";
    test::writeFile(tree, treeXml("Sleeper", "    <Sleep msec=\"100000\"/>"));
    config_ = parseDaemonConfig(test::configXml(tree, "", "", extra), "test.xml", dir_);
    daemon_ = std::make_unique<Daemon>(config_, DeviceSources().create(config_, clock_), clock_,
                                       test::makeTestRegistry);
    daemon_->startThreads();
    ApiConfig api;
    api.port = 0;
    api.token = token;
    server_ = std::make_unique<ControlServer>(*daemon_, api);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_connection_timeout(1, 0);
    client_->set_read_timeout(2, 0);
    client_->set_write_timeout(2, 0);
  }

  json get(const std::string& path, int expect = 200) {
    auto res = client_->Get(path.c_str());
    if (!res) {
      ADD_FAILURE() << "GET " << path << " failed: " << httplib::to_string(res.error());
      return {};
    }
    EXPECT_EQ(res->status, expect) << res->body;
    return json::parse(res->body);
  }
  json post(const std::string& path, const std::string& body = "", int expect = 200) {
    auto res = client_->Post(path.c_str(), body, "application/xml");
    if (!res) {
      ADD_FAILURE() << "POST " << path << " failed: " << httplib::to_string(res.error());
      return {};
    }
    EXPECT_EQ(res->status, expect) << res->body;
    return json::parse(res->body);
  }
  /// Polls GET /status until `pred` holds, for at most 2 s of wall time.
  json waitStatus(const std::function<bool(const json&)>& pred) {
    json s;
    for (int i = 0; i < 200; ++i) {
      s = get("/status");
      if (pred(s)) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "condition not reached; last status " << s.dump();
    return s;
  }

  std::filesystem::path dir_;
  SteadyClock clock_;
  DaemonConfig config_;
  std::unique_ptr<Daemon> daemon_;
  std::unique_ptr<ControlServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ControlServerTest, StatusReportsTreeNodesCameraAndArm) {
  make();
  const json s = waitStatus([](const json& j) { return j["camera"]["frames"].get<int>() > 0; });
  EXPECT_EQ(s["mode"], "idle");
  EXPECT_EQ(s["tree"]["id"], "Sleeper");
  ASSERT_EQ(s["tree"]["nodes"].size(), 1u);  // the BehaviorTree itself is no node
  EXPECT_EQ(s["tree"]["nodes"][0]["path"], "Sleeper/Sleep");
  EXPECT_EQ(s["tree"]["nodes"][0]["status"], "IDLE");
  EXPECT_EQ(s["camera"]["status"], "no_spot");
  EXPECT_EQ(s["arm"]["names"].size(), 6u);
  EXPECT_EQ(s["arm"]["activity"], "idle");
  EXPECT_TRUE(s["gripper"].is_object());
  EXPECT_TRUE(s["command"].is_null());
  EXPECT_TRUE(s["recording"].is_null());
}

// With <record>, an idle daemon records what its camera sees (no tree started, no arm moved),
// and /status says how far the recording got.
TEST_F(ControlServerTest, StatusSaysHowTheRecordingGoes) {
  const auto rec = dir_ / "recording";
  make("", "  <record dir=\"" + rec.string() + "\" png_compression=\"0\"/>\n");
  const json s = waitStatus([](const json& j) {
    return j["recording"].is_object() && j["recording"]["frames"].get<int>() >= 3;
  });
  EXPECT_EQ(s["mode"], "idle");
  EXPECT_EQ(s["recording"]["dir"], rec.string());
  EXPECT_GE(s["recording"]["dropped"].get<int>(), 0);
  EXPECT_TRUE(s["recording"]["error"].is_null());
  EXPECT_EQ(s["recording"]["limit_reached"], false);
  EXPECT_EQ(s["arm"]["activity"], "idle");
}

TEST_F(ControlServerTest, StartStopHaltOverHttp) {
  make();
  EXPECT_EQ(post("/start")["ok"], true);
  json s = waitStatus([](const json& j) { return j["tree"]["ticks"].get<int>() > 2; });
  EXPECT_EQ(s["mode"], "running");
  EXPECT_EQ(s["tree"]["nodes"][0]["status"], "RUNNING");
  EXPECT_EQ(post("/halt")["message"], "halted");
  s = get("/status");
  EXPECT_EQ(s["mode"], "idle");
  EXPECT_EQ(s["tree"]["nodes"][0]["status"], "IDLE");
  post("/start");
  EXPECT_EQ(post("/stop")["message"], "stopped");
  EXPECT_EQ(get("/status")["mode"], "idle");
  const json log = get("/log?n=50");
  std::string all;
  for (const auto& l : log["lines"]) all += l.get<std::string>() + "\n";
  EXPECT_NE(all.find("INFO  tree 'Sleeper' started"), std::string::npos) << all;
  EXPECT_NE(all.find("stopped: tree halted, arm stopped"), std::string::npos) << all;
  EXPECT_EQ(get("/log?n=1")["lines"].size(), 1u);
  get("/log?n=x", 400);
}

TEST_F(ControlServerTest, EStopRefusesStartUntilReset) {
  make();
  post("/start");
  EXPECT_EQ(post("/estop")["ok"], true);
  const json refused = post("/start", "", 409);
  EXPECT_EQ(refused["message"], "emergency stop engaged: POST /reset first");
  const json s = get("/status");
  EXPECT_EQ(s["mode"], "estopped");
  EXPECT_EQ(s["errors"].back()["kind"], "estop");
  EXPECT_EQ(post("/reset")["ok"], true);
  EXPECT_EQ(post("/start")["ok"], true);
}

TEST_F(ControlServerTest, InvalidTreeIs400WithDiagnosticsAndKeepsOldTree) {
  make();
  const json bad =
      post("/tree", treeXml("Broken", "    <Sleep msec=\"10\"/>\n    <NoSuchNode/>"), 400);
  EXPECT_EQ(bad["ok"], false);
  ASSERT_FALSE(bad["diagnostics"].empty());
  const std::string first = bad["diagnostics"][0];
  EXPECT_EQ(first.rfind("<api>:", 0), 0u) << first;
  EXPECT_NE(first.find("error"), std::string::npos) << first;
  json s = get("/status");
  EXPECT_EQ(s["tree"]["id"], "Sleeper");
  EXPECT_EQ(s["reload"]["ok"], false);

  const json good = post("/tree", treeXml("Other", "    <AlwaysSuccess/>"));
  EXPECT_EQ(good["ok"], true);
  EXPECT_EQ(get("/status")["tree"]["id"], "Other");

  const auto file = dir_ / "again.xml";
  test::writeFile(file, treeXml("FromFile", "    <AlwaysSuccess/>"));
  EXPECT_EQ(post("/tree", json{{"path", file.string()}}.dump())["ok"], true);
  s = get("/status");
  EXPECT_EQ(s["tree"]["id"], "FromFile");
  EXPECT_EQ(s["tree"]["file"], file.string());
  EXPECT_EQ(post("/tree", "", 400)["message"], "empty body: send tree XML or a path");
}

TEST_F(ControlServerTest, TokenIsRequiredWhenConfigured) {
  make("s3cret");
  auto res = client_->Get("/status");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 401);
  EXPECT_EQ(json::parse(res->body)["message"], "missing or wrong bearer token");
  res = client_->Post("/estop", httplib::Headers{{"Authorization", "Bearer wrong"}}, "",
                      "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 401);
  EXPECT_EQ(daemon_->status().mode, DaemonMode::kIdle);  // the refused e-stop did nothing
  res = client_->Get("/status", httplib::Headers{{"Authorization", "Bearer s3cret"}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(ControlServerTest, RefusesNonLoopbackWithoutToken) {
  make();
  ApiConfig api;
  api.host = "0.0.0.0";
  api.port = 0;
  try {
    ControlServer refused(*daemon_, api);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "the control API would listen on non-loopback address '0.0.0.0' without a "
                 "token; set <api token=\"...\"/>");
  }
}

TEST_F(ControlServerTest, BusyPortIsASetupError) {
  make();
  ApiConfig api;
  api.port = server_->port();
  try {
    ControlServer second(*daemon_, api);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot listen on 127.0.0.1:" + std::to_string(api.port));
  }
}

}  // namespace
}  // namespace laserbt::daemon
