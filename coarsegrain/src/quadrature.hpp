#pragma once
// Gauss-Legendre nodes and weights on [-1, 1] (internal).
#include <vector>

namespace gw::coarsegrain::detail {

struct GaussLegendre {
  std::vector<double> x, w;
};

/// 12-point rule (exact for polynomials of degree 23), computed once by Newton iteration.
const GaussLegendre& gauss_legendre();

}  // namespace gw::coarsegrain::detail
