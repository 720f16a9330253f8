#include "asymtre/core/json_read.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "asymtre/core/scenario_io.hpp"

namespace asymtre::core::json_read {

namespace {
bool plain_key(const std::string& k) {
  if (k.empty()) return false;
  for (const char ch : k)
    if (const auto c = static_cast<unsigned char>(ch); c < 0x20 || c == '.' || c == '[' || c == ']' || c == '"' || c == ' ' || c == '\\')
      return false;
  return true;
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// Paths and messages

std::string quote(const std::string& s) { return json(s).dump(-1, ' ', false, json::error_handler_t::replace); }

std::string child(const std::string& path, const std::string& key) {
  if (!plain_key(key)) return path + "[" + quote(key) + "]";
  return path.empty() ? key : path + "." + key;
}

std::string at_index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw InputError((path.empty() ? std::string("(root)") : path) + ": " + problem);
}

std::string type_of(const json& j) { return j.type_name(); }

std::string shown(const json& j, std::size_t max_chars) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) {
    const double v = j.get<double>();
    return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  }
  std::string s = j.dump(-1, ' ', false, json::error_handler_t::replace);
  return s.size() > max_chars ? s.substr(0, max_chars) + "…" : s;
}

// ---------------------------------------------------------------------------------------------
// Typed access

const json& expect_object(const json& j, const std::string& path) {
  if (!j.is_object()) fail(path, "expected an object, got " + type_of(j));
  return j;
}

const json& expect_array(const json& j, const std::string& path) {
  if (!j.is_array()) fail(path, "expected an array, got " + type_of(j));
  return j;
}

void check_keys(const json& obj, const std::string& path, std::initializer_list<std::string_view> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (std::find(allowed.begin(), allowed.end(), std::string_view(it.key())) == allowed.end())
      fail(child(path, it.key().size() > 60 ? it.key().substr(0, 60) + "…" : it.key()), "unknown key");
}

const json* find_key(const json& obj, const std::string& key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const json& require(const json& obj, const std::string& path, const std::string& key) {
  const json* v = find_key(obj, key);
  if (v == nullptr) fail(child(path, key), "required key missing");
  return *v;
}

std::string get_string(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "expected a string, got " + type_of(j));
  return j.get<std::string>();
}

std::string get_name(const json& j, const std::string& path) {
  std::string s = get_string(j, path);
  if (s.empty()) fail(path, "must not be empty");
  return s;
}

bool get_bool(const json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, "expected a boolean, got " + type_of(j));
  return j.get<bool>();
}

double get_number(const json& j, const std::string& path) {
  if (!j.is_number()) fail(path, "expected a number, got " + type_of(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "must be a finite number, got " + shown(j));
  return v;
}

std::int64_t get_integer(const json& j, const std::string& path) {
  if (j.is_number_integer() && !j.is_number_unsigned()) return j.get<std::int64_t>();
  if (j.is_number_unsigned()) {
    const auto u = j.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) fail(path, "integer out of range, got " + shown(j));
    return static_cast<std::int64_t>(u);
  }
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9.0e15) return static_cast<std::int64_t>(v);
    fail(path, "expected an integer, got " + shown(j));
  }
  fail(path, "expected an integer, got " + type_of(j));
}

int get_int(const json& j, const std::string& path) {
  const std::int64_t v = get_integer(j, path);
  if (v > std::numeric_limits<int>::max() || v < std::numeric_limits<int>::min()) fail(path, "integer out of range, got " + shown(j));
  return static_cast<int>(v);
}

double get_nonnegative(const json& j, const std::string& path) {
  const double v = get_number(j, path);
  if (v < 0.0) fail(path, "must be >= 0, got " + shown(j));
  return v;
}

double get_probability(const json& j, const std::string& path) {
  const double v = get_number(j, path);
  if (v < 0.0 || v > 1.0) fail(path, "must be in [0, 1], got " + shown(j));
  return v;
}

std::vector<std::string> get_name_list(const json& j, const std::string& path, const char* what) {
  expect_array(j, path);
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string p = at_index(path, i);
    std::string n = get_name(j[i], p);
    if (!seen.insert(n).second) fail(p, std::string("duplicate ") + what + " " + quote(n));
    out.push_back(std::move(n));
  }
  return out;
}

}  // namespace asymtre::core::json_read
