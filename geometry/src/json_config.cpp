#include "grainpack/geometry/json_config.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace grainpack {
namespace {

std::string shorten(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

std::string format_number(double v) {
  std::ostringstream out;
  out.precision(15);
  out << v;
  return out.str();
}

std::string format_range(double min, double max) {
  std::string out = "[";  // built by append: GCC 12 warns falsely (-Wrestrict) on "[" + std::string
  out.append(format_number(min)).append(", ").append(format_number(max)).append("]");
  return out;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out;
}

}  // namespace

nlohmann::json read_json_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string() + ": cannot open the file for reading");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Translate the byte offset into line and column, which an editor can jump to.
    const std::size_t offset = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < offset; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    const auto pos = what.find("parse error");
    if (pos != std::string::npos) what = what.substr(pos);
    throw ConfigError(file.string() + ":" + std::to_string(line) + ":" + std::to_string(column) + ": invalid JSON (" +
                      what + ")");
  }
}

JsonReader::JsonReader(const nlohmann::json& object, std::string source, std::string prefix)
    : json_(&object), source_(std::move(source)), prefix_(std::move(prefix)) {
  if (!json_->is_object()) {
    const std::string name = prefix_.empty() ? std::string("the top level") : "key '" + prefix_.substr(0, prefix_.size() - 1) + "'";
    throw ConfigError(source_ + ": " + name + ": expected a JSON object, got " + shorten(*json_));
  }
}

std::string JsonReader::where(const std::string& key) const { return source_ + ": key '" + prefix_ + key + "'"; }

void JsonReader::fail(const std::string& key, const std::string& expected, const nlohmann::json& got) const {
  throw ConfigError(where(key) + ": expected " + expected + ", got " + shorten(got));
}

bool JsonReader::has(const std::string& key) const { return json_->contains(key); }

const nlohmann::json* JsonReader::find(const std::string& key) {
  used_.insert(key);
  auto it = json_->find(key);
  return it == json_->end() ? nullptr : &*it;
}

double JsonReader::number(const std::string& key, double fallback, double min, double max) {
  const nlohmann::json* v = find(key);
  if (!v) return fallback;
  const std::string expected = "a number in " + format_range(min, max);
  if (!v->is_number()) fail(key, expected, *v);
  const double x = v->get<double>();
  if (!std::isfinite(x) || x < min || x > max) fail(key, expected, *v);
  return x;
}

double JsonReader::required_number(const std::string& key, double min, double max) {
  if (!has(key)) throw ConfigError(where(key) + ": required number in " + format_range(min, max) + " is missing");
  return number(key, 0.0, min, max);
}

std::int64_t JsonReader::integer(const std::string& key, std::int64_t fallback, std::int64_t min, std::int64_t max) {
  const nlohmann::json* v = find(key);
  if (!v) return fallback;
  const std::string expected = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (v->is_number_integer()) {
    const std::int64_t x = v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)
                               ? max + (max < INT64_MAX ? 1 : 0)
                               : v->get<std::int64_t>();
    if (x < min || x > max) fail(key, expected, *v);
    return x;
  }
  if (v->is_number_float()) {
    const double x = v->get<double>();
    if (std::isfinite(x) && x == std::floor(x) && x >= static_cast<double>(min) && x <= static_cast<double>(max))
      return static_cast<std::int64_t>(x);
  }
  fail(key, expected, *v);
}

bool JsonReader::boolean(const std::string& key, bool fallback) {
  const nlohmann::json* v = find(key);
  if (!v) return fallback;
  if (!v->is_boolean()) fail(key, "true or false", *v);
  return v->get<bool>();
}

std::string JsonReader::string(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed) {
  const nlohmann::json* v = find(key);
  if (!v) return fallback;
  const std::string expected = allowed.empty() ? std::string("a string") : "one of " + join(allowed);
  if (!v->is_string()) fail(key, expected, *v);
  std::string s = v->get<std::string>();
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) fail(key, expected, *v);
  return s;
}

std::vector<double> JsonReader::numbers(const std::string& key, const std::vector<double>& fallback, std::size_t size,
                                        double min, double max) {
  const nlohmann::json* v = find(key);
  if (!v) return fallback;
  const std::string count = size ? std::to_string(size) + " numbers" : std::string("a non-empty array of numbers");
  const std::string expected = (size ? "an array of " + count : count) + " in " + format_range(min, max);
  if (!v->is_array() || v->empty() || (size && v->size() != size)) fail(key, expected, *v);
  std::vector<double> out;
  out.reserve(v->size());
  for (const auto& e : *v) {
    if (!e.is_number()) fail(key, expected, *v);
    const double x = e.get<double>();
    if (!std::isfinite(x) || x < min || x > max) fail(key, expected, *v);
    out.push_back(x);
  }
  return out;
}

std::vector<std::string> JsonReader::strings(const std::string& key, const std::vector<std::string>& fallback,
                                             const std::vector<std::string>& allowed) {
  const nlohmann::json* v = find(key);
  if (!v) return fallback;
  const std::string expected =
      allowed.empty() ? std::string("an array of strings") : "an array of strings from " + join(allowed);
  if (!v->is_array()) fail(key, expected, *v);
  std::vector<std::string> out;
  for (const auto& e : *v) {
    if (!e.is_string()) fail(key, expected, *v);
    std::string s = e.get<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) fail(key, expected, e);
    out.push_back(std::move(s));
  }
  return out;
}

JsonReader JsonReader::object(const std::string& key) {
  const nlohmann::json* v = find(key);
  if (!v) throw ConfigError(where(key) + ": required object is missing");
  if (!v->is_object()) fail(key, "a JSON object", *v);
  return JsonReader(*v, source_, prefix_ + key + ".");
}

std::optional<JsonReader> JsonReader::optional_object(const std::string& key) {
  if (!has(key)) {
    used_.insert(key);
    return std::nullopt;
  }
  return object(key);
}

const nlohmann::json* JsonReader::raw(const std::string& key) { return find(key); }

void JsonReader::finish() const {
  std::vector<std::string> unknown;
  for (auto it = json_->begin(); it != json_->end(); ++it)
    if (!used_.count(it.key())) unknown.push_back("'" + prefix_ + it.key() + "'");
  if (unknown.empty()) return;
  std::vector<std::string> known;
  for (const auto& k : used_) known.push_back(k);
  throw ConfigError(source_ + ": unknown key" + (unknown.size() > 1 ? "s " : " ") + join(unknown) +
                    (known.empty() ? std::string() : " (known keys here: " + join(known) + ")"));
}

}  // namespace grainpack
