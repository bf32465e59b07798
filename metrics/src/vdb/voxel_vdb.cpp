// OpenVDB voxel fields of a packing. The only OpenVDB translation unit of grainpack::metrics.
#include "voxel_vdb.hpp"

#include "shape_extent.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace grainpack::detail {
namespace {

openvdb::math::Transform::Ptr make_transform(const VoxelGridRequest& r) {
  auto xf = openvdb::math::Transform::createLinearTransform(r.voxel_size);
  // Voxel (i, j, k) spans origin + [i, i+1] h: its centre (the index point) is origin + (i + 1/2) h.
  xf->postTranslate(openvdb::Vec3d(r.origin.x() + 0.5 * r.voxel_size, r.origin.y() + 0.5 * r.voxel_size,
                                   r.origin.z() + 0.5 * r.voxel_size));
  return xf;
}

/// Adds one particle's occupancy (and painted value) to the accessors.
void splat(const VoxelParticle& p, const VoxelGridRequest& r, openvdb::FloatGrid::Accessor& occ,
           openvdb::FloatGrid::Accessor* val) {
  const double h = r.voxel_size;
  const auto [lo, hi] = world_extent(p.shape, p.pose);
  const Eigen::Vector3i i0 = ((lo - r.origin) / h).array().floor().cast<int>();
  const Eigen::Vector3i i1 = ((hi - r.origin) / h).array().floor().cast<int>();
  const Eigen::Matrix3d rt = p.pose.rotation().transpose();
  const double amin = p.shape.min_semi_axis();
  const double delta = 0.5 * std::sqrt(3.0) * h;
  const int s = r.boundary_samples;
  const double inv_s3 = 1.0 / double(s * s * s);
  for (int i = i0.x(); i <= i1.x(); ++i)
    for (int j = i0.y(); j <= i1.y(); ++j)
      for (int k = i0.z(); k <= i1.z(); ++k) {
        const Eigen::Vector3d x = r.origin + h * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        const Eigen::Vector3d y = rt * (x - p.pose.position);
        const double rho = std::sqrt(std::max(0.0, p.shape.implicit(y) + 1.0));
        double f = 0.0;
        if (amin * (rho - 1.0) > delta) continue;  // certainly outside
        if (amin * (1.0 - rho) > delta) {
          f = 1.0;  // certainly inside
        } else {
          int inside = 0;
          for (int a = 0; a < s; ++a)
            for (int b = 0; b < s; ++b)
              for (int c = 0; c < s; ++c) {
                const Eigen::Vector3d off((a + 0.5) / s - 0.5, (b + 0.5) / s - 0.5, (c + 0.5) / s - 0.5);
                if (p.shape.implicit(y + rt * (h * off)) < 0.0) ++inside;
              }
          f = inside * inv_s3;
        }
        if (f <= 0.0) continue;
        const openvdb::Coord ijk(i, j, k);
        occ.setValue(ijk, occ.getValue(ijk) + float(f));
        if (val && f > 0.5) val->setValue(ijk, p.value);
      }
}

struct Grids {
  openvdb::FloatGrid::Ptr occupancy;
  openvdb::FloatGrid::Ptr values;
};

Grids build(const std::vector<VoxelParticle>& particles, const VoxelGridRequest& r) {
  if (!(r.voxel_size > 0.0)) throw std::invalid_argument("voxel fields: voxel size must be > 0");
  if (r.boundary_samples < 1) throw std::invalid_argument("voxel fields: boundary_samples must be >= 1");
  openvdb::initialize();
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  std::vector<openvdb::FloatGrid::Ptr> occ(threads), val(threads);
  for (int t = 0; t < threads; ++t) {
    occ[t] = openvdb::FloatGrid::create(0.0f);
    if (r.paint_values) val[t] = openvdb::FloatGrid::create(0.0f);
  }
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(particles.size());
#pragma omp parallel
  {
    int t = 0;
#ifdef _OPENMP
    t = omp_get_thread_num();
#endif
    auto acc = occ[t]->getAccessor();
    std::optional<openvdb::FloatGrid::Accessor> vacc;
    if (r.paint_values) vacc.emplace(val[t]->getAccessor());
    // Static schedule: each particle always lands in the same thread's grid (deterministic merge).
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) splat(particles[i], r, acc, vacc ? &*vacc : nullptr);
  }
  Grids g{occ[0], r.paint_values ? val[0] : nullptr};
  for (int t = 1; t < threads; ++t) {
    openvdb::tools::compSum(*g.occupancy, *occ[t]);
    if (r.paint_values) openvdb::tools::compMax(*g.values, *val[t]);
  }
  const auto xf = make_transform(r);
  g.occupancy->setTransform(xf);
  g.occupancy->setName("occupancy");
  g.occupancy->setGridClass(openvdb::GRID_FOG_VOLUME);
  g.occupancy->insertMeta("voxel_size_m", openvdb::DoubleMetadata(r.voxel_size));
  g.occupancy->insertMeta("boundary_samples", openvdb::Int32Metadata(r.boundary_samples));
  if (g.values) {
    g.values->setTransform(xf->copy());
    g.values->setName("local_packing_fraction");
    g.values->setGridClass(openvdb::GRID_FOG_VOLUME);
  }
  return g;
}

}  // namespace

double voxel_solid_volume(const std::vector<VoxelParticle>& particles, const VoxelGridRequest& request,
                          const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cyl_x, double cyl_y,
                          double cyl_radius, std::size_t& active) {
  const Grids g = build(particles, request);
  const double h = request.voxel_size;
  double sum = 0.0;
  active = 0;
  for (auto it = g.occupancy->cbeginValueOn(); it; ++it) {
    ++active;
    const openvdb::Coord c = it.getCoord();
    const Eigen::Vector3d v0 = request.origin + h * Eigen::Vector3d(c.x(), c.y(), c.z());
    double overlap = 1.0;
    if (cyl_radius > 0.0) {
      const Eigen::Vector3d mid = v0 + Eigen::Vector3d::Constant(0.5 * h);
      const double dx = mid.x() - cyl_x, dy = mid.y() - cyl_y;
      if (dx * dx + dy * dy > cyl_radius * cyl_radius) continue;
      overlap = std::clamp((std::min(hi.z(), v0.z() + h) - std::max(lo.z(), v0.z())) / h, 0.0, 1.0);
    } else {
      for (int a = 0; a < 3; ++a) overlap *= std::clamp((std::min(hi[a], v0[a] + h) - std::max(lo[a], v0[a])) / h, 0.0, 1.0);
    }
    sum += overlap * double(*it);
  }
  return sum * h * h * h;
}

std::size_t voxel_write(const std::string& file, const std::vector<VoxelParticle>& particles,
                        const VoxelGridRequest& request) {
  const Grids g = build(particles, request);
  openvdb::GridPtrVec grids{g.occupancy};
  if (g.values) grids.push_back(g.values);
  openvdb::io::File f(file);
  f.write(grids);
  f.close();
  return g.occupancy->activeVoxelCount();
}

double voxel_read_occupancy_volume(const std::string& file) {
  openvdb::initialize();
  openvdb::io::File f(file);
  f.open();
  auto base = f.readGrid("occupancy");
  f.close();
  auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  if (!grid) throw std::runtime_error(file + ": grid 'occupancy' is not a FloatGrid");
  double sum = 0.0;
  for (auto it = grid->cbeginValueOn(); it; ++it) sum += double(*it) * double(it.getVoxelCount());
  const double h = grid->voxelSize().x();
  return sum * h * h * h;
}

}  // namespace grainpack::detail
