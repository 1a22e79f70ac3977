#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include <fmt/format.h>

#include "gw/common/atomic_file.hpp"
#include "gw/compare/plot.hpp"

namespace gw::studies {
namespace fs = std::filesystem;

namespace {

/// One table per field: z, then value and error of every profile (NaN where there is no error).
std::string plot_table(const std::vector<double>& z, const std::vector<Profile>& cols) {
  std::ostringstream o;
  for (std::size_t i = 0; i < z.size(); ++i) {
    o << fmt::format("{:.9g}", z[i]);
    for (const auto& c : cols)
      o << fmt::format(" {:.9g} {:.9g}", i < c.value.size() ? c.value[i] : NAN, i < c.error.size() ? c.error[i] : NAN);
    o << '\n';
  }
  return o.str();
}

}  // namespace

std::vector<fs::path> write_totals_plot(const fs::path& dir, const std::string& title,
                                        const std::vector<MemberResult>& members, double continuum_T) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  std::ostringstream t;
  t << "# d I_d/d kT_t/m d*kT_t/(m*I_d)\n";
  for (const auto& m : members)
    t << fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}\n", m.d, m.total_dissipation / m.d, m.total_temperature,
                     m.d * m.total_temperature / m.total_dissipation);
  write_text_atomically(work / "totals.dat", t.str());
  std::ostringstream s;
  s << "set multiplot layout 1,3 title '" << title << " (thesis Fig. 5.3)'\nset logscale x 2\nset xlabel 'd / d_ref'\n"
    << "set title 'I_d / d'\nplot 'totals.dat' using 1:2 with linespoints pt 7 notitle\n"
    << fmt::format("set title 'k_B T_t / m'\nplot 'totals.dat' using 1:3 with linespoints pt 7 notitle, {:.9g} "
                   "with lines lc 'black' title 'continuum'\n",
                   continuum_T)
    << "set title 'd k_B T_t / (m I_d)'\nplot 'totals.dat' using 1:4 with linespoints pt 7 notitle\n"
    << "unset multiplot\n";
  return compare::run_gnuplot(dir, "totals", "1500,500", s.str());
}

std::vector<fs::path> write_study_plots(const fs::path& dir, const StudyPlot& p) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  write_text_atomically(work / "packing_fraction.dat", plot_table(p.z, p.phi));
  write_text_atomically(work / "temperature_per_mass.dat", plot_table(p.z, p.T));
  std::ostringstream s;
  s << "set multiplot layout 1,2 title '" << p.title << "'\nset key top right\nset xlabel 'z / d_ref'\n"
    << "set style fill transparent solid 0.25 noborder\n";
  if (p.z_top > 0) s << fmt::format("set xrange [0:{:.9g}]\n", p.z_top);
  const std::tuple<const char*, const char*, const char*> panels[] = {
      {"packing_fraction.dat", "packing fraction", "packing fraction (dimensionless)"},
      {"temperature_per_mass.dat", "k_B T / m", "k_B T / m [g d_ref]"}};
  for (const auto& [file, panel_title, ylabel] : panels) {
    s << "set title '" << panel_title << " (bands: standard errors)'\nset ylabel '" << ylabel << "'\nplot ";
    for (std::size_t k = 0; k < p.labels.size(); ++k) {
      const std::size_t v = 2 + 2 * k, e = v + 1;
      s << fmt::format("{}'{}' using 1:(${}-${}):(${}+${}) with filledcurves lc {} notitle, "
                       "'{}' using 1:{} with linespoints pt 7 ps 0.5 lc {} title '{}'",
                       k ? ", " : "", file, v, e, v, e, k + 1, file, v, k + 1, p.labels[k]);
    }
    for (std::size_t c = 0; c < p.closures.size(); ++c)
      s << fmt::format(", '{}' using 1:{} with lines lw 2 dt {} lc 'black' title 'continuum ({})'", file,
                       2 + 2 * (p.labels.size() + c), c + 1, p.closures[c]);
    s << "\n";
  }
  s << "unset multiplot\n";
  return compare::run_gnuplot(dir, "profiles", "1400,600", s.str());
}

