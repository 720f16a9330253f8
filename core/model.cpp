#include "asymtre/core/model.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>

namespace asymtre::core {

const char* to_string(SchemaKind kind) {
  switch (kind) {
    case SchemaKind::kPS:
      return "PS";
    case SchemaKind::kCS:
      return "CS";
    case SchemaKind::kMS:
      return "MS";
  }
  return "?";
}

Levels Levels::defaults() {
  return Levels{{{"none", 0.0}, {"low", 1.0}, {"medium", 2.0}, {"high", 3.0}},
                {{"none", 1.0}, {"low", 0.5}, {"medium", 0.7}, {"high", 0.9}}};
}

namespace {
template <class T, class F>
int find_by(const std::vector<T>& v, F&& name_of, const std::string& name) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (name_of(v[i]) == name) return static_cast<int>(i);
  return -1;
}
}  // namespace

InfoId Scenario::find_information(const std::string& n) const {
  return find_by(
      information, [](const InformationType& x) -> const std::string& { return x.name; }, n);
}
SensorId Scenario::find_sensor(const std::string& n) const {
  return find_by(
      sensors, [](const std::string& x) -> const std::string& { return x; }, n);
}
SchemaId Scenario::find_schema(const std::string& n) const {
  return find_by(
      schemas, [](const Schema& x) -> const std::string& { return x.name; }, n);
}
TypeId Scenario::find_type(const std::string& n) const {
  return find_by(
      robot_types, [](const RobotType& x) -> const std::string& { return x.name; }, n);
}
RobotIdx Scenario::find_robot(const std::string& n) const { return robot_ids.find(team, n); }

// --- robot ids ---------------------------------------------------------------------------------

RobotIdCache& RobotIdCache::operator=(const RobotIdCache& other) noexcept {
  if (this != &other) clear();
  return *this;
}

RobotIdCache& RobotIdCache::operator=(RobotIdCache&& other) noexcept {
  if (this != &other) clear();
  return *this;
}

void RobotIdCache::clear() noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  index_.clear();
  built_ = false;
  built_for_ = 0;
}

void RobotIdCache::rebuild(const std::vector<Robot>& team) const {
  index_.clear();
  index_.reserve(team.size());
  for (std::size_t i = 0; i < team.size(); ++i) index_.try_emplace(team[i].id, static_cast<RobotIdx>(i));
  built_for_ = team.size();
  built_ = true;
}

RobotIdx RobotIdCache::find(const std::vector<Robot>& team, const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!built_ || built_for_ != team.size()) rebuild(team);
  if (auto it = index_.find(id); it != index_.end()) {
    const auto i = static_cast<std::size_t>(it->second);
    if (i < team.size() && team[i].id == id) return it->second;
  }
  // Absent, or the team changed since the index was built: the scan decides.
  const RobotIdx r = find_by(
      team, [](const Robot& x) -> const std::string& { return x.id; }, id);
  if (r >= 0) rebuild(team);
  return r;
}

namespace {

// Decodes one UTF-8 code point at s[i]; advances i. -1 for an invalid sequence.
std::int32_t next_code_point(std::string_view s, std::size_t& i) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  int len = 0;
  std::int32_t cp = 0;
  if (b0 < 0x80) {
    ++i;
    return b0;
  } else if ((b0 & 0xE0) == 0xC0) {
    len = 2;
    cp = b0 & 0x1F;
  } else if ((b0 & 0xF0) == 0xE0) {
    len = 3;
    cp = b0 & 0x0F;
  } else if ((b0 & 0xF8) == 0xF0) {
    len = 4;
    cp = b0 & 0x07;
  } else {
    return -1;
  }
  if (i + static_cast<std::size_t>(len) > s.size()) return -1;
  for (int k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
    if ((b & 0xC0) != 0x80) return -1;
    cp = (cp << 6) | (b & 0x3F);
  }
  static constexpr std::int32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return -1;  // overlong, surrogate
  i += static_cast<std::size_t>(len);
  return cp;
}

bool is_control(std::int32_t c) { return c < 0x20 || (c >= 0x7F && c <= 0x9F) || c == 0x2028 || c == 0x2029; }

// Unicode general category Cf (format characters, mostly invisible), Unicode 15.
bool is_format(std::int32_t c) {
  struct Range {
    std::int32_t lo, hi;
  };
  static constexpr Range kCf[] = {{0x00AD, 0x00AD},   {0x0600, 0x0605},   {0x061C, 0x061C},   {0x06DD, 0x06DD},   {0x070F, 0x070F},
                                  {0x0890, 0x0891},   {0x08E2, 0x08E2},   {0x180E, 0x180E},   {0x200B, 0x200F},   {0x202A, 0x202E},
                                  {0x2060, 0x2064},   {0x2066, 0x206F},   {0xFEFF, 0xFEFF},   {0xFFF9, 0xFFFB},   {0x110BD, 0x110BD},
                                  {0x110CD, 0x110CD}, {0x13430, 0x1343F}, {0x1BCA0, 0x1BCA3}, {0x1D173, 0x1D17A}, {0xE0001, 0xE0001},
                                  {0xE0020, 0xE007F}};
  for (const Range& r : kCf)
    if (c >= r.lo && c <= r.hi) return true;
  return false;
}

