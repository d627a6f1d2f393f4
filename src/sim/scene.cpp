#include "orient/sim/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "orient/error.hpp"

namespace orient::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& field, const char* why) {
  if (!ok) throw InvalidParams(fmt::format("SceneParams::{} {}", field, why));
}

void require_range(double lo, double hi, const char* name) {
  require(std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && lo <= hi, name,
          "range must be positive with min <= max");
}

// Draws from std::mt19937_64 by formulas of our own: the standard distributions differ between
// standard libraries, which would make scenes platform-dependent.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(gen_() >> 11) * 0x1.0p-53;
  }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(gen_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[static_cast<std::size_t>(integer(0, static_cast<int>(v.size()) - 1))];
  }
  // A colour near c: overall brightness within +-amount and a little per channel.
  cv::Vec3b near(const cv::Vec3b& c, double amount = 0.1) {
    const double gain = uniform(1.0 - amount, 1.0 + amount);
    cv::Vec3b out;
    for (int i = 0; i < 3; ++i)
      out[i] = cv::saturate_cast<std::uint8_t>(c[i] * gain * uniform(0.95, 1.05));
    return out;
  }

 private:
  std::mt19937_64 gen_;
};

Material material(const cv::Vec3b& colour, double ir, Texture texture = Texture::plain,
                  const cv::Vec3b& colour2 = {40, 40, 40}) {
  Material m;
  m.colour_bgr = colour;
  m.colour2_bgr = colour2;
  m.ir_albedo = static_cast<float>(ir);
  m.texture = texture;
  return m;
}

// Colour ranges of the things in a room.
const std::vector<cv::Vec3b> kWoods = {
    {60, 105, 150}, {40, 70, 110}, {100, 150, 190}, {30, 50, 80}, {120, 170, 200}};
const std::vector<cv::Vec3b> kSofas = {{50, 50, 50}, {80, 45, 30}, {40, 55, 85},
                                       {45, 70, 45}, {30, 30, 35}, {70, 60, 110}};
const std::vector<cv::Vec3b> kCoats = {{70, 40, 20}, {120, 160, 190}, {30, 30, 150},
                                       {25, 25, 25}, {50, 90, 50},    {110, 110, 110}};
const std::vector<cv::Vec3b> kBright = {{230, 230, 230}, {200, 220, 235}, {150, 150, 150},
                                        {60, 60, 60},    {40, 120, 200},  {170, 100, 40}};
const std::vector<cv::Vec3b> kLeaves = {{40, 110, 40}, {30, 90, 50}, {60, 140, 70}, {35, 80, 30}};
const std::vector<cv::Vec3b> kPots = {{50, 90, 170}, {220, 220, 220}, {90, 90, 90}, {40, 60, 120}};

cv::Vec3b darker(const cv::Vec3b& c, double f) {
  return {cv::saturate_cast<std::uint8_t>(c[0] * f), cv::saturate_cast<std::uint8_t>(c[1] * f),
          cv::saturate_cast<std::uint8_t>(c[2] * f)};
}

// Adds the solids of one item in its own frame: x right, y forward (its front), z up, origin on
// the floor at its footprint's centre.
class ItemBuilder {
 public:
  ItemBuilder(Solids& out, SceneItem item, const Vector2d& centre_m, double yaw_rad)
      : out_(out), item_(item), origin_(centre_m.x(), centre_m.y(), 0.0) {
    rot_ = Eigen::AngleAxisd(yaw_rad, Vector3d::UnitZ()).toRotationMatrix();
  }

  // Box with half extents `half` along the item's axes, turned by yaw_rad about its vertical.
  void box(const Vector3d& centre, const Vector3d& half, const Material& m, double yaw_rad = 0.0) {
    const Matrix3d r = rot_ * Eigen::AngleAxisd(yaw_rad, Vector3d::UnitZ()).toRotationMatrix();
    add(Shape::box, centre, r * half.asDiagonal(), m);
  }
  void ellipsoid(const Vector3d& centre, const Vector3d& half, const Material& m,
                 double yaw_rad = 0.0) {
    const Matrix3d r = rot_ * Eigen::AngleAxisd(yaw_rad, Vector3d::UnitZ()).toRotationMatrix();
    add(Shape::ellipsoid, centre, r * half.asDiagonal(), m);
  }
  void capsule(const Vector3d& a, const Vector3d& b, double ra, double rb, const Material& m) {
    Primitive p = base(m);
    p.shape = Shape::capsule;
    p.p0 = to_world(a);
    p.p1 = to_world(b);
    p.r0 = ra;
    p.r1 = rb;
    p.axes = rot_;
    out_.push_back(p);
  }

