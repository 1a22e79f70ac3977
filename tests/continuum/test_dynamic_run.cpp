// Tests of fixed-duration dynamic runs (continuum/dynamic_run.hpp) and their record and files
// (continuum/history.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gw/common/error.hpp"
#include "gw/common/provenance.hpp"
#include "gw/continuum/dynamic_run.hpp"
#include "gw/continuum/history.hpp"
#include "gw/continuum/steady.hpp"
#include "gw/fields/hdf5.hpp"
#include "gw/test/scratch.hpp"

namespace gc = gw::continuum;

namespace {

gc::DynamicParams leidenfrost(gc::InitialProfile initial) {
  gc::DynamicParams p;  // rivas2015, 2D, F = 12, r = 0.95, T0 = 30
  p.cells = 100;
  p.initial = initial;
  return p;
}

std::vector<double> every(double dt, double end) {
  std::vector<double> t;
  for (double x = dt; x <= end * (1 + 1e-12); x += dt) t.push_back(x);
  return t;
}

/// Frames of a run from t = 0 to `end`, one every `dt`, the first at t = 0.
std::vector<gc::DynamicFrame> frames_of(gc::DynamicRun& run, double dt, double end) {
  std::vector<gc::DynamicFrame> out{run.frame()};
  EXPECT_TRUE(run.advance(end, every(dt, end), [&](const gc::DynamicFrame& f) { out.push_back(f); }));
  return out;
}

double max_relative(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] / b[i] - 1.0));
  return d;
}

/// The case grid of leidenfrost: 41 bins of 1 d.
gw::fields::Grid case_grid() { return gw::fields::Grid::uniform_1d(0.0, 41.0, 41); }

}  // namespace

// The discrete rest state (InitialProfile::steady) is a fixed point: over 1000 time units every
// frame keeps n and T of the start to 1e-7 and stays at rest, for closure sets without and with
// the density-gradient heat flux (garzo-dufty), and it is the steady solver's state.
TEST(DynamicRun, SteadyStartStaysSteady) {
  for (const char* closure : {"rivas2015", "garzo-dufty", "kinetic"}) {
    SCOPED_TRACE(closure);
    gc::DynamicParams p = leidenfrost(gc::InitialProfile::steady);
    p.closure = closure;
    gc::DynamicRun run(p);
    const auto frames = frames_of(run, 100.0, 1000.0);
    ASSERT_EQ(frames.size(), 11u);
    const gc::DynamicSolution& first = frames.front().profile;
    for (const auto& f : frames) {
      EXPECT_LT(max_relative(f.profile.n, first.n), 1e-7) << "t = " << f.sample.t;
      EXPECT_LT(max_relative(f.profile.T, first.T), 1e-7) << "t = " << f.sample.t;
      EXPECT_LT(f.sample.max_mach, 1e-6) << "t = " << f.sample.t;
    }
    const gc::SteadySolution s = gc::solve_steady(gc::steady_params(run.params()));
    std::vector<double> n_steady(s.n.rbegin(), s.n.rend());
    EXPECT_LT(max_relative(frames.back().profile.n, n_steady), 1e-6);
    EXPECT_DOUBLE_EQ(frames.back().sample.t, 1000.0);
  }
}

// Mass: sum n h = N in every frame on the native cells, and on the Eulerian grid of the history
// what lies on the grid plus what the native cells hold above it is N, to round-off.
TEST(DynamicRun, MassConservedInEveryFrame) {
  gc::DynamicRun run(leidenfrost(gc::InitialProfile::uniform));
  gc::DynamicHistory history(case_grid());
  history.add(run.frame());
  run.advance(100.0, every(5.0, 100.0), [&](const gc::DynamicFrame& f) {
    double native = 0.0;
    for (std::size_t j = 0; j < f.profile.n.size(); ++j)
      native += f.profile.n[j] * (f.profile.z_faces[j + 1] - f.profile.z_faces[j]);
    EXPECT_NEAR(native, 12.0, 1e-12) << "t = " << f.sample.t;
    history.add(f);
  });
  ASSERT_EQ(history.frames(), 21u);
  bool above = false;  // the uniform start expands beyond the grid: the test sees both terms
  for (const auto& r : history.rows()) {
    EXPECT_NEAR(r.mass_on_grid + r.mass_above_grid, 12.0, 1e-12) << "t = " << r.t;
    above = above || r.mass_above_grid > 1e-3;
  }
  EXPECT_TRUE(above);
}

