#pragma once
/// @file
/// Strict reading of JSON scene files. Every getter checks the type and the range and records the
/// key as known; finish() then rejects every key that nobody asked for, so that a typo in a scene
/// ("tolerence") is an error instead of a silently ignored setting. Errors name the file and the
/// full key path:  scene.json: key 'mc.tolerance': expected a number in [1e-12, 0.1], got -1
///
/// Typical use:
///   nlohmann::json doc = read_json_file(path);
///   JsonReader scene(doc, path.string());
///   auto mc = scene.object("mc");                 // a nested reader, key path "mc."
///   double tol = mc.number("tolerance", 1e-4, 1e-12, 0.1);
///   mc.finish();
///   scene.finish();

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace grainpack {

/// A bad scene/config: the message names the file and key.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Parses a JSON file; a syntax error becomes ConfigError "FILE:LINE:COLUMN: <what>".
nlohmann::json read_json_file(const std::filesystem::path& file);

class JsonReader {
 public:
  /// `object` must outlive the reader. `source` names the file (used in every message);
  /// `prefix` is the key path of this object inside the file ("" for the top level).
  JsonReader(const nlohmann::json& object, std::string source, std::string prefix = "");

  [[nodiscard]] bool has(const std::string& key) const;

  /// A number in [min, max] (inclusive), or `fallback` when the key is absent.
  double number(const std::string& key, double fallback, double min, double max);
  /// A required number in [min, max].
  double required_number(const std::string& key, double min, double max);
  /// An integer in [min, max], or `fallback` when absent. 3.0 is accepted, 3.5 is not.
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t min, std::int64_t max);
  bool boolean(const std::string& key, bool fallback);
  /// A string; if `allowed` is not empty the value must be one of them.
  std::string string(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed = {});
  /// An array of numbers, each in [min, max]; `size` = 0 accepts any length >= 1.
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback, std::size_t size,
                              double min, double max);
  /// An array of strings, each one of `allowed` if that is not empty.
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& fallback,
                                   const std::vector<std::string>& allowed = {});
  /// A nested object (required).
  JsonReader object(const std::string& key);
  /// A nested object, if present.
  std::optional<JsonReader> optional_object(const std::string& key);
  /// The raw value (for values this reader does not model); marks the key as known.
  const nlohmann::json* raw(const std::string& key);

  /// Throws ConfigError listing the keys of this object that no getter asked for.
  void finish() const;

  /// "source: key 'prefix.key'" — for callers that validate combinations of values themselves.
  [[nodiscard]] std::string where(const std::string& key) const;

 private:
  const nlohmann::json* find(const std::string& key);
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const nlohmann::json& got) const;

  const nlohmann::json* json_;
  std::string source_;
  std::string prefix_;
  std::set<std::string> used_;
};

}  // namespace grainpack
