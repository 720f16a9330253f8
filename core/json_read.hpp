// Typed reading of JSON input with paths in every message ("team[3].type: unknown robot type
// \"V\""), shared by the readers of a scenario and of its sections (scenario_io, world_spec).
// Every function throws InputError "PATH: problem"; the root path is "" (shown as "(root)").
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace asymtre::core::json_read {

using json = nlohmann::json;

// A JSON string literal for messages; invalid UTF-8 (only possible for json built in code) is
// replaced rather than thrown on.
std::string quote(const std::string& s);
// path.key, or path["key"] when the key would not read as one path element.
std::string child(const std::string& path, const std::string& key);
std::string at_index(const std::string& path, std::size_t i);
[[noreturn]] void fail(const std::string& path, const std::string& problem);
std::string type_of(const json& j);
// The value as written, for "got X" in messages, cut after `max_chars` characters.
std::string shown(const json& j, std::size_t max_chars = std::numeric_limits<std::size_t>::max());

const json& expect_object(const json& j, const std::string& path);
const json& expect_array(const json& j, const std::string& path);
void check_keys(const json& obj, const std::string& path, std::initializer_list<std::string_view> allowed);
const json* find_key(const json& obj, const std::string& key);
const json& require(const json& obj, const std::string& path, const std::string& key);

std::string get_string(const json& j, const std::string& path);
std::string get_name(const json& j, const std::string& path);  // a non-empty string
bool get_bool(const json& j, const std::string& path);
double get_number(const json& j, const std::string& path);  // finite
// Integers may be written as 2 or 2.0; anything else is an error, never a truncation.
std::int64_t get_integer(const json& j, const std::string& path);
int get_int(const json& j, const std::string& path);
double get_nonnegative(const json& j, const std::string& path);
double get_probability(const json& j, const std::string& path);
// A list of names, each unique. `what` names an element in duplicate messages.
std::vector<std::string> get_name_list(const json& j, const std::string& path, const char* what);

}  // namespace asymtre::core::json_read
