#include "sim/city/city.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ldrn::sim {
namespace {

double uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

const District* district_at(const CityOptions& o, double e, double n) {
  const double r = std::hypot(e - o.core_e_m, n - o.core_n_m);
  for (const auto& d : o.districts)
    if (r < d.outer_radius_m) return &d;
  return nullptr;
}

// Visits the grid cells along a 2D ray (Amanatides & Woo). visit(ix, iy, t_enter) returns false to stop.
template <class F>
void walk_cells(double gx0, double gy0, double cell, int nx, int ny, double ox, double oy, double dx, double dy,
                double t_max, F&& visit) {
  double t = 0;
  // clip the start into the grid
  const double gx1 = gx0 + nx * cell, gy1 = gy0 + ny * cell;
  double t_lo = 0, t_hi = t_max;
  auto clip = [&](double o, double d, double lo, double hi) {
    if (std::abs(d) < 1e-12) return o >= lo && o <= hi;
    double a = (lo - o) / d, b = (hi - o) / d;
    if (a > b) std::swap(a, b);
    t_lo = std::max(t_lo, a);
    t_hi = std::min(t_hi, b);
    return t_lo <= t_hi;
  };
  if (!clip(ox, dx, gx0, gx1) || !clip(oy, dy, gy0, gy1)) return;
  t = t_lo;
  const double px = ox + dx * t, py = oy + dy * t;
  int ix = std::clamp(static_cast<int>(std::floor((px - gx0) / cell)), 0, nx - 1);
  int iy = std::clamp(static_cast<int>(std::floor((py - gy0) / cell)), 0, ny - 1);
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = std::abs(dx) > 1e-12 ? cell / std::abs(dx) : inf;
  const double tdy = std::abs(dy) > 1e-12 ? cell / std::abs(dy) : inf;
  double tnx = std::abs(dx) > 1e-12 ? ((gx0 + (ix + (sx > 0 ? 1 : 0)) * cell) - ox) / dx : inf;
  double tny = std::abs(dy) > 1e-12 ? ((gy0 + (iy + (sy > 0 ? 1 : 0)) * cell) - oy) / dy : inf;
  while (t <= t_hi) {
    if (!visit(ix, iy, t)) return;
    if (tnx < tny) {
      t = tnx;
      tnx += tdx;
      ix += sx;
    } else {
      t = tny;
      tny += tdy;
      iy += sy;
    }
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) return;
  }
}

// Slab test of a ray against an axis-aligned box over the given axes; [t0, t1] inside.
bool slab(const gnss::Vec3& o, const gnss::Vec3& u, const Box& b, int axes, double& t0, double& t1) {
  t0 = -std::numeric_limits<double>::infinity();
  t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < axes; ++k) {
    if (std::abs(u[k]) < 1e-12) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return false;
      continue;
    }
    double a = (b.lo[k] - o[k]) / u[k], c = (b.hi[k] - o[k]) / u[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 && t1 > 0;
}

}  // namespace

double knife_edge_loss_db(double nu) {
  if (nu <= -0.78) return 0.0;
  return 6.9 + 20.0 * std::log10(std::sqrt((nu - 0.1) * (nu - 0.1) + 1.0) + nu - 0.1);
}

