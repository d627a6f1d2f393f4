#pragma once
// Internal: typed access to one JSON Lines record, with errors that name the line and the field,
// and the writer shared by labels.jsonl and the run output. nlohmann-json stays behind src/.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "orient/box.hpp"
#include "orient/error.hpp"

namespace orient::io {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;  // writes keys in the contract's order

/// Where a record came from, for error messages: BadInput(source, "line N: field: what").
struct JsonContext {
  const std::string& source;
  int line_number;

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    std::string reason = "line " + std::to_string(line_number) + ": ";
    if (!field.empty()) reason += field + ": ";
    throw BadInput(source, reason + what);
  }
};

/// "string \"left\"", "array", ... : what a wrong value is, for the message.
inline std::string describe(const Json& j) {
  std::string text = j.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  switch (j.type()) {
    case Json::value_t::string:
      return "string " + text;
    case Json::value_t::boolean:
      return "boolean " + text;
    case Json::value_t::array:
      return "array " + text;
    case Json::value_t::object:
      return "object";
    case Json::value_t::null:
      return "null";
    default:
      return text;
  }
}

/// Parses a whole line as one JSON object.
inline Json parse_object(const std::string& line, const JsonContext& ctx) {
  Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) ctx.fail("", "not valid JSON");
  if (!j.is_object()) ctx.fail("", "expected a JSON object, got " + describe(j));
  return j;
}

/// The member `key`, or nullptr when absent or null (null means "not given").
inline const Json* member(const Json& obj, const char* key) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return nullptr;
  return &*it;
}

inline double to_number(const Json& j, const std::string& field, const JsonContext& ctx) {
  if (!j.is_number()) ctx.fail(field, "expected a number, got " + describe(j));
  return j.get<double>();
}

inline std::int64_t to_integer(const Json& j, const std::string& field, const JsonContext& ctx,
                               std::int64_t min_value = std::numeric_limits<std::int64_t>::min(),
                               std::int64_t max_value = std::numeric_limits<std::int64_t>::max()) {
  if (!j.is_number_integer()) ctx.fail(field, "expected an integer, got " + describe(j));
  if (j.is_number_unsigned() &&
      j.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    ctx.fail(field, "integer " + j.dump() + " is out of range");
  const std::int64_t v = j.get<std::int64_t>();
  if (v < min_value || v > max_value)
    ctx.fail(field, "integer " + std::to_string(v) + " is out of range [" +
                        std::to_string(min_value) + ", " + std::to_string(max_value) + "]");
  return v;
}

inline bool to_bool(const Json& j, const std::string& field, const JsonContext& ctx) {
  if (!j.is_boolean()) ctx.fail(field, "expected true or false, got " + describe(j));
  return j.get<bool>();
}

/// An angle in degrees, which the contract requires in (-180, 180].
inline double to_angle_deg(const Json& j, const std::string& field, const JsonContext& ctx) {
  const double a = to_number(j, field, ctx);
  if (!(a > -180.0 && a <= 180.0)) ctx.fail(field, j.dump() + " is outside (-180, 180] degrees");
  return a;
}

inline Eigen::Vector3d to_vec3(const Json& j, const std::string& field, const JsonContext& ctx) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    ctx.fail(field, "expected 3 numbers [x, y, z], got " + describe(j));
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

/// [x, y, w, h] in pixels with w, h > 0 (or >= 0 when `allow_empty`).
inline Box to_box(const Json& j, const std::string& field, const JsonContext& ctx,
                  bool allow_empty) {
  if (!j.is_array() || j.size() != 4 || !j[0].is_number() || !j[1].is_number() ||
      !j[2].is_number() || !j[3].is_number())
    ctx.fail(field, "expected 4 numbers [x, y, w, h], got " + describe(j));
  const Box b{j[0].get<double>(), j[1].get<double>(), j[2].get<double>(), j[3].get<double>()};
  if (allow_empty ? (b.w < 0.0 || b.h < 0.0) : (b.w <= 0.0 || b.h <= 0.0))
    ctx.fail(field, std::string("width and height must be ") +
                        (allow_empty ? "non-negative" : "positive") + ", got " + j.dump());
  return b;
}

// ---- writing ----------------------------------------------------------------------------------

/// Thrown by the writers for a value the contract cannot represent; `what` names the field.
[[noreturn]] inline void reject_value(std::int64_t frame, const std::string& what) {
  throw BadInput("frame " + std::to_string(frame), what);
}

inline OrderedJson finite_number(double v, std::int64_t frame, const std::string& field) {
  if (!std::isfinite(v)) reject_value(frame, field + " is not finite (use null for unknown)");
  return v;
}

inline OrderedJson angle_value(double a, std::int64_t frame, const std::string& field) {
  if (!(a > -180.0 && a <= 180.0))
    reject_value(frame, field + " = " + OrderedJson(a).dump() + " is outside (-180, 180] degrees");
  return a;
}

inline OrderedJson vec3_value(const Eigen::Vector3d& v, std::int64_t frame,
                              const std::string& field) {
  return OrderedJson::array({finite_number(v.x(), frame, field), finite_number(v.y(), frame, field),
                             finite_number(v.z(), frame, field)});
}

inline OrderedJson box_value(const Box& b, std::int64_t frame, const std::string& field) {
  return OrderedJson::array({finite_number(b.x, frame, field), finite_number(b.y, frame, field),
                             finite_number(b.w, frame, field), finite_number(b.h, frame, field)});
}

/// One line in the contract's layout: `{"frame": 12, "persons": [...]}` (", " and ": "
/// separators, as Python's json.dumps writes them). Numbers are nlohmann's shortest
/// representation that reads back to the same double, so write + read is exact.
inline void dump_spaced(const OrderedJson& j, std::string& out) {
  if (j.is_object()) {
    out += '{';
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      if (!first) out += ", ";
      first = false;
      out += OrderedJson(key).dump();
      out += ": ";
      dump_spaced(value, out);
    }
    out += '}';
  } else if (j.is_array()) {
    out += '[';
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i > 0) out += ", ";
      dump_spaced(j[i], out);
    }
    out += ']';
  } else {
    out += j.dump();
  }
}

inline std::string dump_spaced(const OrderedJson& j) {
  std::string out;
  dump_spaced(j, out);
  return out;
}

}  // namespace orient::io