 private:
  Primitive base(const Material& m) const {
    Primitive p;
    p.material = m;
    p.owner = 0;
    p.part = static_cast<int>(item_);
    return p;
  }
  void add(Shape shape, const Vector3d& centre, const Matrix3d& axes, const Material& m) {
    Primitive p = base(m);
    p.shape = shape;
    p.p0 = to_world(centre);
    p.axes = axes;
    out_.push_back(p);
  }
  Vector3d to_world(const Vector3d& local) const { return origin_ + rot_ * local; }

  Solids& out_;
  SceneItem item_;
  Vector3d origin_;
  Matrix3d rot_;
};

// An item ready to be placed: its footprint size and how to build it.
struct Plan {
  SceneItem item;
  Vector2d half_size_m;
  std::function<void(ItemBuilder&, Rng&)> build;
};

Plan plan_table(Rng& rng) {
  const double w = rng.uniform(0.8, 1.6), d = rng.uniform(0.6, 0.9), h = rng.uniform(0.72, 0.77);
  const Material wood = material(rng.near(rng.pick(kWoods)), rng.uniform(0.4, 0.6), Texture::wood,
                                 darker(rng.pick(kWoods), 0.6));
  return {SceneItem::table, {w / 2, d / 2}, [=](ItemBuilder& b, Rng& r) {
            b.box({0, 0, h - 0.015}, {w / 2, d / 2, 0.015}, wood);
            const double leg = (h - 0.03) / 2;
            for (const double sx : {-1.0, 1.0})
              for (const double sy : {-1.0, 1.0})
                b.box({sx * (w / 2 - 0.06), sy * (d / 2 - 0.06), leg}, {0.025, 0.025, leg}, wood);
            if (r.chance(0.6))  // a closed laptop or a book
              b.box({r.uniform(-w / 4, w / 4), r.uniform(-d / 6, d / 6), h + 0.012},
                    {0.16, 0.11, 0.012}, material(r.pick(kBright), 0.5), r.uniform(-0.5, 0.5));
            if (r.chance(0.5)) {  // a mug
              const Vector3d at(r.uniform(-w / 3, w / 3), r.uniform(-d / 4, d / 4), h + 0.04);
              b.capsule(at, at + Vector3d(0, 0, 0.03), 0.04, 0.04, material(r.pick(kBright), 0.6));
            }
          }};
}

Plan plan_sofa(Rng& rng) {
  const double w = rng.uniform(1.5, 2.2), d = rng.uniform(0.82, 0.95);
  const cv::Vec3b c = rng.near(rng.pick(kSofas));
  const Material cloth = material(c, rng.uniform(0.1, 0.3), Texture::fabric, darker(c, 0.7));
  const Material legs = material({25, 25, 25}, 0.2);
  return {SceneItem::sofa, {w / 2, d / 2}, [=](ItemBuilder& b, Rng& r) {
            const double arm = 0.2, back = 0.22;
            b.box({0, 0, 0.05}, {w / 2 - 0.05, d / 2 - 0.05, 0.05}, legs);
            b.box({0, back / 2, 0.275}, {w / 2 - arm, (d - back) / 2, 0.175}, cloth);
            b.box({0, -d / 2 + back / 2, 0.475}, {w / 2, back / 2, 0.375}, cloth);
            for (const double s : {-1.0, 1.0})
              b.box({s * (w / 2 - arm / 2), 0, 0.36}, {arm / 2, d / 2, 0.26}, cloth);
            const int cushions = r.integer(2, 3);
            const double cw = (w - 2 * arm) / cushions;
            for (int i = 0; i < cushions; ++i)
              b.ellipsoid({-w / 2 + arm + cw * (i + 0.5), -d / 2 + back + 0.08, 0.63},
                          {cw / 2 - 0.01, 0.09, 0.17}, cloth);
          }};
}

Plan plan_cabinet(Rng& rng) {
  const double w = rng.uniform(0.5, 1.0), d = rng.uniform(0.4, 0.6), h = rng.uniform(0.8, 2.0);
  const bool white = rng.chance(0.4);
  const Material body = white ? material(rng.near({225, 225, 225}, 0.05), 0.75)
                              : material(rng.near(rng.pick(kWoods)), 0.5, Texture::wood,
                                         darker(rng.pick(kWoods), 0.6));
  return {SceneItem::cabinet, {w / 2, d / 2 + 0.04}, [=](ItemBuilder& b, Rng&) {
            b.box({0, 0, h / 2}, {w / 2, d / 2, h / 2}, body);
            const int doors = w > 0.7 ? 2 : 1;
            const double dw = w / doors;
            const Material metal = material({170, 170, 170}, 0.6);
            for (int i = 0; i < doors; ++i) {
              const double x = -w / 2 + dw * (i + 0.5);
              b.box({x, d / 2 + 0.008, h / 2 + 0.02}, {dw / 2 - 0.006, 0.008, h / 2 - 0.03}, body);
              const double hx = x + (i == 0 && doors == 2 ? 1 : -1) * (dw / 2 - 0.05);
              b.capsule({hx, d / 2 + 0.03, h / 2 + 0.0}, {hx, d / 2 + 0.03, h / 2 + 0.12}, 0.008,
                        0.008, metal);
            }
          }};
}

