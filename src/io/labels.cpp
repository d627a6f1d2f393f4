#include "orient/labels.hpp"

#include <fstream>
#include <limits>
#include <string>

#include "json_io.hpp"
#include "orient/error.hpp"

namespace orient {
namespace {

using io::Json;
using io::JsonContext;
using io::OrderedJson;

PersonLabel parse_person(const Json& p, const std::string& field, const JsonContext& ctx) {
  if (!p.is_object()) ctx.fail(field, "expected an object, got " + io::describe(p));
  PersonLabel out;
  const Json* id = io::member(p, "id");
  if (!id) ctx.fail(field + ".id", "missing (every person needs an integer id)");
  out.id = static_cast<int>(io::to_integer(*id, field + ".id", ctx, std::numeric_limits<int>::min(),
                                           std::numeric_limits<int>::max()));
  if (const Json* v = io::member(p, "bbox"))
    out.bbox = io::to_box(*v, field + ".bbox", ctx, /*allow_empty=*/false);
  if (const Json* v = io::member(p, "position_m"))
    out.position_m = io::to_vec3(*v, field + ".position_m", ctx);
  if (const Json* v = io::member(p, "orientation_deg"))
    out.orientation_deg = io::to_angle_deg(*v, field + ".orientation_deg", ctx);
  if (const Json* v = io::member(p, "walking"))
    out.walking = io::to_bool(*v, field + ".walking", ctx);
  if (const Json* v = io::member(p, "world_position_m"))
    out.world_position_m = io::to_vec3(*v, field + ".world_position_m", ctx);
  if (const Json* v = io::member(p, "world_yaw_deg"))
    out.world_yaw_deg = io::to_angle_deg(*v, field + ".world_yaw_deg", ctx);
  if (const Json* v = io::member(p, "joints")) {
    if (!v->is_object())
      ctx.fail(field + ".joints", "expected an object {name: [x, y, z]}, got " + io::describe(*v));
    for (const auto& [name, pos] : v->items())
      out.joints[name] = io::to_vec3(pos, field + ".joints." + name, ctx);
  }
  if (const Json* v = io::member(p, "gesture"))
    out.gesture = static_cast<int>(io::to_integer(*v, field + ".gesture", ctx,
                                                  std::numeric_limits<int>::min(),
                                                  std::numeric_limits<int>::max()));
  return out;
}

template <typename T, typename F>
OrderedJson optional_value(const std::optional<T>& v, F&& to_json) {
  return v ? to_json(*v) : OrderedJson(nullptr);
}

}  // namespace

bool PersonLabel::operator==(const PersonLabel& o) const {
  return id == o.id && bbox == o.bbox && position_m == o.position_m &&
         orientation_deg == o.orientation_deg && walking == o.walking &&
         world_position_m == o.world_position_m && world_yaw_deg == o.world_yaw_deg &&
         joints == o.joints && gesture == o.gesture;
}

FrameLabel parse_label_line(const std::string& line, const std::string& source, int line_number) {
  const JsonContext ctx{source, line_number};
  const Json j = io::parse_object(line, ctx);
  FrameLabel out;
  const Json* frame = io::member(j, "frame");
  if (!frame) ctx.fail("frame", "missing (every line needs the frame number)");
  out.frame = io::to_integer(*frame, "frame", ctx, 0);
  const Json* persons = io::member(j, "persons");
  if (!persons) ctx.fail("persons", "missing (use [] for a frame with nobody in it)");
  if (!persons->is_array()) ctx.fail("persons", "expected an array, got " + io::describe(*persons));
  out.persons.reserve(persons->size());
  for (std::size_t i = 0; i < persons->size(); ++i)
    out.persons.push_back(parse_person((*persons)[i], "persons[" + std::to_string(i) + "]", ctx));
  return out;
}

std::string format_label_line(const FrameLabel& label) {
  const std::int64_t f = label.frame;
  if (f < 0) io::reject_value(f, "frame number must be >= 0");
  OrderedJson persons = OrderedJson::array();
  for (const PersonLabel& p : label.persons) {
    OrderedJson o;
    o["id"] = p.id;
    if (p.bbox && p.bbox->empty()) io::reject_value(f, "bbox width and height must be positive");
    o["bbox"] = optional_value(p.bbox, [&](const Box& b) { return io::box_value(b, f, "bbox"); });
    o["position_m"] = optional_value(
        p.position_m, [&](const Eigen::Vector3d& v) { return io::vec3_value(v, f, "position_m"); });
    o["orientation_deg"] = optional_value(
        p.orientation_deg, [&](double a) { return io::angle_value(a, f, "orientation_deg"); });
    o["walking"] = optional_value(p.walking, [](bool w) { return OrderedJson(w); });
    o["world_position_m"] = optional_value(p.world_position_m, [&](const Eigen::Vector3d& v) {
      return io::vec3_value(v, f, "world_position_m");
    });
    o["world_yaw_deg"] = optional_value(
        p.world_yaw_deg, [&](double a) { return io::angle_value(a, f, "world_yaw_deg"); });
    if (p.joints.empty()) {
      o["joints"] = nullptr;
    } else {
      OrderedJson joints = OrderedJson::object();
      for (const auto& [name, pos] : p.joints)
        joints[name] = io::vec3_value(pos, f, "joints." + name);
      o["joints"] = std::move(joints);
    }
    o["gesture"] = optional_value(p.gesture, [](int g) { return OrderedJson(g); });
    persons.push_back(std::move(o));
  }
  OrderedJson line;
  line["frame"] = f;
  line["persons"] = std::move(persons);
  return io::dump_spaced(line);
}

std::map<std::int64_t, FrameLabel> read_labels(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(path, "cannot open file");
  std::map<std::int64_t, FrameLabel> labels;
  std::map<std::int64_t, int> line_of;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    FrameLabel label = parse_label_line(line, path, n);
    const auto [it, inserted] = line_of.emplace(label.frame, n);
    if (!inserted)
      throw BadInput(path, "line " + std::to_string(n) + ": frame " + std::to_string(label.frame) +
                               " is already labelled on line " + std::to_string(it->second));
    labels.emplace(label.frame, std::move(label));
  }
  if (in.bad()) throw BadInput(path, "read error after line " + std::to_string(n));
  return labels;
}

}  // namespace orient
