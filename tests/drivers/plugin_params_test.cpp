#include "drivers/plugin_params.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "tests/error_message.h"

namespace laserbt::drivers::plugin {
namespace {

using test_support::errorOf;  // the message of the std::invalid_argument a call throws

TEST(PluginParams, ReadsTypedValuesAndFallbacks) {
  const laserbt_driver_param raw[] = {
      {"rate", "29.97"}, {"count", "-3"}, {"on", "true"}, {"list", "0.5, -1,2e-3"}, {"s", "x y"}};
  Parameters p(raw, 5);
  EXPECT_DOUBLE_EQ(p.getDouble("rate", 0.0), 29.97);
  EXPECT_EQ(p.getInt("count", 0), -3);
  EXPECT_TRUE(p.getBool("on", false));
  EXPECT_EQ(p.getDoubleList("list", {}), (std::vector<double>{0.5, -1.0, 2e-3}));
  EXPECT_EQ(p.getString("s", ""), "x y");
  EXPECT_DOUBLE_EQ(p.getDouble("absent", 7.5), 7.5);
  EXPECT_EQ(p.getDoubleList("absent_list", {1.0}), std::vector<double>{1.0});
  EXPECT_FALSE(p.getBool("absent_bool", false));
  EXPECT_NO_THROW(p.rejectUnknown());
}

TEST(PluginParams, BadValuesNameKeyAndText) {
  const laserbt_driver_param raw[] = {
      {"d", "1.5x"}, {"i", "2.5"}, {"b", "yes"}, {"l", "1,,2"}, {"e", ""}};
  Parameters p(raw, 5);
  EXPECT_EQ(errorOf([&] { p.getDouble("d", 0); }), "parameter 'd': '1.5x' is not a number");
  EXPECT_EQ(errorOf([&] { p.getInt("i", 0); }), "parameter 'i': '2.5' is not an integer");
  EXPECT_EQ(errorOf([&] { p.getBool("b", false); }),
            "parameter 'b': 'yes' is not a boolean (true/false/1/0)");
  EXPECT_EQ(errorOf([&] { p.getDoubleList("l", {}); }), "parameter 'l': '' is not a number");
  EXPECT_EQ(errorOf([&] { p.getDouble("e", 0); }), "parameter 'e': '' is not a number");
}

TEST(PluginParams, RejectsUnknownAndDuplicateKeys) {
  const laserbt_driver_param raw[] = {{"speed", "1"}, {"sped", "2"}, {"colour", "red"}};
  Parameters p(raw, 3);
  p.getDouble("speed", 0.0);
  p.getString("color", "");
  EXPECT_EQ(errorOf([&] { p.rejectUnknown(); }),
            "unknown parameter 'colour', 'sped' (known: color, speed)");
  const laserbt_driver_param twice[] = {{"a", "1"}, {"a", "2"}};
  EXPECT_EQ(errorOf([&] { Parameters(twice, 2); }), "parameter 'a' is given twice");
  const laserbt_driver_param null_value[] = {{"a", nullptr}};
  EXPECT_EQ(errorOf([&] { Parameters(null_value, 1); }), "parameter 0 has a null key or value");
}

TEST(PluginParams, GuardedCreateTurnsExceptionsIntoTruncatedMessages) {
  char error[8] = "unset";
  int* made = guardedCreate([]() -> int* { throw std::invalid_argument("a long message"); }, error,
                            sizeof error);
  EXPECT_EQ(made, nullptr);
  EXPECT_STREQ(error, "a long ");
  int value = 3;
  EXPECT_EQ(guardedCreate([&]() -> int* { return &value; }, error, sizeof error), &value);
}

}  // namespace
}  // namespace laserbt::drivers::plugin