Plan plan_shelf(Rng& rng) {
  const double w = rng.uniform(0.8, 1.2), d = rng.uniform(0.28, 0.4), h = rng.uniform(1.5, 2.0);
  const Material board =
      material(rng.near(rng.pick(kWoods)), 0.5, Texture::wood, darker(rng.pick(kWoods), 0.6));
  return {SceneItem::shelf, {w / 2, d / 2}, [=](ItemBuilder& b, Rng& r) {
            const double t = 0.018;
            for (const double s : {-1.0, 1.0})
              b.box({s * (w / 2 - t / 2), 0, h / 2}, {t / 2, d / 2, h / 2}, board);
            b.box({0, -d / 2 + 0.005, h / 2}, {w / 2 - t, 0.005, h / 2}, board);
            const int levels = r.integer(4, 5);
            const double gap = (h - t) / levels;
            for (int i = 0; i <= levels; ++i)
              b.box({0, 0, t / 2 + i * gap}, {w / 2 - t, d / 2, t / 2}, board);
            // Books in blocks of one colour, some shelves half empty.
            for (int i = 0; i < levels; ++i) {
              double x = -w / 2 + t + r.uniform(0.0, 0.1);
              const double floor_z = t + i * gap;
              while (true) {
                const double bw = r.uniform(0.06, 0.28);
                if (x + bw > w / 2 - t) break;
                if (r.chance(0.8)) {
                  const double bh = r.uniform(0.5, 0.9) * (gap - t);
                  const double bd = r.uniform(0.6, 0.9) * d;
                  b.box({x + bw / 2, d / 2 - bd / 2 - 0.01, floor_z + bh / 2},
                        {bw / 2, bd / 2, bh / 2},
                        material(r.near(r.pick(kBright), 0.3), r.uniform(0.3, 0.7)));
                }
                x += bw + r.uniform(0.0, 0.08);
              }
            }
          }};
}

Plan plan_coat_stand(Rng& rng) {
  const double h = rng.uniform(1.7, 1.9);
  const bool coat = rng.chance(0.8), second = rng.chance(0.3);
  const cv::Vec3b pole_c = rng.near(rng.pick(kWoods));
  const cv::Vec3b coat_c = rng.near(rng.pick(kCoats), 0.15);
  const cv::Vec3b coat2_c = rng.near(rng.pick(kCoats), 0.15);
  return {SceneItem::coat_stand, {0.32, 0.32}, [=](ItemBuilder& b, Rng& r) {
            const Material pole = material(pole_c, 0.45);
            const int feet = r.integer(3, 4);
            const double turn = r.uniform(0.0, 2 * kPi);
            for (int i = 0; i < feet; ++i) {
              const double a = turn + 2 * kPi * i / feet;
              b.capsule({0, 0, 0.03}, {0.26 * std::cos(a), 0.26 * std::sin(a), 0.02}, 0.022, 0.02,
                        pole);
            }
            b.capsule({0, 0, 0.03}, {0, 0, h}, 0.02, 0.017, pole);
            b.ellipsoid({0, 0, h + 0.02}, {0.035, 0.035, 0.035}, pole);
            const int hooks = r.integer(4, 6);
            for (int i = 0; i < hooks; ++i) {
              const double a = turn + 2 * kPi * (i + 0.5) / hooks;
              b.capsule({0, 0, h - 0.1}, {0.12 * std::cos(a), 0.12 * std::sin(a), h - 0.03}, 0.01,
                        0.008, pole);
            }
            // A coat hangs from a hook: a long body under shoulders, facing out from the pole.
            auto hang = [&](double a, const cv::Vec3b& c, double length) {
              const Material cloth =
                  material(c, r.uniform(0.25, 0.6), Texture::fabric, darker(c, 0.75));
              const Vector3d out(std::cos(a), std::sin(a), 0), side(-std::sin(a), std::cos(a), 0);
              const Vector3d top = Vector3d(0, 0, h - 0.06) + 0.14 * out;
              b.capsule(top - 0.17 * side - Vector3d(0, 0, 0.08),
                        top + 0.17 * side - Vector3d(0, 0, 0.08), 0.07, 0.07, cloth);
              b.ellipsoid(top + 0.03 * out - Vector3d(0, 0, 0.1 + length / 2),
                          {0.21, 0.1, length / 2}, cloth, a - kPi / 2);
            };
            if (coat) hang(turn + 2 * kPi * 0.5 / hooks, coat_c, r.uniform(0.7, 1.0));
            if (coat && second) hang(turn + 2 * kPi * 2.5 / hooks, coat2_c, r.uniform(0.6, 0.9));
          }};
}

