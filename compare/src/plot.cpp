#include "gw/compare/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/compare/report.hpp"

namespace gw::compare {
namespace fs = std::filesystem;

bool plotting_available() {
  return std::system("gnuplot -e \"set terminal pngcairo; set terminal svg\" >/dev/null 2>&1") == 0;
}

std::vector<fs::path> run_gnuplot(const fs::path& dir, const std::string& stem, const std::string& size,
                                  const std::string& body) {
  const fs::path work = dir / "plot-data";
  std::vector<fs::path> images;
  for (auto [ext, term] : {std::pair{"png", "pngcairo size " + size + " font ',11'"},
                           std::pair{"svg", "svg size " + size + " dynamic font ',11'"}}) {
    const fs::path target = dir / (stem + "." + ext);
    const fs::path tmp = temporary_path_for(target);
    const std::string gp = stem + "-" + ext + ".gp";
    write_text_atomically(work / gp, "set terminal " + term + " noenhanced\nset output '" +
                                         fs::absolute(tmp).string() + "'\n" + body);
    const std::string cmd = "cd '" + work.string() + "' && gnuplot '" + gp + "' >gnuplot.log 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error("gnuplot failed making " + target.string() + " (see " + (work / "gnuplot.log").string() + ")");
    }
    move_into_place(tmp, target);
    images.push_back(target);
  }
  return images;
}

namespace {

// One whitespace-separated table per file: z, particle value, error, then one column per closure.
std::string data_table(const fields::FieldSet& p, const std::vector<NamedFieldSet>& cont,
                       const std::string& field) {
  std::ostringstream o;
  const auto zc = p.grid.z_centres();
  const fields::Field* pf = p.find(field);
  o << "# z particles error";
  for (const auto& c : cont) o << ' ' << c.label;
  o << '\n';
  for (std::size_t i = 0; i < zc.size(); ++i) {
    o << fmt::format("{:.9g}", zc[i]);
    const double v = pf ? pf->value[i] : NAN;
    const double e = (pf && !pf->error.empty()) ? pf->error[i] : 0.0;
    o << fmt::format(" {:.9g} {:.9g}", v, e);
    for (const auto& c : cont) {
      const fields::Field* cf = c.fields->find(field);
      o << fmt::format(" {:.9g}", cf ? cf->value[i] : NAN);
    }
    o << '\n';
  }
  return o.str();
}

/// A gnuplot single-quoted string: a quote inside is written twice.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char ch : text) {
    out += ch;
    if (ch == '\'') out += '\'';
  }
  return out + "'";
}

/// What one panel says about its field: the y label with the field's units, the panel title, and
/// the legend entry of the error band.
struct Panel {
  std::string ylabel, title, band;
};

Panel panel_for(const fields::FieldSet& p, const std::vector<NamedFieldSet>& cont, const std::string& field) {
  const fields::Field* pf = p.find(field);
  const std::string units = pf ? pf->units : std::string("?");
  Panel panel;
  if (field == fields::names::packing_fraction) {
    panel.title = "packing fraction";
    panel.ylabel = "packing fraction (dimensionless)";
  } else if (field == fields::names::temperature) {
    panel.title = "granular temperature T";
    panel.ylabel = "T [" + units + "]";
  } else if (field == fields::names::nT) {
    panel.title = "nT";
    panel.ylabel = "nT [" + units + "]";
  } else if (field == fields::names::mach_number) {
    // The steady continuum bed is static (M = 0); what the particles show is their sampling noise.
    panel.title = "Mach number |u|/c: the particles' value is a noise floor (continuum static, M = 0)";
    panel.ylabel = "|u|/c (dimensionless)";
  } else {
    panel.title = field;
    panel.ylabel = field + " [" + units + "]";
  }
  // At long averaging times the band of one standard error is thinner than the plotted line; the
  // legend says so instead of drawing a band nobody can see.
  double lo = INFINITY, hi = -INFINITY, max_err = 0.0;
  auto take = [&](const fields::Field* f) {
    if (!f) return;
    for (double v : f->value) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  };
  take(pf);
  for (const auto& c : cont) take(c.fields->find(field));
  if (pf)
    for (double e : pf->error)
      if (std::isfinite(e)) max_err = std::max(max_err, e);
  panel.band = "particles ± 1 s.e.";
  if (hi > lo && 2.0 * max_err < 0.01 * (hi - lo))
    panel.band += fmt::format(" (narrower than the line: s.e. <= {:.2g})", max_err);
  return panel;
}

/// The plot commands (run_gnuplot adds the terminal and output lines).
std::string script(const std::string& title, const fields::FieldSet& p, const std::vector<NamedFieldSet>& cont,
                   bool deviations) {
  std::ostringstream s;
  s << "set multiplot layout 2,2 title " << quoted(title + (deviations ? " — deviation / standard error" : ""))
    << "\nset key top right\nset xlabel 'z [d]'\n";
  for (const auto& field : compared_fields()) {
    const Panel panel = panel_for(p, cont, field);
    s << "set title " << quoted(panel.title) << "\n";
    const std::string dat = field + ".dat";
    if (deviations) {
      s << "set ylabel '(p - c) / s.e. (dimensionless)'\nplot 0 notitle lc 'gray'";
      for (std::size_t k = 0; k < cont.size(); ++k)
        s << fmt::format(", '{}' using 1:(($3 > 0) ? (($2 - ${})/$3) : NaN) with linespoints title '{}'", dat,
                         4 + k, cont[k].label);
      s << "\n";
    } else {
      s << "set ylabel " << quoted(panel.ylabel) << "\n";
      s << fmt::format("plot '{}' using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.3 "
                       "lc 'gray' title {}, '{}' using 1:2 with lines lc 'black' "
                       "title 'particles'",
                       dat, quoted(panel.band), dat);
      for (std::size_t k = 0; k < cont.size(); ++k)
        s << fmt::format(", '{}' using 1:{} with lines lw 2 title '{}'", dat, 4 + k, cont[k].label);
      s << "\n";
    }
  }
  s << "unset multiplot\n";
  return s.str();
}

}  // namespace

std::vector<fs::path> write_plots(const fs::path& dir, const std::string& title,
                                  const fields::FieldSet& particles, const std::vector<NamedFieldSet>& cont) {
  const fs::path work = dir / "plot-data";
  fs::create_directories(work);
  for (const auto& field : compared_fields())
    write_text_atomically(work / (field + ".dat"), data_table(particles, cont, field));
  std::vector<fs::path> images;
  for (bool dev : {false, true})
    for (auto& image : run_gnuplot(dir, dev ? "deviations" : "profiles", "1400,1000", script(title, particles, cont, dev)))
      images.push_back(std::move(image));
  return images;
}

}  // namespace gw::compare
