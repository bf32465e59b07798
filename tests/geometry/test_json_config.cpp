// Strict scene reading: every bad key, type or range is an error that names the key.
#include "grainpack/geometry/json_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using grainpack::ConfigError;
using grainpack::JsonReader;
using nlohmann::json;

namespace {

// Runs `f`, expects a ConfigError, and returns its message.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return {};
}

}  // namespace

TEST(JsonConfig, ReadsValuesAndDefaults) {
  const json doc = json::parse(R"({"count": 1000, "tolerance": 1e-4, "periodic": true, "shape": "carrot",
                                   "axes": [1, 0.4, 0.4, 0.4, 0.4, 0.4], "mc": {"phi0": 0.86}})");
  JsonReader r(doc, "scene.json");
  EXPECT_EQ(r.integer("count", 1, 1, 10000000), 1000);
  EXPECT_DOUBLE_EQ(r.number("tolerance", 1e-3, 1e-12, 0.1), 1e-4);
  EXPECT_TRUE(r.boolean("periodic", false));
  EXPECT_EQ(r.string("shape", "sphere", {"sphere", "carrot"}), "carrot");
  EXPECT_EQ(r.numbers("axes", {}, 6, 0.0, 1.0).size(), 6u);
  EXPECT_DOUBLE_EQ(r.number("absent", 2.5, 0.0, 10.0), 2.5);
  auto mc = r.object("mc");
  EXPECT_DOUBLE_EQ(mc.number("phi0", 0.5, 0.01, 0.99), 0.86);
  EXPECT_NO_THROW(mc.finish());
  EXPECT_NO_THROW(r.finish());
}

TEST(JsonConfig, UnknownKeyIsNamedWithItsPath) {
  const json doc = json::parse(R"({"mc": {"tolerence": 1e-4}})");
  JsonReader r(doc, "scene.json");
  auto mc = r.object("mc");
  (void)mc.number("tolerance", 1e-4, 1e-12, 0.1);
  const std::string msg = error_of([&] { mc.finish(); });
  EXPECT_NE(msg.find("scene.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'mc.tolerence'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tolerance"), std::string::npos) << "should list the known keys: " << msg;
}

TEST(JsonConfig, WrongTypeAndOutOfRangeNameTheKeyAndTheRange) {
  const json doc = json::parse(R"({"tolerance": "small", "phi0": 1.5, "count": 2.5, "shape": "cube"})");
  JsonReader r(doc, "s.json");
  std::string msg = error_of([&] { r.number("tolerance", 1e-4, 1e-12, 0.1); });
  EXPECT_NE(msg.find("'tolerance'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"small\""), std::string::npos) << msg;
  msg = error_of([&] { r.number("phi0", 0.86, 0.01, 0.99); });
  EXPECT_NE(msg.find("[0.01, 0.99]"), std::string::npos) << msg;
  msg = error_of([&] { r.integer("count", 1, 1, 100); });
  EXPECT_NE(msg.find("integer"), std::string::npos) << msg;
  msg = error_of([&] { r.string("shape", "sphere", {"sphere", "prolate"}); });
  EXPECT_NE(msg.find("one of sphere, prolate"), std::string::npos) << msg;
}

TEST(JsonConfig, IntegralFloatIsAcceptedAsInteger) {
  const json doc = json::parse(R"({"count": 3.0})");
  JsonReader r(doc, "s.json");
  EXPECT_EQ(r.integer("count", 1, 1, 10), 3);
}

TEST(JsonConfig, SyntaxErrorGivesLineAndColumn) {
  const auto path = std::filesystem::temp_directory_path() / "grainpack_test_bad_scene.json";
  {
    std::ofstream out(path);
    out << "{\n  \"count\": 10,\n  \"shape\": sphere\n}\n";
  }
  const std::string msg = error_of([&] { (void)grainpack::read_json_file(path); });
  std::filesystem::remove(path);
  EXPECT_NE(msg.find(":3:"), std::string::npos) << "error should point at line 3: " << msg;
}

TEST(JsonConfig, MissingFileIsAClearError) {
  const std::string msg = error_of([] { (void)grainpack::read_json_file("/nonexistent/scene.json"); });
  EXPECT_NE(msg.find("/nonexistent/scene.json"), std::string::npos) << msg;
}
