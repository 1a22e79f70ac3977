#pragma once
// The rivas2015 Leidenfrost regression set (thesis Fig. 6.2 cases): parameters, text format and
// reader/writer shared by the regression test and the program that regenerates the reference.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gw/common/error.hpp"
#include "gw/continuum/steady.hpp"

namespace gw::continuum::regression {

inline constexpr const char* kReferencePath = "data/reference/continuum/rivas2015_leidenfrost.txt";
inline const std::vector<double> kTemperatures = {15.0, 30.0, 50.0, 60.0};

/// F = 12, r = 0.95, 2D, d = m = g = 1, thermal wall; 500 cells on the default stretched grid.
inline SteadyParams params(double T0) {
  SteadyParams p;
  p.closure = "rivas2015";
  p.dimension = 2;
  p.filling = 12.0;
  p.restitution = 0.95;
  p.T0 = T0;
  p.cells = 500;
  return p;
}

struct Profile {
  double T0 = 0.0;
  std::vector<double> sigma, z, n, T;
};

/// Text: '#' comment lines, then per case a line "case T0=<value> cells=<M>" followed by M lines
/// "sigma z n T" (cell centres, top to wall, %.17g).
inline std::string format(const std::vector<SteadySolution>& sols) {
  std::ostringstream os;
  os << "# gw continuum regression reference: rivas2015 steady Leidenfrost profiles\n"
        "# 2D, d = m = g = 1, N = 12 per unit base length, r = 0.95, thermal wall at T0, default grid\n"
        "# regenerate ONLY deliberately: build target continuum_make_reference and run it from the\n"
        "# repository root (writes this file); columns: sigma z n T (cell centres, top to wall)\n";
  char buf[128];
  for (const auto& s : sols) {
    os << "case T0=" << s.params.T0 << " cells=" << s.params.cells << "\n";
    for (std::size_t i = 0; i < s.T.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g\n", s.sigma[i], s.z[i], s.n[i], s.T[i]);
      os << buf;
    }
  }
  return os.str();
}

inline std::vector<Profile> read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw gw::Error("regression reference " + path + ": cannot open");
  std::vector<Profile> out;
  std::string line;
  int expected = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("case ", 0) == 0) {
      Profile p;
      if (std::sscanf(line.c_str(), "case T0=%lf cells=%d", &p.T0, &expected) != 2)
        throw gw::Error("regression reference " + path + ": bad case line '" + line + "'");
      out.push_back(p);
      continue;
    }
    if (out.empty()) throw gw::Error("regression reference " + path + ": data before a case line");
    std::istringstream is(line);
    double s, zz, nn, T;
    if (!(is >> s >> zz >> nn >> T)) throw gw::Error("regression reference " + path + ": bad line '" + line + "'");
    auto& p = out.back();
    p.sigma.push_back(s);
    p.z.push_back(zz);
    p.n.push_back(nn);
    p.T.push_back(T);
  }
  return out;
}

}  // namespace gw::continuum::regression