// Energy: E(t) - E(0) = wall heat in - dissipated in every frame, to the integration tolerance
// (relative to the heat throughput); the instantaneous balance holds in the steady state only.
TEST(DynamicRun, EnergyBudgetCloses) {
  gc::DynamicRun run(leidenfrost(gc::InitialProfile::uniform));
  const auto frames = frames_of(run, 10.0, 300.0);
  const gc::DynamicSample& a = frames.front().sample;
  double worst = 0.0;
  for (const auto& f : frames) {
    const gc::DynamicSample& s = f.sample;
    const double throughput = s.wall_heat_in + s.dissipated + 1e-300;
    worst = std::max(worst, std::abs((s.total_energy - a.total_energy) - (s.wall_heat_in - s.dissipated)) / throughput);
    EXPECT_NEAR(s.total_energy, s.kinetic + s.internal + s.potential, 1e-12 * s.total_energy);
  }
  EXPECT_LT(worst, 1e-7);
  // Not trivially closed: the bed lost energy on the way (cooling collapse of the uniform start).
  EXPECT_LT(frames.back().sample.total_energy, 0.8 * a.total_energy);
}

// A uniform start relaxes to the steady solution: after 2000 time units the profile agrees with
// solve_steady on the same grid to 1e-4 in n and T.
TEST(DynamicRun, UniformStartRelaxesToSteadySolution) {
  gc::DynamicRun run(leidenfrost(gc::InitialProfile::uniform));
  gc::DynamicFrame last;
  run.advance(2000.0, {2000.0}, [&](const gc::DynamicFrame& f) { last = f; });
  ASSERT_DOUBLE_EQ(last.sample.t, 2000.0);
  const gc::SteadySolution s = gc::solve_steady(gc::steady_params(run.params()));
  std::vector<double> n_steady(s.n.rbegin(), s.n.rend()), T_steady(s.T.rbegin(), s.T.rend());
  EXPECT_LT(max_relative(last.profile.n, n_steady), 1e-4);
  EXPECT_LT(max_relative(last.profile.T, T_steady), 1e-4);
  // Not converged at the start: the uniform profile is far from it.
  gc::DynamicRun fresh(leidenfrost(gc::InitialProfile::uniform));
  EXPECT_GT(max_relative(fresh.frame().profile.n, n_steady), 0.5);
}