City City::generate(const CityOptions& opt, std::mt19937_64& rng) {
  City c;
  c.pitch_ = opt.block_pitch_m;
  c.x0_ = -0.5 * opt.blocks_e * opt.block_pitch_m;
  c.y0_ = -0.5 * opt.blocks_n * opt.block_pitch_m;
  if (!opt.enabled) return c;
  const double half_w = 0.5 * opt.street_width_m;
  const int L = opt.lots_per_side;
  for (int bi = 0; bi < opt.blocks_e; ++bi)
    for (int bj = 0; bj < opt.blocks_n; ++bj) {
      const double bx0 = c.street_e_m(bi) + half_w, bx1 = c.street_e_m(bi + 1) - half_w;
      const double by0 = c.street_n_m(bj) + half_w, by1 = c.street_n_m(bj + 1) - half_w;
      const double lw = (bx1 - bx0) / L, lh = (by1 - by0) / L;
      for (int li = 0; li < L; ++li)
        for (int lj = 0; lj < L; ++lj) {
          const double lx0 = bx0 + li * lw, ly0 = by0 + lj * lh;
          const District* d = district_at(opt, lx0 + 0.5 * lw, ly0 + 0.5 * lh);
          // draw every random number whatever the outcome, so that one district's settings do
          // not reshuffle the others
          const double u_fill = uniform(rng, 0, 1), u_h = std::normal_distribution<double>(0, 1)(rng);
          const double sb = uniform(rng, 0, 1), u_tree = uniform(rng, 0, 1), u_side = uniform(rng, 0, 1);
          if (!d) continue;
          const double setback = d->setback_min_m + sb * (d->setback_max_m - d->setback_min_m);
          if (u_fill < d->lot_fill_prob) {
            const double h = std::clamp(d->height_median_m * std::exp(d->height_sigma_log * u_h), d->height_min_m,
                                        d->height_max_m);
            // setback on street-facing sides, half of it (min 0.5 m) between lots
            const double inner = std::max(0.5, 0.5 * setback);
            Box b;
            b.lo = {lx0 + (li == 0 ? setback : inner), ly0 + (lj == 0 ? setback : inner), 0};
            b.hi = {lx0 + lw - (li == L - 1 ? setback : inner), ly0 + lh - (lj == L - 1 ? setback : inner), h};
            if (b.hi.x() - b.lo.x() > 2 && b.hi.y() - b.lo.y() > 2) c.boxes_.push_back(b);
          }
          if (u_tree < d->tree_prob) {
            // canopy along one street-facing frontage of the lot, overhanging the kerb
            const bool west = li == 0, east = li == L - 1, south = lj == 0, north = lj == L - 1;
            std::vector<int> sides;
            if (west) sides.push_back(0);
            if (east) sides.push_back(1);
            if (south) sides.push_back(2);
            if (north) sides.push_back(3);
            if (sides.empty()) continue;
            const int side = sides[std::min(sides.size() - 1, static_cast<size_t>(u_side * static_cast<double>(sides.size())))];
            const double td = opt.tree_depth_m;
            Box t;
            t.kind = BoxKind::kTree;
            t.lo.z() = opt.tree_canopy_bottom_m;
            t.hi.z() = opt.tree_canopy_top_m;
            if (side <= 1) {
              const double x = side == 0 ? bx0 : bx1;
              t.lo.x() = x - 0.5 * td;
              t.hi.x() = x + 0.5 * td;
              t.lo.y() = ly0;
              t.hi.y() = ly0 + lh;
            } else {
              const double y = side == 2 ? by0 : by1;
              t.lo.y() = y - 0.5 * td;
              t.hi.y() = y + 0.5 * td;
              t.lo.x() = lx0;
              t.hi.x() = lx0 + lw;
            }
            c.boxes_.push_back(t);
          }
        }
    }
  // gantries over intersections inside districts
  for (int i = 0; i <= opt.blocks_e; ++i)
    for (int j = 0; j <= opt.blocks_n; ++j) {
      const double u = uniform(rng, 0, 1), dir = uniform(rng, 0, 1);
      const double x = c.street_e_m(i), y = c.street_n_m(j);
      if (!district_at(opt, x, y) || u >= opt.gantry_prob) continue;
      Box g;
      g.kind = BoxKind::kGantry;
      g.lo.z() = opt.gantry_height_m;
      g.hi.z() = opt.gantry_height_m + opt.gantry_thickness_m;
      const double off = half_w + 1.0;  // the stop line, before the intersection
      if (dir < 0.5) {  // across the east-west street, west side of the intersection
        g.lo.x() = x - off - 0.3;
        g.hi.x() = x - off + 0.3;
        g.lo.y() = y - half_w;
        g.hi.y() = y + half_w;
      } else {
        g.lo.y() = y - off - 0.3;
        g.hi.y() = y - off + 0.3;
        g.lo.x() = x - half_w;
        g.hi.x() = x + half_w;
      }
      c.boxes_.push_back(g);
    }
  for (const auto& br : opt.bridges) {
    Box b;
    b.kind = BoxKind::kBridge;
    b.lo = {br.e_m - 0.5 * br.length_e_m, br.n_m - 0.5 * br.length_n_m, br.deck_bottom_m};
    b.hi = {br.e_m + 0.5 * br.length_e_m, br.n_m + 0.5 * br.length_n_m, br.deck_top_m};
    c.boxes_.push_back(b);
  }
  c.build_grid(opt.grid_cell_m);
  return c;
}