std::vector<fs::path> write_lfo_scaling_plot(const fs::path& dir, const VibratedReport& r) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  std::ostringstream t;
  t << "# d a0 a0_error w0 w0_error (reference units)\n";
  const double S0 = r.members.front().S;
  for (const auto& m : r.members)
    if (m.S == S0)  // an edge w0 is not measured: a missing point ("?" to gnuplot)
      t << fmt::format("{:.9g} {:.9g} {:.9g} {} {}\n", m.d, m.a0, m.a0_error,
                       m.w0_resolved ? fmt::format("{:.9g}", m.w0) : "?", m.w0_resolved ? fmt::format("{:.9g}", m.w0_error) : "?");
  write_text_atomically(work / "lfo_scaling.dat", t.str());
  std::ostringstream s;
  s << "set multiplot layout 1,2 title '" << r.name << " (thesis Fig. 5.4)'\nset logscale x 2\nset xlabel 'd / d_ref'\n"
    << "set offsets graph 0.1, graph 0.1, graph 0.1, graph 0.1\n"
    << "set logscale y\nset title 'a_0 = std(z_cm) / d_ref'\nplot 'lfo_scaling.dat' using 1:2:3 with yerrorbars pt 7 "
       "title 'a_0'";
  if (r.a0_fit)
    s << fmt::format(", {:.9g}*x**({:.9g}) with lines title 'fit d^({:.3f} +- {:.3f})'", r.a0_fit->prefactor,
                     r.a0_fit->exponent, r.a0_fit->exponent, r.a0_fit->scaled_error);
  s << "\nunset logscale y\nset title 'w_0 / sqrt(g/d_ref)'\n";
  const bool any_w0 =
      std::any_of(r.members.begin(), r.members.end(), [&](const auto& m) { return m.S == S0 && m.w0_resolved; });
  if (!any_w0) {
    // An empty panel: gnuplot refuses a plot without one defined point, so a constant below the y range.
    s << "set label 1 'w_0 not resolved at any d' at graph 0.25, graph 0.5\nset yrange [0:1]\nplot [0.1:1] -1 notitle\n"
         "unset multiplot\n";
    return compare::run_gnuplot(dir, "lfo", "1400,600", s.str());
  }
  s << "plot 'lfo_scaling.dat' using 1:4:5 with yerrorbars pt 7 title 'w_0'";
  if (r.w0_fit)
    s << fmt::format(", {:.9g}*x**({:.9g}) with lines title 'fit d^({:.3f} +- {:.3f})'", r.w0_fit->prefactor,
                     r.w0_fit->exponent, r.w0_fit->exponent, r.w0_fit->scaled_error);
  s << "\nunset multiplot\n";
  return compare::run_gnuplot(dir, "lfo", "1400,600", s.str());
}

std::vector<fs::path> write_convection_plot(const fs::path& dir, const VibratedReport& r) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  std::vector<double> ds;
  for (const auto& m : r.members)
    if (std::find(ds.begin(), ds.end(), m.d) == ds.end()) ds.push_back(m.d);
  std::ostringstream t;
  for (double d : ds) {
    t << "# d = " << d << ": S C C_error C_window C_window_error (NaN: no windows)\n";
    for (const auto& m : r.members)
      if (m.d == d && m.has_C)
        t << fmt::format("{:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", m.S, m.C, m.C_error,
                         m.has_C_window ? m.C_window : std::nan(""), m.has_C_window ? m.C_window_error : std::nan(""));
    t << "\n\n";
  }
  write_text_atomically(work / "convection.dat", t.str());
  std::ostringstream o;
  o << "# d S_star error\n";
  for (const auto& on : r.onsets)
    if (on.onset.found) o << fmt::format("{:.9g} {:.9g} {:.9g}\n", on.d, on.onset.S_star, on.onset.error);
  write_text_atomically(work / "onset.dat", o.str());
  std::ostringstream s;
  s << "set multiplot layout 1,2 title '" << r.name << " (thesis Fig. 5.5)'\nset xlabel 'S'\n"
    << "set offsets graph 0.05, graph 0.05, graph 0.1, graph 0.1\n"
    << "set title '<C> / sqrt(g d_ref)'\nset key top left\nplot ";
  const bool windows = std::any_of(r.members.begin(), r.members.end(), [](const auto& m) { return m.has_C_window; });
  for (std::size_t k = 0; k < ds.size(); ++k) {
    s << fmt::format("{}'convection.dat' index {} using 1:2:3 with yerrorlines pt 7 title 'd = {:.4g}'", k ? ", " : "",
                     k, ds[k]);
    if (windows)
      s << fmt::format(", 'convection.dat' index {} using 1:4:5 with yerrorlines dt 2 pt 6 title 'd = {:.4g}, "
                       "windows'",
                       k, ds[k]);
  }
  s << "\nset title 'S*'\nset xlabel 'd / d_ref'\nset logscale x 2\n";
  bool any = false;
  for (const auto& on : r.onsets) any = any || on.onset.found;
  s << (any ? "plot 'onset.dat' using 1:2:3 with yerrorbars pt 7 title 'S* (C = A w)'\n"
            // An empty panel: gnuplot refuses a plot without one defined point, so a constant below the y range.
            : "set label 1 'no onset found' at graph 0.3, graph 0.5\nset yrange [0:1]\nplot [0.1:1] -1 notitle\n");
  s << "unset multiplot\n";
  return compare::run_gnuplot(dir, "convection", "1400,600", s.str());
}

}  // namespace gw::studies
