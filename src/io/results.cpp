#include "orient/results.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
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

std::optional<double> optional_number(const Json& p, const char* key, const std::string& field,
                                      const JsonContext& ctx) {
  const Json* v = io::member(p, key);
  if (!v) return std::nullopt;
  return io::to_number(*v, field + "." + key, ctx);
}

std::optional<double> optional_angle(const Json& p, const char* key, const std::string& field,
                                     const JsonContext& ctx) {
  const Json* v = io::member(p, key);
  if (!v) return std::nullopt;
  return io::to_angle_deg(*v, field + "." + key, ctx);
}

std::optional<double> optional_non_negative(const Json& p, const char* key,
                                            const std::string& field, const JsonContext& ctx) {
  const std::optional<double> v = optional_number(p, key, field, ctx);
  if (v && *v < 0.0) ctx.fail(field + "." + key, "must be >= 0, got " + Json(*v).dump());
  return v;
}

const Json& required(const Json& p, const char* key, const std::string& field,
                     const JsonContext& ctx) {
  const Json* v = io::member(p, key);
  if (!v) ctx.fail(field + "." + key, "missing");
  return *v;
}

PersonEstimate parse_person(const Json& p, const std::string& field, const JsonContext& ctx) {
  if (!p.is_object()) ctx.fail(field, "expected an object, got " + io::describe(p));
  PersonEstimate out;
  out.track_id = static_cast<int>(
      io::to_integer(required(p, "track_id", field, ctx), field + ".track_id", ctx,
                     std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  out.target = io::to_bool(required(p, "target", field, ctx), field + ".target", ctx);
  out.bbox = io::to_box(required(p, "bbox", field, ctx), field + ".bbox", ctx,
                        /*allow_empty=*/true);
  out.position_m = io::to_vec3(required(p, "position_m", field, ctx), field + ".position_m", ctx);
  out.orientation_deg = optional_angle(p, "orientation_deg", field, ctx);
  if (const Json* v = io::member(p, "world_position_m"))
    out.world_position_m = io::to_vec3(*v, field + ".world_position_m", ctx);
  out.world_yaw_deg = optional_angle(p, "world_yaw_deg", field, ctx);
  out.orientation_std_deg = optional_non_negative(p, "orientation_std_deg", field, ctx);
  out.measured_orientation_deg = optional_angle(p, "measured_orientation_deg", field, ctx);
  out.walking_direction_deg = optional_angle(p, "walking_direction_deg", field, ctx);
  out.speed_mps = optional_non_negative(p, "speed_mps", field, ctx);
  return out;
}

OrderedJson angle_or_null(const std::optional<double>& a, std::int64_t frame,
                          const std::string& field) {
  return a ? io::angle_value(*a, frame, field) : OrderedJson(nullptr);
}

OrderedJson non_negative_or_null(const std::optional<double>& v, std::int64_t frame,
                                 const std::string& field) {
  if (!v) return nullptr;
  if (*v < 0.0) io::reject_value(frame, field + " must be >= 0");
  return io::finite_number(*v, frame, field);
}

}  // namespace

bool PersonEstimate::operator==(const PersonEstimate& o) const {
  return track_id == o.track_id && target == o.target && bbox == o.bbox &&
         position_m == o.position_m && orientation_deg == o.orientation_deg &&
         world_position_m == o.world_position_m && world_yaw_deg == o.world_yaw_deg &&
         orientation_std_deg == o.orientation_std_deg &&
         measured_orientation_deg == o.measured_orientation_deg &&
         walking_direction_deg == o.walking_direction_deg && speed_mps == o.speed_mps;
}

std::string format_result_line(const FrameResult& result) {
  const std::int64_t f = result.frame;
  if (f < 0) io::reject_value(f, "frame number must be >= 0");
  OrderedJson persons = OrderedJson::array();
  for (const PersonEstimate& p : result.persons) {
    if (p.bbox.w < 0.0 || p.bbox.h < 0.0) io::reject_value(f, "bbox width and height must be >= 0");
    OrderedJson o;
    o["track_id"] = p.track_id;
    o["target"] = p.target;
    o["bbox"] = io::box_value(p.bbox, f, "bbox");
    o["position_m"] = io::vec3_value(p.position_m, f, "position_m");
    o["orientation_deg"] = angle_or_null(p.orientation_deg, f, "orientation_deg");
    o["world_position_m"] = p.world_position_m
                                ? io::vec3_value(*p.world_position_m, f, "world_position_m")
                                : OrderedJson(nullptr);
    o["world_yaw_deg"] = angle_or_null(p.world_yaw_deg, f, "world_yaw_deg");
    o["orientation_std_deg"] =
        non_negative_or_null(p.orientation_std_deg, f, "orientation_std_deg");
    o["measured_orientation_deg"] =
        angle_or_null(p.measured_orientation_deg, f, "measured_orientation_deg");
    o["walking_direction_deg"] = angle_or_null(p.walking_direction_deg, f, "walking_direction_deg");
    o["speed_mps"] = non_negative_or_null(p.speed_mps, f, "speed_mps");
    persons.push_back(std::move(o));
  }
  OrderedJson line;
  line["frame"] = f;
  line["timestamp_s"] = result.timestamp_s
                            ? io::finite_number(*result.timestamp_s, f, "timestamp_s")
                            : OrderedJson(nullptr);
  line["persons"] = std::move(persons);
  return io::dump_spaced(line);
}

FrameResult parse_result_line(const std::string& line, const std::string& source, int line_number) {
  const JsonContext ctx{source, line_number};
  const Json j = io::parse_object(line, ctx);
  FrameResult out;
  const Json* frame = io::member(j, "frame");
  if (!frame) ctx.fail("frame", "missing");
  out.frame = io::to_integer(*frame, "frame", ctx, 0);
  if (const Json* t = io::member(j, "timestamp_s"))
    out.timestamp_s = io::to_number(*t, "timestamp_s", ctx);
  const Json* persons = io::member(j, "persons");
  if (!persons) ctx.fail("persons", "missing");
  if (!persons->is_array()) ctx.fail("persons", "expected an array, got " + io::describe(*persons));
  out.persons.reserve(persons->size());
  for (std::size_t i = 0; i < persons->size(); ++i)
    out.persons.push_back(parse_person((*persons)[i], "persons[" + std::to_string(i) + "]", ctx));
  return out;
}

std::vector<FrameResult> read_results(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BadInput(path, "cannot open file");
  std::vector<FrameResult> results;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    results.push_back(parse_result_line(line, path, n));
  }
  if (in.bad()) throw BadInput(path, "read error after line " + std::to_string(n));
  return results;
}

ResultWriter::ResultWriter(const std::string& path) : path_(path) {
  if (path == "-") {
    fd_ = STDOUT_FILENO;
    return;
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) throw BadInput(path, std::string("cannot create file: ") + std::strerror(errno));
}

ResultWriter::~ResultWriter() {
  if (fd_ != STDOUT_FILENO) ::close(fd_);
}

void ResultWriter::write(const FrameResult& result) {
  const std::string line = format_result_line(result) + '\n';
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    const int error = n < 0 ? errno : ENOSPC;  // 0 bytes written: nothing more fits
    // A partial line would make the file unreadable: cut it (fails harmlessly on pipes and
    // devices, where nothing can be taken back).
    if (done > 0 && ::ftruncate(fd_, static_cast<off_t>(bytes_)) == 0)
      ::lseek(fd_, static_cast<off_t>(bytes_), SEEK_SET);
    throw BadInput(path_, "write failed after " + std::to_string(lines_) +
                              " lines: " + std::strerror(error));
  }
  bytes_ += line.size();
  ++lines_;
}

}  // namespace orient
