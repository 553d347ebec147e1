#pragma once
// The city model: axis-aligned boxes in the local east/north/up frame (metres about the site
// origin): buildings (opaque, with edge diffraction), bridges (opaque), tree canopies
// (attenuating per metre) and traffic-light gantries (briefly attenuating). Ray tests run on a
// uniform 2D grid over the city (Amanatides & Woo 1987 traversal); each box is tested once per
// ray (mailbox stamps).
//
// Diffraction (ITU-R P.526 single knife edge): for a building whose footprint the ray crosses,
// H = roof height - ray height where the ray enters the footprint (H > 0: the ray hits the wall),
// d = distance to that point; nu = H sqrt(2 / (lambda d)). Loss J(nu) = 6.9 + 20 log10(
// sqrt((nu-0.1)^2 + 1) + nu - 0.1) dB for nu > -0.78, else 0. The dominant (largest nu) edge
// counts. trace() returns edge_metric = max H sqrt(2/d) [sqrt(m)], so nu = edge_metric / sqrt(lambda).
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "common/gnss/frames.hpp"
#include "sim/scenario/scenario.hpp"

namespace ldrn::sim {

enum class BoxKind : uint8_t { kBuilding, kBridge, kTree, kGantry };

struct Box {
  gnss::Vec3 lo{0, 0, 0}, hi{0, 0, 0};  // ENU, m
  BoxKind kind = BoxKind::kBuilding;
};

struct RayResult {
  bool opaque = false;          // through a bridge, or a building far beyond any edge (see nu)
  double edge_metric = -1e9;    // max over crossed building footprints of H sqrt(2/d)
  double foliage_db = 0;        // tree canopy attenuation
  double gantry_db = 0;
  int boxes_tested = 0;
};

// Knife-edge diffraction loss J(nu), dB (0 for nu <= -0.78).
double knife_edge_loss_db(double nu);

struct WallHit {
  double distance_m = 0;        // horizontal, from the query point to the face
  gnss::Vec3 normal{0, 0, 0};   // unit, horizontal, pointing from the face toward the query point
  double top_m = 0;             // roof height
  double tangent_lo_m = 0, tangent_hi_m = 0;  // face extent along the wall (east or north coordinate)
  uint32_t box = 0;
};

class City {
 public:
  City() = default;
  // Generates the city of `opt` with `rng` (deterministic for a given seed).
  static City generate(const CityOptions& opt, std::mt19937_64& rng);
  // A city of explicit boxes (tests).
  static City from_boxes(std::vector<Box> boxes, double cell_m);

  const std::vector<Box>& boxes() const { return boxes_; }
  bool empty() const { return boxes_.empty(); }
  // Street centreline coordinate of grid line i (east) / j (north).
  double street_e_m(int i) const { return x0_ + i * pitch_; }
  double street_n_m(int j) const { return y0_ + j * pitch_; }
  double pitch_m() const { return pitch_; }

  // Ray from o (ENU) along unit direction u (u.z() > 0 expected). Not thread-safe (mailbox).
  RayResult trace(const gnss::Vec3& o, const gnss::Vec3& u) const;
  // The nearest building face along each horizontal axis direction (+E, -E, +N, -N) within
  // range_m of the point p (at p's height).
  std::vector<WallHit> walls_near(const gnss::Vec3& p, double range_m) const;

 private:
  void build_grid(double cell_m);
  std::vector<Box> boxes_;
  double x0_ = 0, y0_ = 0, pitch_ = 100;
  // grid
  double gx0_ = 0, gy0_ = 0, cell_ = 10;
  int nx_ = 0, ny_ = 0;
  double z_top_ = 0;
  std::vector<uint32_t> cell_start_, cell_items_;
  mutable std::vector<uint32_t> stamp_;
  mutable uint32_t stamp_now_ = 0;
};

}  // namespace ldrn::sim
