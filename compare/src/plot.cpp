#include "gw/compare/plot.hpp"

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
    fs::rename(tmp, target);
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

/// The plot commands (run_gnuplot adds the terminal and output lines).
std::string script(const std::string& title, const std::vector<NamedFieldSet>& cont, bool deviations) {
  std::ostringstream s;
  s << "set multiplot layout 2,2 title '" << title << (deviations ? " — deviation / standard error" : "")
    << "'\nset key top right\nset xlabel 'z / d'\n";
  for (const auto& field : compared_fields()) {
    s << "set title '" << field << "'\n";
    const std::string dat = field + ".dat";
    if (deviations) {
      s << "set ylabel '(p - c) / err'\nplot 0 notitle lc 'gray'";
      for (std::size_t k = 0; k < cont.size(); ++k)
        s << fmt::format(", '{}' using 1:(($3 > 0) ? (($2 - ${})/$3) : NaN) with linespoints title '{}'", dat,
                         4 + k, cont[k].label);
      s << "\n";
    } else {
      s << "set ylabel '" << field << "'\n";
      s << fmt::format("plot '{}' using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.3 "
                       "lc 'gray' title 'particles ± 1 s.e.', '{}' using 1:2 with lines lc 'black' "
                       "title 'particles'",
                       dat, dat);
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
    for (auto& image : run_gnuplot(dir, dev ? "deviations" : "profiles", "1400,1000", script(title, cont, dev)))
      images.push_back(std::move(image));
  return images;
}

}  // namespace gw::compare