Plan plan_chair(Rng& rng) {
  const double seat = rng.uniform(0.42, 0.48), w = rng.uniform(0.4, 0.48);
  const bool wooden = rng.chance(0.6);
  const Material frame = wooden ? material(rng.near(rng.pick(kWoods)), 0.5, Texture::wood,
                                           darker(rng.pick(kWoods), 0.6))
                                : material(rng.near(rng.pick(kBright)), 0.55);
  return {
      SceneItem::chair, {w / 2 + 0.03, w / 2 + 0.03}, [=](ItemBuilder& b, Rng& r) {
        const double l = w / 2 - 0.03;
        for (const double sx : {-1.0, 1.0})
          for (const double sy : {-1.0, 1.0})
            b.capsule({sx * l, sy * l, 0.016}, {sx * l, sy * l, seat - 0.02}, 0.016, 0.014, frame);
        b.box({0, 0, seat}, {w / 2, w / 2, 0.02}, frame);
        const double top = seat + r.uniform(0.38, 0.48);
        for (const double sx : {-1.0, 1.0})
          b.capsule({sx * l, -l, seat}, {sx * l, -l - 0.03, top}, 0.014, 0.014, frame);
        b.box({0, -l - 0.025, top - 0.1}, {w / 2 - 0.01, 0.012, 0.1}, frame);
        if (r.chance(0.4)) {
          const cv::Vec3b c = r.near(r.pick(kSofas));
          b.box({0, 0.01, seat + 0.04}, {w / 2 - 0.03, w / 2 - 0.04, 0.025},
                material(c, 0.3, Texture::fabric, darker(c, 0.7)));
        }
      }};
}

Plan plan_plant(Rng& rng) {
  const double h = rng.uniform(1.2, 1.9), spread = rng.uniform(0.2, 0.38);
  const double pot_r = rng.uniform(0.1, 0.15), pot_h = rng.uniform(0.3, 0.45);
  return {SceneItem::plant, {spread + 0.2, spread + 0.2}, [=](ItemBuilder& b, Rng& r) {
            b.capsule({0, 0, pot_r}, {0, 0, pot_h}, pot_r, pot_r * 1.25,
                      material(r.near(r.pick(kPots)), r.uniform(0.4, 0.6)));
            const Material stem = material({30, 60, 90}, 0.4);
            const Vector3d crown(r.uniform(-0.05, 0.05), r.uniform(-0.05, 0.05), 0.8 * h);
            b.capsule({0, 0, pot_h}, crown, 0.022, 0.015, stem);
            const int blobs = r.integer(7, 13);
            for (int i = 0; i < blobs; ++i) {
              const double a = r.uniform(0.0, 2 * kPi), rad = r.uniform(0.0, spread);
              const double z = r.uniform(0.5 * h, h - 0.1);
              const Vector3d half(r.uniform(0.08, 0.2), r.uniform(0.08, 0.2),
                                  r.uniform(0.06, 0.14));
              // Foliage reflects the near infrared strongly.
              b.ellipsoid({rad * std::cos(a), rad * std::sin(a), z}, half,
                          material(r.near(r.pick(kLeaves), 0.2), r.uniform(0.6, 0.8)),
                          r.uniform(0.0, kPi));
            }
          }};
}

Plan plan_floor_lamp(Rng& rng) {
  const double h = rng.uniform(1.45, 1.8);
  return {SceneItem::floor_lamp, {0.23, 0.23}, [=](ItemBuilder& b, Rng& r) {
            const Material metal = material(r.near(r.pick(kBright)), 0.55);
            b.ellipsoid({0, 0, 0.025}, {0.15, 0.15, 0.025}, metal);
            b.capsule({0, 0, 0.05}, {0, 0, h - 0.15}, 0.013, 0.012, metal);
            // A drum or globe shade (a cone with sharp rims is not among the shapes).
            const double shade_r = r.uniform(0.15, 0.22), shade_h = r.uniform(0.1, 0.2);
            b.ellipsoid(
                {0, 0, h - shade_h}, {shade_r, shade_r, shade_h},
                material(r.near({200, 228, 240}, 0.05), 0.75, Texture::fabric, {180, 210, 225}));
          }};
}

Plan plan_whiteboard(Rng& rng) {
  const double w = rng.uniform(0.9, 1.5), bh = rng.uniform(0.6, 1.0), top = rng.uniform(1.7, 1.95);
  return {SceneItem::whiteboard, {w / 2 + 0.06, 0.32}, [=](ItemBuilder& b, Rng& r) {
            const Material frame = material({150, 150, 150}, 0.6);
            b.box({0, 0, top - bh / 2}, {w / 2, 0.012, bh / 2}, material({238, 238, 235}, 0.85));
            b.box({0, 0.03, top - bh - 0.02}, {w / 2 - 0.05, 0.03, 0.01}, frame);
            for (const double s : {-1.0, 1.0}) {
              const double x = s * (w / 2 + 0.03);
              b.capsule({x, 0, 0.04}, {x, 0, top + 0.05}, 0.018, 0.016, frame);
              b.capsule({x, -0.3, 0.02}, {x, 0.3, 0.02}, 0.02, 0.02, frame);
            }
            const int lines = r.integer(0, 4);  // writing
            for (int i = 0; i < lines; ++i)
              b.box({r.uniform(-w / 4, w / 4), 0.0125, top - 0.1 - i * 0.12},
                    {r.uniform(0.1, w / 3), 0.001, 0.008}, material({120, 40, 30}, 0.4));
          }};
}

