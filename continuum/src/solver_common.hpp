#pragma once
// Pieces the steady (KINSOL) and the dynamic (CVODE) solver share (internal to gw_continuum).
#include <memory>
#include <sstream>
#include <string>

#include "gw/continuum/closure.hpp"

namespace gw::continuum::detail {

/// The closure set of SteadyParams or DynamicParams at restitution r. make_closure validates the
/// name, dimension, d, m, r and Pr.
template <class Params>
std::shared_ptr<const Closure> closure_of(const Params& p, double restitution) {
  ClosureParams c;
  c.dimension = p.dimension;
  c.diameter = p.diameter;
  c.mass = p.mass;
  c.restitution = restitution;
  c.prandtl = p.prandtl;
  return make_closure(p.closure, c);
}

/// SUNDIALS error handler (KINSetErrHandlerFn, CVodeSetErrHandlerFn): keeps the last message in
/// the std::string passed as user data, for the solver's own error report.
inline void keep_last_error(int code, const char* module, const char* function, char* msg, void* data) {
  auto* out = static_cast<std::string*>(data);
  std::ostringstream os;
  os << module << "/" << function << " (" << code << "): " << msg;
  *out = os.str();
}

}  // namespace gw::continuum::detail