// Stopped at t ~ 30, saved (checkpoint file with state and history), loaded and continued with
// CVodeReInit: the frames agree with an uninterrupted run to the integration tolerance (rtol
// 1e-8; bound 1e-6), and not bit for bit (the restart changes the step sequence).
TEST(DynamicRun, ContinuedRunAgreesToTolerance) {
  const gc::DynamicParams p = leidenfrost(gc::InitialProfile::uniform);
  const std::vector<double> times = every(5.0, 100.0);
  gc::DynamicRun whole(p);
  gc::DynamicHistory h_whole(case_grid());
  h_whole.add(whole.frame());
  ASSERT_TRUE(whole.advance(100.0, times, [&](const gc::DynamicFrame& f) { h_whole.add(f); }));

  const auto file = gw::test::scratch_path("gw_dynamic_checkpoint", ".h5");
  {
    gc::DynamicRun first(p);
    gc::DynamicHistory h(case_grid());
    h.add(first.frame());
    const bool done = first.advance(100.0, times, [&](const gc::DynamicFrame& f) { h.add(f); },
                                    [](double t, std::int64_t) { return t < 30.0; });
    ASSERT_FALSE(done);
    EXPECT_GE(first.time(), 30.0);
    EXPECT_LT(first.time(), 35.0);
    gc::save_dynamic_checkpoint(file, first.state(), h);
  }
  gc::DynamicState state;
  gc::DynamicHistory h;
  gc::load_dynamic_checkpoint(file, state, h);
  std::filesystem::remove(file);
  ASSERT_EQ(h.frames(), 7u);  // t = 0, 5, ..., 30
  gc::DynamicRun second(p, state);
  EXPECT_EQ(second.time(), state.t);
  EXPECT_EQ(second.steps(), state.steps);
  ASSERT_TRUE(second.advance(100.0, times, [&](const gc::DynamicFrame& f) { h.add(f); }));
  ASSERT_EQ(h.frames(), h_whole.frames());
  double differs = 0.0;
  for (std::size_t k = 0; k < h.fields().size(); ++k) {
    const auto& name = h.fields()[k].name;
    if (name != "number_density" && name != "temperature") continue;
    const auto& a = h.fields()[k].value;
    const auto& b = h_whole.fields()[k].value;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (b[i] > 1e-6) differs = std::max(differs, std::abs(a[i] / b[i] - 1.0));
  }
  EXPECT_LT(differs, 1e-6);
  EXPECT_GT(differs, 0.0);
  for (std::size_t i = 0; i < h.frames(); ++i) EXPECT_EQ(h.rows()[i].t, h_whole.rows()[i].t);
}

TEST(DynamicRun, RefusesAStateOfAnotherRun) {
  gc::DynamicParams p = leidenfrost(gc::InitialProfile::uniform);
  gc::DynamicRun run(p);
  gc::DynamicState s = run.state();
  p.cells = 50;
  EXPECT_THROW(gc::DynamicRun(p, s), gw::InputError);
  p.cells = 100;
  s.y[3] = std::nan("");
  EXPECT_THROW(gc::DynamicRun(p, s), gw::InputError);
  EXPECT_THROW(run.advance(10.0, {5.0, 2.0}, {}), gw::InputError);  // unsorted output times
  EXPECT_THROW(run.advance(-1.0, {}, {}), gw::InputError);         // backwards
}

// An initial field file whose mass is not the filling is refused with a message naming the file.
TEST(DynamicRun, RefusesAnInitialFileOfAnotherFilling) {
  gc::SteadyParams other = gc::steady_params(leidenfrost(gc::InitialProfile::steady));
  other.filling = 6.0;
  other.cells = 100;
  const auto file = gw::test::scratch_path("gw_dynamic_initial", ".h5");
  gw::fields::write(gc::solve_steady(other).fields(case_grid()), file.string());
  gc::DynamicParams p = leidenfrost(gc::InitialProfile::file);
  p.initial_file = file.string();
  try {
    gc::DynamicRun run(p);
    ADD_FAILURE() << "accepted a file of 6 particles per base for filling 12";
  } catch (const gw::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    EXPECT_NE(what.find("must agree to 1%"), std::string::npos) << what;
  }
  std::filesystem::remove(file);
  std::filesystem::remove(gw::fields::xdmf_path_for(file.string()));
}