Plan plan_clutter(Clutter kind, Rng& rng) {
  switch (kind) {
    case Clutter::coat_stand:
      return plan_coat_stand(rng);
    case Clutter::chair:
      return plan_chair(rng);
    case Clutter::plant:
      return plan_plant(rng);
    case Clutter::floor_lamp:
      return plan_floor_lamp(rng);
    case Clutter::whiteboard:
      break;
  }
  return plan_whiteboard(rng);
}

// A wall's inner surface: the points origin + s * along (z up), s in [s_min, s_max], facing the
// room along `inward`.
struct WallLine {
  Vector2d origin, along, inward;
  double s_min, s_max;
  double yaw_facing_room() const { return std::atan2(-inward.x(), inward.y()); }
};

Vector3d lift(const Vector2d& v, double z = 0.0) { return {v.x(), v.y(), z}; }

Primitive plane(const Vector3d& point, const Vector3d& normal, const Vector3d& right,
                const Material& m, SceneItem item) {
  Primitive p;
  p.shape = Shape::plane;
  p.p0 = point;
  p.axes.col(0) = right;
  p.axes.col(1) = normal.cross(right);
  p.axes.col(2) = normal;
  p.material = m;
  p.part = static_cast<int>(item);
  return p;
}

bool overlaps(const Footprint& a, const Footprint& b, double margin) {
  // Separating axis test over the four edge directions.
  auto axes = [](const Footprint& f) {
    const double y = f.yaw_deg * kPi / 180.0;
    return std::array<Vector2d, 2>{Vector2d(std::cos(y), std::sin(y)),
                                   Vector2d(-std::sin(y), std::cos(y))};
  };
  const auto aa = axes(a), ba = axes(b);
  const Vector2d d = b.centre_m - a.centre_m;
  for (const auto& axis : {aa[0], aa[1], ba[0], ba[1]}) {
    const double ra = a.half_size_m.x() * std::abs(aa[0].dot(axis)) +
                      a.half_size_m.y() * std::abs(aa[1].dot(axis));
    const double rb = b.half_size_m.x() * std::abs(ba[0].dot(axis)) +
                      b.half_size_m.y() * std::abs(ba[1].dot(axis));
    if (std::abs(d.dot(axis)) > ra + rb + margin) return false;
  }
  return true;
}

class SceneBuilder {
 public:
  SceneBuilder(const SceneParams& params, std::uint64_t seed) : p_(params), rng_(seed) {}

  Scene build() {
    room();
    const std::array<std::pair<bool, Plan (*)(Rng&)>, 4> furniture = {{{p_.table, plan_table},
                                                                       {p_.sofa, plan_sofa},
                                                                       {p_.cabinet, plan_cabinet},
                                                                       {p_.shelf, plan_shelf}}};
    for (const auto& [allowed, plan] : furniture)
      if (allowed && rng_.chance(p_.furniture_probability)) place(plan(rng_), true);
    if (!p_.clutter.empty()) {
      const int n = rng_.integer(p_.min_clutter, p_.max_clutter);
      for (int i = 0; i < n; ++i) place(plan_clutter(rng_.pick(p_.clutter), rng_), false);
    }
    return std::move(scene_);
  }