// Unicode White_Space.
bool is_space(std::int32_t c) {
  return (c >= 0x09 && c <= 0x0D) || c == 0x20 || c == 0x85 || c == 0xA0 || c == 0x1680 || (c >= 0x2000 && c <= 0x200A) || c == 0x2028 ||
         c == 0x2029 || c == 0x202F || c == 0x205F || c == 0x3000;
}

std::string u_plus(std::int32_t c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(c));
  return buf;
}

// The id as a JSON string with every non-ASCII or invisible character escaped.
std::string escaped(std::string_view id) {
  std::string out = "\"";
  std::size_t i = 0;
  while (i < id.size()) {
    if (out.size() > 80) return out + "\"…";  // long ids are cut
    const std::size_t at = i;
    const std::int32_t c = next_code_point(id, i);
    if (c < 0) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned>(static_cast<unsigned char>(id[at])));
      out += buf;
      ++i;
    } else if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
    } else {
      char buf[16];
      if (c > 0xFFFF) {  // as a JSON surrogate pair
        const std::int32_t v = c - 0x10000;
        std::snprintf(buf, sizeof buf, "\\u%04x\\u%04x", static_cast<unsigned>(0xD800 + (v >> 10)),
                      static_cast<unsigned>(0xDC00 + (v & 0x3FF)));
      } else {
        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      }
      out += buf;
    }
  }
  return out + "\"";
}

}  // namespace

std::string robot_id_problem(std::string_view id) {
  const std::string shown = "robot id " + escaped(id);
  if (id.empty()) return "robot id must not be empty";
  std::int32_t first = -1, last = -1;
  std::size_t i = 0;
  while (i < id.size()) {
    const std::int32_t c = next_code_point(id, i);
    if (c < 0) return shown + " is not valid UTF-8";
    if (first < 0) first = c;
    last = c;
    if (is_control(c)) return shown + " contains " + u_plus(c) + ", a control character";
    if (c == '@' || c == ',' || c == ':')
      return shown + " contains '" + static_cast<char>(c) +
             "', a separator of the fault and order flags (--kill ROBOT@WHEN, --sensor-fail ROBOT:SENSOR@WHEN, "
             "--partition R1,R2@AT, --order R1,R2); ids may not contain @ , or :";
    if (is_format(c)) return shown + " contains " + u_plus(c) + ", an invisible format character";
    // Ids are compared as written (no NFC normalisation), so a decomposed "e" + U+0301 and a
    // precomposed U+00E9 would be two robots: combining marks are rejected.
    if ((c >= 0x0300 && c <= 0x036F) || (c >= 0x1AB0 && c <= 0x1AFF) || (c >= 0x1DC0 && c <= 0x1DFF) || (c >= 0x20D0 && c <= 0x20FF) ||
        (c >= 0xFE20 && c <= 0xFE2F))
      return shown + " contains " + u_plus(c) + ", a combining mark (write the precomposed character)";
  }
  if (is_space(first)) return shown + " begins with whitespace (" + u_plus(first) + ")";
  if (is_space(last)) return shown + " ends with whitespace (" + u_plus(last) + ")";
  return {};
}

double Scenario::cost(RobotIdx r, SchemaId s) const {
  const auto& o = team[static_cast<std::size_t>(r)].overrides;
  if (auto it = o.find(s); it != o.end() && it->second.cost) return it->second.cost->value;
  return schemas[static_cast<std::size_t>(s)].cost.value;
}

double Scenario::probability(RobotIdx r, SchemaId s) const {
  const auto& o = team[static_cast<std::size_t>(r)].overrides;
  if (auto it = o.find(s); it != o.end() && it->second.probability) return it->second.probability->value;
  return schemas[static_cast<std::size_t>(s)].probability.value;
}

bool Scenario::can_run(RobotIdx r, SchemaId s) const {
  const RobotType& t = robot_types[static_cast<std::size_t>(team[static_cast<std::size_t>(r)].type)];
  if (!std::binary_search(t.schemas.begin(), t.schemas.end(), s)) return false;
  for (SensorId e : schemas[static_cast<std::size_t>(s)].sensors)
    if (!std::binary_search(t.sensors.begin(), t.sensors.end(), e)) return false;
  return true;
}

}  // namespace asymtre::core