// A 2D map, a profile without temperature and a file that is not a field file are refused
// before anything is solved, naming the file and what is wrong.
TEST(DynamicRun, RefusesUnusableInitialFiles) {
  const auto refused = [](const std::string& path, const std::string& why) {
    gc::DynamicParams p = leidenfrost(gc::InitialProfile::file);
    p.initial_file = path;
    try {
      gc::DynamicRun run(p);
      ADD_FAILURE() << "accepted " << path;
    } catch (const gw::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("initial file " + path), std::string::npos) << what;
      EXPECT_NE(what.find(why), std::string::npos) << what;
    }
  };
  const gc::SteadySolution s = gc::solve_steady(gc::steady_params(leidenfrost(gc::InitialProfile::steady)));
  const auto map = gw::test::scratch_path("gw_dynamic_map", ".h5");
  {
    gw::fields::FieldSet fs;
    fs.grid = gw::fields::Grid::uniform_2d(0.0, 5.0, 5, 0.0, 41.0, 41);
    for (const char* name : {"number_density", "temperature"})
      fs.add({name, "1", "test", false, std::vector<double>(fs.grid.size(), 0.3), {}, {}});
    gw::fields::write(fs, map.string());
  }
  refused(map.string(), "a 5 x 41 x-z map, not a 1D z profile");
  const auto no_T = gw::test::scratch_path("gw_dynamic_no_temperature", ".h5");
  {
    const gw::fields::FieldSet full = s.fields(case_grid());
    gw::fields::FieldSet fs;
    fs.grid = full.grid;
    fs.add(full.at("number_density"));
    gw::fields::write(fs, no_T.string());
  }
  refused(no_T.string(), "no field 'temperature'");
  const auto text = gw::test::scratch_path("gw_dynamic_text", ".h5");
  std::ofstream(text) << "not a field file\n";
  refused(text.string(), "not an HDF5 file");
  refused(text.string() + ".absent", "does not exist");
  for (const auto& f : {map, no_T})
    for (const auto& g : {f.string(), gw::fields::xdmf_path_for(f.string())}) std::filesystem::remove(g);
  std::filesystem::remove(text);
}

// A series-only history (lfo --continuum's) keeps the rows alone and comes back from a checkpoint
// file as written, still series-only.
TEST(DynamicHistory, SeriesOnlyKeepsTheRowsThroughACheckpoint) {
  gc::DynamicRun run(leidenfrost(gc::InitialProfile::uniform));
  gc::DynamicHistory history = gc::DynamicHistory::series_only();
  EXPECT_FALSE(history.has_profiles());
  history.add(run.frame());
  run.advance(10.0, every(2.5, 10.0), [&](const gc::DynamicFrame& f) { history.add(f); });
  ASSERT_EQ(history.frames(), 5u);
  EXPECT_TRUE(history.fields().empty());
  EXPECT_TRUE(history.z_faces().empty());
  EXPECT_THROW((void)history.frame_fields(0), gw::Error);
  const auto file = gw::test::scratch_path("gw_dynamic_series", ".h5");
  gc::save_dynamic_checkpoint(file, run.state(), history);
  gc::DynamicState state;
  gc::DynamicHistory back;
  gc::load_dynamic_checkpoint(file, state, back);
  std::filesystem::remove(file);
  EXPECT_FALSE(back.has_profiles());
  ASSERT_EQ(back.frames(), history.frames());
  for (std::size_t i = 0; i < back.frames(); ++i) {
    EXPECT_EQ(back.rows()[i].t, history.rows()[i].t);
    EXPECT_EQ(back.rows()[i].centre_of_mass, history.rows()[i].centre_of_mass);
    EXPECT_EQ(back.rows()[i].total_energy, history.rows()[i].total_energy);
    EXPECT_EQ(back.rows()[i].wall_heat_in, history.rows()[i].wall_heat_in);
    EXPECT_EQ(back.rows()[i].steps, history.rows()[i].steps);
  }
  EXPECT_EQ(state.y, run.state().y);
}