 private:
  void room() {
    const bool open = rng_.chance(p_.open_probability);
    // A wall's range starts no nearer than `need` (the walk area's side plus its margin).
    auto dist = [&](double lo, double hi, double need) {
      if (open) return rng_.uniform(p_.open_wall_min_m, p_.open_wall_max_m);
      return rng_.uniform(std::max(lo, need), std::max(hi, need));
    };
    const Eigen::AlignedBox2d& walk = p_.walk_area;
    const double m = p_.walk_margin_m;
    const bool any = !walk.isEmpty();
    const double back = dist(p_.back_wall_min_m, p_.back_wall_max_m, any ? walk.max().y() + m : 0);
    const double left = dist(p_.side_wall_min_m, p_.side_wall_max_m, any ? m - walk.min().x() : 0);
    const double right = dist(p_.side_wall_min_m, p_.side_wall_max_m, any ? walk.max().x() + m : 0);
    const double rear = dist(p_.rear_wall_min_m, p_.rear_wall_max_m, any ? m - walk.min().y() : 0);
    scene_.floor_m = Eigen::AlignedBox2d(Vector2d(-left, -rear), Vector2d(right, back));
    scene_.ceiling_m = open ? 0.0 : rng_.uniform(p_.ceiling_min_m, p_.ceiling_max_m);

    const cv::Vec3b floor_c = rng_.near(rng_.pick(p_.floor_colours_bgr));
    const bool wooden = rng_.chance(0.5);
    scene_.solids.push_back(
        plane(Vector3d::Zero(), Vector3d::UnitZ(), Vector3d::UnitX(),
              material(floor_c, rng_.uniform(0.3, 0.6), wooden ? Texture::wood : Texture::fabric,
                       darker(floor_c, wooden ? 0.7 : 0.85)),
              SceneItem::floor));
    if (!open)
      scene_.solids.push_back(plane({0, 0, scene_.ceiling_m}, -Vector3d::UnitZ(), Vector3d::UnitX(),
                                    material(rng_.near({235, 235, 235}, 0.03), 0.8),
                                    SceneItem::ceiling));
    const std::array<WallLine, 4> walls = {{
        {{0, back}, {1, 0}, {0, -1}, -left, right},  // back
        {{-left, 0}, {0, 1}, {1, 0}, -rear, back},   // left
        {{right, 0}, {0, 1}, {-1, 0}, -rear, back},  // right
        {{0, -rear}, {1, 0}, {0, 1}, -left, right},  // rear
    }};
    const cv::Vec3b wall_c = rng_.pick(p_.wall_colours_bgr);
    const int door_wall = !open && rng_.chance(p_.doorway_probability)
                              ? (rng_.chance(0.6) ? 0 : rng_.integer(1, 2))
                              : -1;
    for (int i = 0; i < 4; ++i) {
      // In an open hall some walls are missing altogether.
      if (open && i > 0 && !rng_.chance(0.6)) continue;
      const Material m = material(rng_.near(wall_c, 0.04), rng_.uniform(0.6, 0.85));
      if (i == door_wall && wall_with_door(walls[i], m)) continue;
      scene_.solids.push_back(plane(lift(walls[i].origin), lift(walls[i].inward),
                                    lift(walls[i].along), m, SceneItem::wall));
    }
  }

  // The wall as boxes around a door opening, the casing, maybe an open door, and the wall of the
  // room beyond. False (nothing added) when the wall is too short for a door.
  bool wall_with_door(const WallLine& w, const Material& wall) {
    const double width = rng_.uniform(0.8, 1.0), height = rng_.uniform(2.0, 2.15);
    const double lo = w.s_min + 0.4 + width / 2, hi = w.s_max - 0.4 - width / 2;
    if (lo > hi || height > scene_.ceiling_m - 0.15) return false;
    const double s = rng_.uniform(lo, hi), top = scene_.ceiling_m + 0.05, thick = 0.12;
    // The wall pieces left of, right of and above the opening (reaching past the corners).
    wall_box(w, w.s_min - thick, s - width / 2, 0.0, top, -thick, 0.0, wall);
    wall_box(w, s + width / 2, w.s_max + thick, 0.0, top, -thick, 0.0, wall);
    wall_box(w, s - width / 2, s + width / 2, height, top, -thick, 0.0, wall);
    // Casing: a frame 6 cm wide standing 1.5 cm proud of the wall.
    const Material casing = rng_.chance(0.4) ? material(rng_.near(rng_.pick(kWoods)), 0.5)
                                             : material(rng_.near({235, 235, 235}, 0.03), 0.8);
    const double c = 0.06, proud = 0.015;
    wall_box(w, s - width / 2 - c, s - width / 2, 0.0, height + c, 0.0, proud, casing);
    wall_box(w, s + width / 2, s + width / 2 + c, 0.0, height + c, 0.0, proud, casing);
    wall_box(w, s - width / 2, s + width / 2, height, height + c, 0.0, proud, casing);
    // The other room's wall beyond the opening.
    const double beyond = rng_.uniform(1.0, 4.0);
    scene_.solids.push_back(
        plane(lift(w.origin - (thick + beyond) * w.inward), lift(w.inward), lift(w.along),
              material(rng_.near(rng_.pick(p_.wall_colours_bgr), 0.05), rng_.uniform(0.5, 0.85)),
              SceneItem::doorway));
    // Furniture keeps out of the opening's swing.
    const Vector2d front = w.origin + s * w.along + 0.5 * w.inward;
    reserved_.push_back({front, {width / 2 + 0.1, 0.5}, w.yaw_facing_room() * 180.0 / kPi});
    if (rng_.chance(0.7)) {  // an open door leaf, hinged on one side, swung into the room
      const double hinge_side = rng_.chance(0.5) ? -1.0 : 1.0;
      const double angle = rng_.uniform(60.0, 110.0) * kPi / 180.0;
      const Vector2d hinge = w.origin + (s + hinge_side * width / 2) * w.along;
      const Vector2d dir = -hinge_side * std::cos(angle) * w.along + std::sin(angle) * w.inward;
      const double leaf = width - 0.02;
      const Vector2d centre = hinge + dir * leaf / 2;
      const double yaw = std::atan2(dir.y(), dir.x());
      const cv::Vec3b c =
          rng_.chance(0.5) ? rng_.near(rng_.pick(kWoods)) : rng_.near({230, 230, 230}, 0.03);
      ItemBuilder d(scene_.solids, SceneItem::doorway, centre, yaw);
      d.box({0, 0, (height - 0.01) / 2}, {leaf / 2, 0.02, (height - 0.01) / 2},
            material(c, 0.55, Texture::wood, darker(c, 0.8)));
      scene_.obstacles.push_back({centre, {leaf / 2, 0.04}, yaw * 180.0 / kPi});
    }
    return true;
  }

