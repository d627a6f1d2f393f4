// Built against the installed package: proves the exported targets, headers and dependencies.
#include <orient/orient.hpp>

#include <cstdio>

int main() {
  const orient::GroundFrame g{1.2, 0.0};
  const Eigen::Vector3d p = g.to_ground({0.0, 0.2, 2.0});
  const double d = orient::diff_deg(-170.0, 170.0);
  if (std::abs(p.z() - 1.0) > 1e-9 || std::abs(d - 20.0) > 1e-9) {
    std::puts("orient consumer: unexpected values");
    return 1;
  }
  std::printf("orient consumer: ok (torso at %.2f m ahead, wrap difference %.0f deg)\n", p.y(), d);
  return 0;
}
