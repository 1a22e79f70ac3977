// Coarse-graining real event-driven runs (links the engine; the library itself does not):
// the global collisional stress equals the engine's collision virial to round-off, and an
// elastic bed on a thermal wall is in hydrostatic balance (vertical momentum flux = weight of
// the material above) within the reported errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gw/analysis/statistics.hpp"
#include "gw/coarsegrain/coarse_grainer.hpp"
#include "gw/coarsegrain/h5md.hpp"
#include "gw/particles/h5md.hpp"
#include "gw/particles/initial_state.hpp"
#include "gw/particles/simulation.hpp"

using namespace gw::coarsegrain;
namespace gp = gw::particles;

TEST(CoarseGrainEngine, GlobalCollisionalStressIsTheEngineVirial) {
  const std::size_t N = 500;
  const double phi = 0.3, L = gp::periodic_box_side<3>(N, phi);
  gp::SystemParams<3> p;
  for (int k = 0; k < 3; ++k) {
    p.lo[k] = 0.0;
    p.hi[k] = L;
    p.walls[k] = {gp::WallSpec{gp::WallKind::Periodic}, gp::WallSpec{gp::WallKind::Periodic}};
  }
  p.sample_interval = 0.125;  // binary fractions: the window length is exact
  p.first_sample = 1.0;
  p.seed = 3;
  gp::Simulation<3> sim(p, gp::perturbed_lattice(p, N, phi, 1.0));
  Options o;
  o.coordinates = Coordinates::Global;
  o.z_min = 0.0;
  o.z_max = L;
  CoarseGrainer<3> cg(o);
  Options oz = o;  // z profile of the periodic box: its volume integral is the same virial
  oz.coordinates = Coordinates::Z;
  oz.kernel = KernelType::Lucy;
  oz.width = 1.0;
  oz.bin = L / 8.0;
  CoarseGrainer<3> cz(oz);
  sim.add_observer(&cg);
  sim.add_observer(&cz);
  sim.run_until(1.0);
  ASSERT_EQ(cg.samples(), 1);
  sim.reset_pressure();
  sim.run_until(4.0);
  ASSERT_EQ(cg.samples(), 25);
  const auto P = sim.pressure();
  const auto fs = cg.result();
  ASSERT_EQ(std::get<double>(fs.metadata.at("time.t_end")), sim.time());
  const char* ax = "xyz";
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const std::string name = std::string("collisional_stress_") + ax[a] + ax[b];
      const double engine = P.collisional[static_cast<std::size_t>(a * 3 + b)];
      EXPECT_NEAR(fs.at(name).value[0], engine, 1e-12 * std::abs(P.collisional[0])) << name;
    }
  const auto fz = cz.result();
  double sum = 0.0;
  for (double v : fz.at("collisional_pressure").value) sum += v / 8.0;
  const double engine_p = (P.collisional[0] + P.collisional[4] + P.collisional[8]) / 3.0;
  EXPECT_NEAR(sum, engine_p, 1e-12 * engine_p);
}

namespace {
/// Bin-averaged weight of the material above, per base length: for a bin [a, a + h],
/// (1/h) integral over the bin of g sum_i m_i [z_i > z] dz = g sum_i m_i clip(z_i - a, 0, h) / h.
class WeightAbove final : public gp::Observer<2> {
 public:
  WeightAbove(std::size_t nbins, double h, double base) : h_(h), base_(base), series_(nbins) {}
  void on_sample(const gp::Snapshot<2>& s) override {
    for (std::size_t k = 0; k < series_.size(); ++k) {
      const double a = h_ * static_cast<double>(k);
      double w = 0.0;
      for (std::size_t i = 0; i < s.position.size(); ++i)
        w += s.mass[i] * s.box.gravity * std::clamp(s.position[i][1] - a, 0.0, h_) / h_;
      series_[k].push_back(w / base_);
    }
  }
  const std::vector<double>& series(std::size_t k) const { return series_[k]; }

 private:
  double h_, base_;
  std::vector<std::vector<double>> series_;
};
}  // namespace

