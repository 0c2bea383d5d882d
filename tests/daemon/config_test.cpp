// The daemon config file: defaults, path resolution, and FILE:LINE errors for every mistake.

#include "apps/daemon/config.h"

#include <gtest/gtest.h>

namespace laserbt::daemon {
namespace {

using namespace std::chrono_literals;

const char* kMinimal =
    "<laserbt_daemon version=\"1\">\n"
    "  <devices>\n"
    "    <camera library=\"libcam.so\"><param key=\"rate_hz\" value=\"15\"/></camera>\n"
    "    <arm source=\"plugin\" library=\"/opt/lab/libarm.so\"/>\n"
    "  </devices>\n"
    "  <tree file=\"trees/main.xml\"/>\n"
    "</laserbt_daemon>\n";

std::string errorOf(const std::string& xml) {
  try {
    parseDaemonConfig(xml, "cfg.xml", "/base");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

std::string withBody(const std::string& body) {
  return "<laserbt_daemon>\n"
         "  <devices><camera library=\"c.so\"/><arm library=\"a.so\"/></devices>\n"
         "  <tree file=\"t.xml\"/>\n" +
         body + "</laserbt_daemon>\n";
}

TEST(ConfigTest, MinimalConfigHasDocumentedDefaults) {
  const DaemonConfig c = parseDaemonConfig(kMinimal, "cfg.xml", "/base");
  ASSERT_TRUE(c.camera && c.arm);
  EXPECT_FALSE(c.gripper);
  EXPECT_EQ(c.camera->library, "/base/libcam.so");
  EXPECT_EQ(c.camera->parameters.at("rate_hz"), "15");
  EXPECT_EQ(c.camera->line, 3);
  EXPECT_EQ(c.arm->library, "/opt/lab/libarm.so");
  EXPECT_EQ(c.tree_file, "/base/trees/main.xml");
  EXPECT_FALSE(c.autostart);
  EXPECT_EQ(c.detector, "combined");
  EXPECT_EQ(c.spot_gate, 0.55);
  EXPECT_EQ(c.steady.steady_for_s, 0.5);
  EXPECT_EQ(c.steady.steady_px, 0.1);
  EXPECT_EQ(c.split_rise_m, 0.02);
  EXPECT_EQ(c.up, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(c.rates.tree_hz, 50.0);
  EXPECT_EQ(c.rates.control_hz, 250.0);
  EXPECT_EQ(c.rates.camera_timeout, 500ms);
  EXPECT_EQ(c.rates.command_timeout, 100ms);
  EXPECT_EQ(c.rates.reload_poll, 500ms);
  EXPECT_EQ(c.api.host, "127.0.0.1");
  EXPECT_EQ(c.api.port, 7411);
  EXPECT_TRUE(c.api.token.empty());
  EXPECT_FALSE(c.record);
  EXPECT_EQ(c.perception_line, 0);
}

TEST(ConfigTest, EveryElementIsRead) {
  const DaemonConfig c = parseDaemonConfig(
      withBody("  <keyboard_layout file=\"k.xml\"/>\n  <calibration file=\"cal.xml\"/>\n"
               "  <robot_model file=\"/r.urdf\"/>\n  <run_log file=\"run.jsonl\"/>\n"
               "  <perception detector=\"hsv_baseline\" gate=\"0.85\" steady_s=\"0.4\" "
               "steady_px=\"0.3\" split_rise_m=\"0\"/>\n"
               "  <rates tree_hz=\"20\" control_hz=\"100\" camera_timeout_s=\"0.25\" "
               "command_timeout_s=\"0.2\" reload_poll_s=\"1\" run_log_period_s=\"0.05\"/>\n"
               "  <api listen=\"0.0.0.0:8000\" token=\"abc\"/>\n"),
      "cfg.xml", "/base");
  EXPECT_EQ(c.keyboard_layout, "/base/k.xml");
  EXPECT_EQ(c.calibration, "/base/cal.xml");
  EXPECT_EQ(c.robot_model, "/r.urdf");
  EXPECT_EQ(c.detector, "hsv_baseline");
  EXPECT_EQ(c.spot_gate, 0.85);
  EXPECT_EQ(c.steady.steady_for_s, 0.4);
  EXPECT_EQ(c.steady.steady_px, 0.3);
  EXPECT_EQ(c.split_rise_m, 0.0);
  EXPECT_EQ(c.run_log, "/base/run.jsonl");
  EXPECT_EQ(c.rates.tree_hz, 20.0);
  EXPECT_EQ(c.rates.control_hz, 100.0);
  EXPECT_EQ(c.rates.camera_timeout, 250ms);
  EXPECT_EQ(c.rates.command_timeout, 200ms);
  EXPECT_EQ(c.rates.reload_poll, 1000ms);
  EXPECT_EQ(c.rates.run_log_period, 50ms);
  EXPECT_EQ(c.api.host, "0.0.0.0");
  EXPECT_EQ(c.api.port, 8000);
  EXPECT_EQ(c.api.token, "abc");
}

TEST(ConfigTest, ErrorsNameFileAndLine) {
  const std::string malformed = errorOf("<laserbt_daemon>\n<devices>\n");
  EXPECT_EQ(malformed.rfind("cfg.xml:", 0), 0u) << malformed;
  EXPECT_NE(malformed.find(": error: malformed XML: "), std::string::npos) << malformed;
  EXPECT_EQ(errorOf("<daemon/>"),
            "cfg.xml:1: error: the root element must be <laserbt_daemon>, not <daemon>");
  EXPECT_EQ(errorOf(withBody("  <rate tree_hz=\"5\"/>\n")),
            "cfg.xml:4: error: unknown element <rate> (known: devices, tree, keyboard_layout, "
            "calibration, robot_model, perception, run_log, record, rates, api)");
  EXPECT_EQ(errorOf(withBody("  <rates tree_hz=\"-5\"/>\n")),
            "cfg.xml:4: error: attribute 'tree_hz': '-5' is not a positive number");
  EXPECT_EQ(errorOf(withBody("  <rates tree_hz=\"fast\"/>\n")),
            "cfg.xml:4: error: attribute 'tree_hz': 'fast' is not a positive number");
  EXPECT_EQ(errorOf(withBody("  <rates tree_Hz=\"5\"/>\n")),
            "cfg.xml:4: error: unknown attribute 'tree_Hz' on <rates> (known: camera_timeout_s, "
            "command_timeout_s, control_hz, reload_poll_s, run_log_period_s, tree_hz)");
  EXPECT_EQ(errorOf("<laserbt_daemon>\n<devices><arm library=\"a.so\"/></devices>\n"
                    "<tree file=\"t.xml\"/>\n</laserbt_daemon>"),
            "cfg.xml:1: error: no <camera> device in <devices>");
  EXPECT_EQ(errorOf("<laserbt_daemon>\n<devices>\n<camera/>\n</devices>\n</laserbt_daemon>"),
            "cfg.xml:3: error: <camera> needs the attribute 'library'");
  EXPECT_EQ(errorOf("<laserbt_daemon>\n<devices>\n<camera library=\"c.so\"/>\n<robot/>\n"
                    "</devices>\n</laserbt_daemon>"),
            "cfg.xml:4: error: unknown device <robot> (known: camera, arm, gripper, feedback)");
  EXPECT_EQ(errorOf(withBody("  <api listen=\"0.0.0.0:7411\"/>\n")),
            "cfg.xml:4: error: the control API would listen on non-loopback address '0.0.0.0' "
            "without a token; set <api token=\"...\"/>");
  EXPECT_EQ(errorOf(withBody("  <api listen=\"localhost:99999\"/>\n")),
            "cfg.xml:4: error: listen address 'localhost:99999': port '99999' is not 0..65535");
  EXPECT_EQ(errorOf(withBody("  <tree file=\"u.xml\"/>\n")),
            "cfg.xml:4: error: <tree> is given twice");
  EXPECT_EQ(errorOf("<laserbt_daemon version=\"2\"/>"),
            "cfg.xml:1: error: unsupported version '2' (known: 1)");
}

TEST(ConfigTest, SpotGateMustBeAFractionAboveZero) {
  EXPECT_EQ(parseDaemonConfig(withBody("  <perception gate=\"1\"/>\n"), "cfg.xml", "/base")
                .perception_line,
            4);
  EXPECT_EQ(
      parseDaemonConfig(withBody("  <perception gate=\"1\"/>\n"), "cfg.xml", "/base").spot_gate,
      1.0);
  for (const std::string bad : {"0", "1.5", "abc", "-0.5", "0.8x", ""}) {
    EXPECT_EQ(errorOf(withBody("  <perception gate=\"" + bad + "\"/>\n")),
              "cfg.xml:4: error: attribute 'gate': '" + bad + "' is not a number in (0, 1]");
  }
  EXPECT_EQ(errorOf(withBody("  <perception gates=\"0.8\"/>\n")),
            "cfg.xml:4: error: unknown attribute 'gates' on <perception> (known: detector, gate, "
            "split_rise_m, steady_px, steady_s, up)");
}

TEST(ConfigTest, SteadyLightSettingsAreCheckedAndZeroTurnsTheFilterOff) {
  EXPECT_EQ(parseDaemonConfig(withBody("  <perception steady_s=\"0\"/>\n"), "cfg.xml", "/base")
                .steady.steady_for_s,
            0.0);
  for (const std::string bad : {"-0.5", "abc", "", "1s"}) {
    EXPECT_EQ(errorOf(withBody("  <perception steady_s=\"" + bad + "\"/>\n")),
              "cfg.xml:4: error: attribute 'steady_s': '" + bad + "' is not a number >= 0");
  }
  for (const std::string bad : {"0", "-1", "x"}) {
    EXPECT_EQ(errorOf(withBody("  <perception steady_px=\"" + bad + "\"/>\n")),
              "cfg.xml:4: error: attribute 'steady_px': '" + bad + "' is not a positive number");
  }
}

TEST(ConfigTest, UpIsADirectionOfThreeNumbers) {
  // An arm hung on a wall whose base_link x points at the ceiling.
  EXPECT_EQ(
      parseDaemonConfig(withBody("  <perception up=\"1 0 0\"/>\n"), "cfg.xml", "/base").up,
      Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(
      parseDaemonConfig(withBody("  <perception up=\" 0 -0.5  0 \"/>\n"), "cfg.xml", "/base").up,
      Eigen::Vector3d(0, -0.5, 0));
  for (const std::string bad : {"0 0 0", "0 0", "0 0 1 0", "x y z", "", "0,0,1", "0 0 1e999"}) {
    EXPECT_EQ(errorOf(withBody("  <perception up=\"" + bad + "\"/>\n")),
              "cfg.xml:4: error: attribute 'up': '" + bad +
                  "' is not a direction (three numbers 'x y z', not all 0)");
  }
}

TEST(ConfigTest, SplitRiseIsCheckedAndZeroTurnsItOff) {
  EXPECT_EQ(parseDaemonConfig(withBody("  <perception split_rise_m=\"0\"/>\n"), "cfg.xml", "/base")
                .split_rise_m,
            0.0);
  for (const std::string bad : {"-0.1", "high", ""}) {
    EXPECT_EQ(errorOf(withBody("  <perception split_rise_m=\"" + bad + "\"/>\n")),
              "cfg.xml:4: error: attribute 'split_rise_m': '" + bad + "' is not a number >= 0");
  }
}

TEST(ConfigTest, RecordNamesAFolderAndACompressionLevel) {
  const DaemonConfig c =
      parseDaemonConfig(withBody("  <record dir=\"rec/today\"/>\n"), "cfg.xml", "/base");
  ASSERT_TRUE(c.record);
  EXPECT_EQ(c.record->dir, "/base/rec/today");
  EXPECT_EQ(c.record->png_compression, 1);
  EXPECT_EQ(c.record->line, 4);
  EXPECT_EQ(parseDaemonConfig(withBody("  <record dir=\"/r\" png_compression=\"0\"/>\n"),
                              "cfg.xml", "/base")
                .record->png_compression,
            0);
  EXPECT_EQ(parseDaemonConfig(withBody("  <record dir=\"/r\" png_compression=\"9\"/>\n"),
                              "cfg.xml", "/base")
                .record->png_compression,
            9);
  for (const std::string bad : {"10", "1.5", "-1", "fast", ""}) {
    EXPECT_EQ(errorOf(withBody("  <record dir=\"/r\" png_compression=\"" + bad + "\"/>\n")),
              "cfg.xml:4: error: attribute 'png_compression': '" + bad +
                  "' is not a whole number from 0 to 9");
  }
  EXPECT_EQ(errorOf(withBody("  <record/>\n")),
            "cfg.xml:4: error: <record> needs the attribute 'dir'");
  EXPECT_EQ(errorOf(withBody("  <record dir=\"\"/>\n")),
            "cfg.xml:4: error: attribute 'dir' is empty");
  EXPECT_EQ(errorOf(withBody("  <record dir=\"/r\" fps=\"5\"/>\n")),
            "cfg.xml:4: error: unknown attribute 'fps' on <record> (known: dir, max_frames, "
            "png_compression)");
  EXPECT_EQ(c.record->max_frames, 18000);  // 10 minutes of a 30 Hz camera
  EXPECT_EQ(
      parseDaemonConfig(withBody("  <record dir=\"/r\" max_frames=\"0\"/>\n"), "cfg.xml", "/base")
          .record->max_frames,
      0);
  for (const std::string bad : {"-1", "2.5", "many", "", "2e9"}) {
    EXPECT_EQ(errorOf(withBody("  <record dir=\"/r\" max_frames=\"" + bad + "\"/>\n")),
              "cfg.xml:4: error: attribute 'max_frames': '" + bad +
                  "' is not a whole number from 0 to 1000000000");
  }
}

TEST(ConfigTest, MissingFileIsAnError) {
  try {
    loadDaemonConfig("/nonexistent/laserbt.xml");
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/laserbt.xml:0: error: cannot open the daemon config");
  }
}

TEST(ConfigTest, ShippedExampleConfigParses) {
  const DaemonConfig c = loadDaemonConfig(LASERBT_TREES_DIR "/config/example_plugin.xml");
  ASSERT_TRUE(c.camera && c.arm && c.gripper);
  EXPECT_EQ(c.camera->source, "plugin");
  EXPECT_EQ(c.tree_file.filename(), "daemon_idle.xml");
  EXPECT_TRUE(std::filesystem::exists(c.tree_file)) << c.tree_file;
  EXPECT_EQ(c.api.port, 7411);
}

TEST(ConfigTest, ShippedLanConfigHasAToken) {
  const DaemonConfig c = loadDaemonConfig(LASERBT_TREES_DIR "/config/example_plugin_lan.xml");
  EXPECT_EQ(c.api.host, "0.0.0.0");
  EXPECT_FALSE(c.api.token.empty());
  EXPECT_TRUE(c.autostart);
}

TEST(ListenAddressTest, ParsesHostAndPort) {
  EXPECT_EQ(parseListenAddress("127.0.0.1:0").port, 0);
  EXPECT_EQ(parseListenAddress("[::1]:8080").host, "::1");
  EXPECT_THROW(parseListenAddress("7411"), std::invalid_argument);
  try {
    parseListenAddress("host:");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "listen address 'host:' is not HOST:PORT");
  }
  EXPECT_TRUE(isLoopback("127.0.0.1"));
  EXPECT_TRUE(isLoopback("localhost"));
  EXPECT_FALSE(isLoopback("192.168.1.2"));
  ApiConfig open;
  open.host = "192.168.1.2";
  EXPECT_THROW(checkApiSecurity(open), std::invalid_argument);
  open.token = "t";
  EXPECT_NO_THROW(checkApiSecurity(open));
}

}  // namespace
}  // namespace laserbt::daemon