City City::from_boxes(std::vector<Box> boxes, double cell_m) {
  City c;
  c.boxes_ = std::move(boxes);
  c.build_grid(cell_m);
  return c;
}

void City::build_grid(double cell_m) {
  cell_ = cell_m;
  if (boxes_.empty()) {
    nx_ = ny_ = 0;
    return;
  }
  double xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
  z_top_ = 0;
  for (const auto& b : boxes_) {
    xmin = std::min(xmin, b.lo.x());
    ymin = std::min(ymin, b.lo.y());
    xmax = std::max(xmax, b.hi.x());
    ymax = std::max(ymax, b.hi.y());
    z_top_ = std::max(z_top_, b.hi.z());
  }
  gx0_ = xmin - cell_;
  gy0_ = ymin - cell_;
  nx_ = static_cast<int>(std::ceil((xmax - gx0_) / cell_)) + 1;
  ny_ = static_cast<int>(std::ceil((ymax - gy0_) / cell_)) + 1;
  std::vector<uint32_t> count(static_cast<size_t>(nx_) * ny_ + 1, 0);
  auto range = [&](const Box& b, int& i0, int& i1, int& j0, int& j1) {
    i0 = std::clamp(static_cast<int>(std::floor((b.lo.x() - gx0_) / cell_)), 0, nx_ - 1);
    i1 = std::clamp(static_cast<int>(std::floor((b.hi.x() - gx0_) / cell_)), 0, nx_ - 1);
    j0 = std::clamp(static_cast<int>(std::floor((b.lo.y() - gy0_) / cell_)), 0, ny_ - 1);
    j1 = std::clamp(static_cast<int>(std::floor((b.hi.y() - gy0_) / cell_)), 0, ny_ - 1);
  };
  for (const auto& b : boxes_) {
    int i0, i1, j0, j1;
    range(b, i0, i1, j0, j1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) ++count[static_cast<size_t>(j) * nx_ + i];
  }
  cell_start_.assign(count.size(), 0);
  for (size_t k = 1; k < count.size(); ++k) cell_start_[k] = cell_start_[k - 1] + count[k - 1];
  cell_items_.assign(cell_start_.back(), 0);
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (uint32_t n = 0; n < boxes_.size(); ++n) {
    int i0, i1, j0, j1;
    range(boxes_[n], i0, i1, j0, j1);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) cell_items_[fill[static_cast<size_t>(j) * nx_ + i]++] = n;
  }
  stamp_.assign(boxes_.size(), 0);
}