TEST(CoarseGrainEngine, ElasticBedOnThermalWallIsHydrostatic) {
  const double lx = 20.0, T0 = 5.0, g = 1.0;
  const std::size_t N = 100;  // 5 particles per unit base: a few dense layers at the floor
  gp::SystemParams<2> p;
  p.lo = {0.0, 0.0};
  p.hi = {lx, 0.0};
  p.walls[0] = {gp::WallSpec{gp::WallKind::Periodic}, gp::WallSpec{gp::WallKind::Periodic}};
  p.walls[1] = {gp::WallSpec{gp::WallKind::Thermal, 1.0, T0}, gp::WallSpec{gp::WallKind::Open}};
  p.gravity = g;
  p.grid_top = 80.0;
  p.seed = 17;
  p.first_sample = 50.0;
  p.sample_interval = 0.25;
  gp::Simulation<2> sim(p, gp::perturbed_lattice(p, N, 0.3, T0));
  const std::size_t nbins = 30;
  Options o;
  o.coordinates = Coordinates::Z;
  o.kernel = KernelType::Heaviside;
  o.bin = 1.0;
  o.z_min = 0.0;
  o.z_max = static_cast<double>(nbins);
  CoarseGrainer<2> cg(o);
  WeightAbove wa(nbins, 1.0, lx);
  sim.add_observer(&cg);
  sim.add_observer(&wa);
  sim.run_until(50.0 + 6000.0);  // ~24000 samples; ~2 s
  const auto fs = cg.result();
  const auto& szz = fs.at("stress_zz");
  const auto& col = fs.at("collisional_stress_zz");
  const auto& T = fs.at("temperature");
  int compared = 0;
  for (std::size_t k = 0; k < nbins; ++k) {
    const auto w = gw::analysis::block_average(wa.series(k));
    if (w.mean < 0.2 * g * static_cast<double>(N) / lx) break;  // dilute top: little weight left
    // The two sides fluctuate together (the bed breathes), so combining their errors in
    // quadrature is conservative; 4 of those.
    const double tol = 4.0 * std::hypot(szz.error[k], w.error);
    std::printf("bin %2zu  stress_zz %.5f +- %.5f  weight above %.5f +- %.5f  (collisional %.3f)  T %.4f +- %.4f\n",
                k, szz.value[k], szz.error[k], w.mean, w.error, col.value[k], T.value[k], T.error[k]);
    EXPECT_NEAR(szz.value[k], w.mean, tol) << "bin " << k;
    EXPECT_LT(tol, 0.05 * w.mean) << "bin " << k << ": errors too large for a meaningful check";
    // isothermal at T0 (elastic particles on a thermal wall)
    EXPECT_NEAR(T.value[k], T0, 4.0 * T.error[k] + 1e-3 * T0) << "bin " << k;
    ++compared;
  }
  EXPECT_GE(compared, 10);
  // The dense bottom carries a large collisional part: the check is not kinetic-only.
  EXPECT_GT(col.value[1], 0.3 * szz.value[1]);
  // Wall force per base = total weight per base (steady state).
  const auto wf = std::get<std::vector<double>>(fs.metadata.at("wall.force_per_base"));
  EXPECT_NEAR(wf[1], g * static_cast<double>(N) / lx, 0.01 * g * static_cast<double>(N) / lx);
}

TEST(CoarseGrainEngine, OfflineFromTheEngineTrajectoryEqualsRunningMode) {
  // The engine's own H5MD writer and a running-mode coarse-grainer watch the same run; the file
  // fed offline must give the same kinetic fields (trajectories carry no collisions).
  const double lx = 8.0, T0 = 2.0;
  gp::SystemParams<3> p;
  p.lo = {0.0, 0.0, 0.0};
  p.hi = {lx, lx, 0.0};
  p.walls[0] = {gp::WallSpec{gp::WallKind::Periodic}, gp::WallSpec{gp::WallKind::Periodic}};
  p.walls[1] = p.walls[0];
  p.walls[2] = {gp::WallSpec{gp::WallKind::Thermal, 1.0, T0}, gp::WallSpec{gp::WallKind::Open}};
  p.gravity = 1.0;
  p.seed = 8;
  p.first_sample = 5.0;
  p.sample_interval = 0.5;
  gp::Simulation<3> sim(p, gp::perturbed_lattice(p, 300, 0.3, T0));
  Options o;
  o.coordinates = Coordinates::XZ;
  o.kernel = KernelType::Lucy;
  o.width = 1.0;
  o.bin = 1.0;
  o.z_min = 0.0;
  o.z_max = 20.0;
  o.block_length = 10;  // fixed blocks: offline has no collision series for tau_int
  CoarseGrainer<3> running(o), offline(o);
  const std::string path = std::string(GW_BINARY_DIR) + "/cg_engine_traj.h5";
  gp::H5mdOptions ho;
  ho.path = path;
  gp::H5mdWriter<3> writer(ho, sim.box(), sim.size());
  sim.add_observer(&running);
  sim.add_observer(&writer);
  sim.run_until(5.0 + 0.5 * 59);
  writer.close();
  ASSERT_EQ(writer.frames(), 60u);
  EXPECT_EQ(feed_h5md<3>(path, offline), 60);
  const auto a = running.result(), b = offline.result();
  int compared = 0;
  for (const auto& f : a.fields) {
    const bool kinetic = f.name.find("collisional") == std::string::npos && f.name != "dissipation" &&
                         f.name.rfind("stress_", 0) != 0 && f.name != "pressure" &&
                         f.name.rfind("heat_flux", 0) != 0;
    if (!kinetic) continue;
    const auto& g = b.at(f.name);
    for (std::size_t i = 0; i < f.value.size(); ++i) {
      if (std::isnan(f.value[i])) continue;
      EXPECT_EQ(f.value[i], g.value[i]) << f.name << " cell " << i;
      EXPECT_EQ(f.error[i], g.error[i]) << f.name << " cell " << i;
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(a.at("collisional_pressure").value[8], 0.0);  // running mode did see collisions
  std::remove(path.c_str());
}