  // A box against wall w: s in [s0, s1] along it, z in [z0, z1], n in [n0, n1] metres in front
  // of its surface (negative: inside the wall).
  void wall_box(const WallLine& w, double s0, double s1, double z0, double z1, double n0, double n1,
                const Material& m) {
    Primitive p;
    p.shape = Shape::box;
    p.p0 = lift(w.origin + (s0 + s1) / 2 * w.along + (n0 + n1) / 2 * w.inward, (z0 + z1) / 2);
    const Vector3d forward = lift(w.inward), right = forward.cross(Vector3d::UnitZ());
    p.axes.col(0) = right * (s1 - s0) / 2;
    p.axes.col(1) = forward * (n1 - n0) / 2;
    p.axes.col(2) = Vector3d::UnitZ() * (z1 - z0) / 2;
    p.material = m;
    p.part = static_cast<int>(SceneItem::doorway);
    scene_.solids.push_back(p);
  }

  bool fits(const Footprint& f) const {
    const Eigen::AlignedBox2d& room = scene_.floor_m;
    const double yaw = f.yaw_deg * kPi / 180.0;
    for (const double sx : {-1.0, 1.0})
      for (const double sy : {-1.0, 1.0}) {
        const Vector2d corner =
            f.centre_m +
            Eigen::Rotation2Dd(yaw) * Vector2d(sx * f.half_size_m.x(), sy * f.half_size_m.y());
        if (!room.contains(corner)) return false;
      }
    if (f.distance(Vector2d::Zero()) < p_.camera_clearance_m) return false;
    for (const ClearZone& z : p_.keep_clear)
      if (z.gap(f) < 0.0) return false;
    for (const Footprint& o : scene_.obstacles)
      if (overlaps(f, o, 0.05)) return false;
    for (const Footprint& o : reserved_)
      if (overlaps(f, o, 0.0)) return false;
    return true;
  }

  // Tries a few spots for the item (against a wall, or anywhere); builds it at the first that fits.
  void place(const Plan& plan, bool against_wall) {
    const Eigen::AlignedBox2d& room = scene_.floor_m;
    for (int attempt = 0; attempt < 40; ++attempt) {
      Footprint f;
      f.half_size_m = plan.half_size_m;
      double yaw = 0.0;
      if (against_wall || rng_.chance(0.4)) {
        // Mostly the walls the camera sees: back, left, right.
        const int wall = rng_.chance(0.5) ? 0 : rng_.integer(1, 3);
        const WallLine w =
            wall == 0
                ? WallLine{{0, room.max().y()}, {1, 0}, {0, -1}, room.min().x(), room.max().x()}
            : wall == 1
                ? WallLine{{room.min().x(), 0}, {0, 1}, {1, 0}, room.min().y(), room.max().y()}
            : wall == 2
                ? WallLine{{room.max().x(), 0}, {0, 1}, {-1, 0}, room.min().y(), room.max().y()}
                : WallLine{{0, room.min().y()}, {1, 0}, {0, 1}, room.min().x(), room.max().x()};
        const double s = rng_.uniform(w.s_min + f.half_size_m.x(), w.s_max - f.half_size_m.x());
        f.centre_m =
            w.origin + s * w.along + (f.half_size_m.y() + rng_.uniform(0.02, 0.1)) * w.inward;
        yaw = w.yaw_facing_room();
      } else {
        f.centre_m = Vector2d(rng_.uniform(room.min().x(), room.max().x()),
                              rng_.uniform(room.min().y(), room.max().y()));
        yaw = rng_.uniform(-kPi, kPi);
      }
      f.yaw_deg = yaw * 180.0 / kPi;
      if (!fits(f)) continue;
      ItemBuilder b(scene_.solids, plan.item, f.centre_m, yaw);
      plan.build(b, rng_);
      scene_.obstacles.push_back(f);
      return;
    }
  }

  const SceneParams& p_;
  Rng rng_;
  Scene scene_;
  std::vector<Footprint> reserved_;  // kept free of furniture, but people may stand there
};

}  // namespace