// The files: the HDF5 history reads back as written, the XDMF is a temporal collection of one grid
// per frame with the frame times, the CSV has one row per frame.
TEST(DynamicHistory, FilesHoldEveryFrame) {
  gc::DynamicRun run(leidenfrost(gc::InitialProfile::uniform));
  gc::DynamicHistory history(case_grid());
  history.add(run.frame());
  run.advance(20.0, every(2.5, 20.0), [&](const gc::DynamicFrame& f) { history.add(f); });
  ASSERT_EQ(history.frames(), 9u);
  const auto h5 = gw::test::scratch_path("gw_dynamic_history", ".h5");
  auto xmf = h5;
  xmf.replace_extension(".xmf");
  const auto csv = gw::test::scratch_path("gw_dynamic_history", ".csv");
  gw::Provenance prov = gw::make_provenance("continuum", "test");
  prov.case_name = "leidenfrost";
  prov.case_toml = "[case]\nname = \"leidenfrost\"\n";
  gc::write_history(history, h5, prov, {{"duration", 20.0}});
  gc::write_history_csv(history, csv, prov);

  {
    namespace h5l = gw::fields::h5;
    const h5l::Handle f = h5l::open_file_readonly(h5.string());
    EXPECT_EQ(h5l::read_string_attribute(f.get(), "format", "/"), "gw-continuum-dynamic");
    const h5l::Handle p = h5l::open_group(f.get(), "provenance", "/provenance");
    EXPECT_EQ(h5l::read_string_attribute(p.get(), "case_name", "/provenance"), "leidenfrost");
    const gc::DynamicHistory back = gc::DynamicHistory::read(f.get(), "");
    ASSERT_EQ(back.frames(), history.frames());
    EXPECT_EQ(back.grid(), history.grid());
    ASSERT_EQ(back.fields().size(), history.fields().size());
    for (std::size_t k = 0; k < back.fields().size(); ++k) EXPECT_EQ(back.fields()[k].value, history.fields()[k].value);
    EXPECT_EQ(back.z_faces(), history.z_faces());
    for (std::size_t i = 0; i < back.frames(); ++i) {
      EXPECT_EQ(back.rows()[i].t, history.rows()[i].t);
      EXPECT_EQ(back.rows()[i].dissipated, history.rows()[i].dissipated);
      EXPECT_EQ(back.rows()[i].steps, history.rows()[i].steps);
    }
  }

  std::ifstream in(xmf);
  std::stringstream text;
  text << in.rdbuf();
  const std::string x = text.str();
  EXPECT_NE(x.find("GridType=\"Collection\" CollectionType=\"Temporal\""), std::string::npos);
  std::size_t grids = 0, at = 0;
  while ((at = x.find("<Grid Name=\"frame ", at)) != std::string::npos) ++grids, ++at;
  EXPECT_EQ(grids, history.frames());
  EXPECT_NE(x.find("<Time Value=\"2.5\"/>"), std::string::npos);
  EXPECT_NE(x.find("<Time Value=\"20\"/>"), std::string::npos);
  EXPECT_NE(x.find(h5.filename().string() + ":/fields/temperature"), std::string::npos);
  // Well-formed enough for a reader: every opened element is closed.
  for (const char* tag : {"Grid", "Attribute", "DataItem", "Geometry"}) {
    std::size_t open = 0, close = 0, p = 0;
    while ((p = x.find(std::string("<") + tag + " ", p)) != std::string::npos) ++open, ++p;
    p = 0;
    while ((p = x.find(std::string("</") + tag + ">", p)) != std::string::npos) ++close, ++p;
    EXPECT_EQ(open, close) << tag;
  }

  std::ifstream c(csv);
  std::string line, header;
  std::size_t rows = 0;
  while (std::getline(c, line)) {
    if (line.rfind("#", 0) == 0) continue;
    if (header.empty()) header = line;
    else ++rows;
  }
  EXPECT_EQ(rows, history.frames());
  EXPECT_EQ(header.rfind("t,steps,z_cm,total_energy,kinetic,internal,potential,wall_heat_flux,wall_heat_in,"
                         "dissipation,dissipated,max_mach",
                         0),
            0u)
      << header;
  for (const auto& p : {h5, xmf, csv}) std::filesystem::remove(p);
}