RayResult City::trace(const gnss::Vec3& o, const gnss::Vec3& u) const {
  RayResult r;
  if (boxes_.empty() || u.z() <= 0) return r;
  if (++stamp_now_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stamp_now_ = 1;
  }
  const double horiz = std::hypot(u.x(), u.y());
  if (horiz < 1e-9) {  // straight up: test the cell below
    const int ix = static_cast<int>(std::floor((o.x() - gx0_) / cell_)), iy = static_cast<int>(std::floor((o.y() - gy0_) / cell_));
    if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return r;
  }
  // horizontal parameter s = t * horiz; stop when the ray is above every box
  // (plus a margin: a roof edge cleared by less than ~0.8 sqrt(lambda d / 2) still diffracts)
  const double z_stop = z_top_ + 15.0;
  const double t_max3 = o.z() >= z_stop ? 0 : (z_stop - o.z()) / u.z();
  const double s_max = horiz < 1e-9 ? 0 : t_max3 * horiz;
  const double dx = horiz < 1e-9 ? 1 : u.x() / horiz, dy = horiz < 1e-9 ? 0 : u.y() / horiz;
  walk_cells(gx0_, gy0_, cell_, nx_, ny_, o.x(), o.y(), dx, dy, s_max, [&](int ix, int iy, double) {
    const size_t c = static_cast<size_t>(iy) * nx_ + ix;
    for (uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const uint32_t n = cell_items_[k];
      if (stamp_[n] == stamp_now_) continue;
      stamp_[n] = stamp_now_;
      const Box& b = boxes_[n];
      ++r.boxes_tested;
      double t0, t1;
      switch (b.kind) {
        case BoxKind::kBuilding: {
          if (!slab(o, u, b, 2, t0, t1)) break;
          if (t0 < 0) {  // starts inside the footprint (antenna on a roof or inside): 3D test
            double a0, a1;
            if (slab(o, u, b, 3, a0, a1)) r.opaque = true;
            break;
          }
          const double z_in = o.z() + t0 * u.z();
          const double h = b.hi.z() - z_in;
          r.edge_metric = std::max(r.edge_metric, h * std::sqrt(2.0 / std::max(t0, 1.0)));
          break;
        }
        case BoxKind::kBridge:
          if (slab(o, u, b, 3, t0, t1)) r.opaque = true;
          break;
        case BoxKind::kTree:
          if (slab(o, u, b, 3, t0, t1)) r.foliage_db += (t1 - std::max(t0, 0.0));
          break;
        case BoxKind::kGantry:
          if (slab(o, u, b, 3, t0, t1)) r.gantry_db = 1;
          break;
      }
      if (r.opaque) return false;
    }
    return true;
  });
  return r;
}

std::vector<WallHit> City::walls_near(const gnss::Vec3& p, double range_m) const {
  std::vector<WallHit> out;
  if (boxes_.empty()) return out;
  const double dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (const auto& d : dirs) {
    std::optional<WallHit> best;
    walk_cells(gx0_, gy0_, cell_, nx_, ny_, p.x(), p.y(), d[0], d[1], range_m, [&](int ix, int iy, double t_enter) {
      if (best && t_enter > best->distance_m) return false;
      const size_t c = static_cast<size_t>(iy) * nx_ + ix;
      for (uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const uint32_t n = cell_items_[k];
        const Box& b = boxes_[n];
        if (b.kind != BoxKind::kBuilding || p.z() > b.hi.z()) continue;
        const int ax = d[0] != 0 ? 0 : 1, tg = 1 - ax;
        if (p[tg] < b.lo[tg] || p[tg] > b.hi[tg]) continue;
        const double sgn = d[ax];
        const double face = sgn > 0 ? b.lo[ax] : b.hi[ax];
        const double dist = (face - p[ax]) * sgn;
        if (dist <= 0 || dist > range_m) continue;
        if (!best || dist < best->distance_m) {
          WallHit w;
          w.distance_m = dist;
          w.normal = gnss::Vec3::Zero();
          w.normal[ax] = -sgn;
          w.top_m = b.hi.z();
          w.tangent_lo_m = b.lo[tg];
          w.tangent_hi_m = b.hi[tg];
          w.box = n;
          best = w;
        }
      }
      return true;
    });
    if (best) out.push_back(*best);
  }
  return out;
}

}  // namespace ldrn::sim