double Footprint::distance(const Eigen::Vector2d& p_m) const {
  const Vector2d q = Eigen::Rotation2Dd(-yaw_deg * kPi / 180.0) * (p_m - centre_m);
  return (q.cwiseAbs() - half_size_m).cwiseMax(0.0).norm();
}

double ClearZone::gap(const Footprint& f) const {
  // In the footprint's frame the footprint is the box [-h, h]; the segment and the box are apart
  // by the least distance of an endpoint to the box or of a corner to the segment, unless the
  // segment crosses the box.
  const Eigen::Rotation2Dd to_local(-f.yaw_deg * kPi / 180.0);
  const Vector2d a = to_local * (a_m - f.centre_m), b = to_local * (b_m - f.centre_m);
  const Vector2d& h = f.half_size_m;
  // Liang-Barsky clipping of a + t (b - a), t in [0, 1], against the box.
  double t0 = 0.0, t1 = 1.0;
  const Vector2d d = b - a;
  bool crosses = true;
  for (int i = 0; i < 2 && crosses; ++i) {
    if (d[i] == 0.0) {
      crosses = std::abs(a[i]) <= h[i];
      continue;
    }
    double ta = (-h[i] - a[i]) / d[i], tb = (h[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    crosses = t0 <= t1;
  }
  if (crosses) return -radius_m;
  auto to_box = [&](const Vector2d& p) { return (p.cwiseAbs() - h).cwiseMax(0.0).norm(); };
  auto to_segment = [&](const Vector2d& p) {
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    return (a + t * d - p).norm();
  };
  double dist = std::min(to_box(a), to_box(b));
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0})
      dist = std::min(dist, to_segment(Vector2d(sx * h.x(), sy * h.y())));
  return dist - radius_m;
}

void SceneParams::validate() const {
  require_range(back_wall_min_m, back_wall_max_m, "back_wall_min_m/back_wall_max_m");
  require_range(side_wall_min_m, side_wall_max_m, "side_wall_min_m/side_wall_max_m");
  require_range(rear_wall_min_m, rear_wall_max_m, "rear_wall_min_m/rear_wall_max_m");
  require_range(ceiling_min_m, ceiling_max_m, "ceiling_min_m/ceiling_max_m");
  require_range(open_wall_min_m, open_wall_max_m, "open_wall_min_m/open_wall_max_m");
  require((walk_area.isEmpty() || walk_area.sizes().allFinite()) && std::isfinite(walk_margin_m) &&
              walk_margin_m >= 0.0,
          "walk_area/walk_margin_m", "must be finite with walk_margin_m >= 0");
  for (const auto& [value, name] : {std::pair{open_probability, "open_probability"},
                                    std::pair{doorway_probability, "doorway_probability"},
                                    std::pair{furniture_probability, "furniture_probability"}})
    require(value >= 0.0 && value <= 1.0, name, "must be in [0, 1]");
  require(min_clutter >= 0 && min_clutter <= max_clutter, "min_clutter/max_clutter",
          "must satisfy 0 <= min <= max");
  for (std::size_t i = 0; i < keep_clear.size(); ++i)
    require(keep_clear[i].a_m.allFinite() && keep_clear[i].b_m.allFinite() &&
                std::isfinite(keep_clear[i].radius_m) && keep_clear[i].radius_m >= 0.0,
            fmt::format("keep_clear[{}]", i), "must be finite with radius_m >= 0");
  require(std::isfinite(camera_clearance_m) && camera_clearance_m >= 0.0, "camera_clearance_m",
          "must be >= 0");
  require(!wall_colours_bgr.empty(), "wall_colours_bgr", "must not be empty");
  require(!floor_colours_bgr.empty(), "floor_colours_bgr", "must not be empty");
}

bool Scene::is_free(const Eigen::Vector2d& xy_m, double clearance_m) const {
  const Vector2d margin = Vector2d::Constant(clearance_m);
  if (!Eigen::AlignedBox2d(floor_m.min() + margin, floor_m.max() - margin).contains(xy_m))
    return false;
  return std::all_of(obstacles.begin(), obstacles.end(),
                     [&](const Footprint& f) { return f.distance(xy_m) >= clearance_m; });
}

std::vector<Eigen::Vector2d> Scene::free_positions(double spacing_m, double clearance_m) const {
  if (!(spacing_m > 0.0)) throw std::invalid_argument("free_positions: spacing_m must be > 0");
  std::vector<Vector2d> out;
  const Vector2d size = floor_m.sizes();
  const int nx = static_cast<int>(size.x() / spacing_m),
            ny = static_cast<int>(size.y() / spacing_m);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Vector2d p = floor_m.min() + spacing_m * Vector2d(i + 0.5, j + 0.5);
      if (is_free(p, clearance_m)) out.push_back(p);
    }
  return out;
}

Scene build_scene(const SceneParams& params, std::uint64_t seed) {
  params.validate();
  return SceneBuilder(params, seed).build();
}

}  // namespace orient::sim
