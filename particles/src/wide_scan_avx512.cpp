// AVX-512 level filter of the pair scan (wide_scan.hpp). Built with -mavx512f -mavx512vl
// -ffp-contract=off: every lane does the portable scan's operations in its order, with no fused
// multiply-add, so both scans keep the same candidates with the same contact times, bit for bit.
// GCC 12 reports -Wmaybe-uninitialized inside the header's _mm512_unpack*_pd (the undefined
// pass-through operand of their masked builtins): a false positive, silenced for the header only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop

#include "wide_scan.hpp"

namespace gw::particles::detail {

namespace {

// The records of eight particles (one 64-byte line each: x, v, t, counter and link) as eight
// rows, transposed so that column c holds field c of all eight: lane m belongs to particle m.
struct Columns {
  __m512d c[8];  // x0 x1 x2 v0 v1 v2 t, and the counter (low half) and link (high half)
};

inline Columns transpose(const __m512d r[8]) {
  Columns out;
  // Pairs of rows: a = fields 0 2 4 6, b = fields 1 3 5 7, lanes interleaved by row.
  __m512d a[4], b[4];
  for (int k = 0; k < 4; ++k) {
    a[k] = _mm512_unpacklo_pd(r[2 * k], r[2 * k + 1]);
    b[k] = _mm512_unpackhi_pd(r[2 * k], r[2 * k + 1]);
  }
  // Quads of rows: fields {0, 4} and {2, 6} from a, {1, 5} and {3, 7} from b.
  const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
  const __m512i hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  __m512d q04[2], q26[2], q15[2], q37[2];
  for (int k = 0; k < 2; ++k) {
    q04[k] = _mm512_permutex2var_pd(a[2 * k], lo, a[2 * k + 1]);
    q26[k] = _mm512_permutex2var_pd(a[2 * k], hi, a[2 * k + 1]);
    q15[k] = _mm512_permutex2var_pd(b[2 * k], lo, b[2 * k + 1]);
    q37[k] = _mm512_permutex2var_pd(b[2 * k], hi, b[2 * k + 1]);
  }
  // All eight rows: the first field of a quad pair from its low halves, the second from its high.
  const __m512i first = _mm512_set_epi64(11, 10, 9, 8, 3, 2, 1, 0);
  const __m512i second = _mm512_set_epi64(15, 14, 13, 12, 7, 6, 5, 4);
  out.c[0] = _mm512_permutex2var_pd(q04[0], first, q04[1]);
  out.c[4] = _mm512_permutex2var_pd(q04[0], second, q04[1]);
  out.c[2] = _mm512_permutex2var_pd(q26[0], first, q26[1]);
  out.c[6] = _mm512_permutex2var_pd(q26[0], second, q26[1]);
  out.c[1] = _mm512_permutex2var_pd(q15[0], first, q15[1]);
  out.c[5] = _mm512_permutex2var_pd(q15[0], second, q15[1]);
  out.c[3] = _mm512_permutex2var_pd(q37[0], first, q37[1]);
  out.c[7] = _mm512_permutex2var_pd(q37[0], second, q37[1]);
  return out;
}

template <bool Gravity, bool Shifted>
int filter(const WideScan& s, const std::uint32_t* ids, const std::uint32_t* cells, int n, WideLevel& out) {
  constexpr int Dim = 3;
  const __m512d zero = _mm512_setzero_pd();
  const __m512d now = _mm512_set1_pd(s.now);
  const __m512d horizon = _mm512_set1_pd(s.horizon);
  const __m512d minus_two = _mm512_set1_pd(-2.0);
  const __m256i self = _mm256_set1_epi32(static_cast<int>(s.self));
  [[maybe_unused]] const __m256i dim = _mm256_set1_epi32(Dim);
  const __m256i nil = _mm256_set1_epi32(-1);
  int n_roots = 0, n_next = 0;
  for (int m = 0; m < n; m += 8) {
    const __mmask8 lanes = n - m >= 8 ? __mmask8(0xff) : static_cast<__mmask8>((1u << (n - m)) - 1);
    const __m256i id = _mm256_mask_loadu_epi32(self, lanes, ids + m);  // idle lanes: self
    __m512d rows[8];
    for (int k = 0; k < 8; ++k) {
      const std::uint32_t j = m + k < n ? ids[m + k] : s.self;
      rows[k] = _mm512_load_pd(s.parts + static_cast<std::size_t>(j) * 8);
    }
    const Columns q = transpose(rows);
    // The list successors (high halves of the counter/link column) form the next level.
    const __m256i succ = _mm512_cvtepi64_epi32(_mm512_srli_epi64(_mm512_castpd_si512(q.c[7]), 32));
    const __mmask8 more = _mm256_mask_cmpneq_epi32_mask(lanes, succ, nil);
    const __m256i cell = _mm256_maskz_loadu_epi32(lanes, cells + m);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.next + n_next), _mm256_maskz_compress_epi32(more, succ));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.next_cell + n_next), _mm256_maskz_compress_epi32(more, cell));
    n_next += __builtin_popcount(more);
    const __m512d dt = _mm512_sub_pd(now, q.c[2 * Dim]);
    __m512d b = zero, r2 = zero, w2 = zero;
    [[maybe_unused]] __m256i shift_off{};
    if constexpr (Shifted) shift_off = _mm256_mullo_epi32(cell, dim);
    for (int k = 0; k < Dim; ++k) {
      const __m512d v = q.c[Dim + k];
      __m512d xj = _mm512_add_pd(q.c[k], _mm512_mul_pd(v, dt));
      if constexpr (Shifted)
        xj = _mm512_add_pd(xj, _mm512_mask_i32gather_pd(zero, lanes, shift_off, s.shift + k, 8));
      __m512d vj = v;
      if constexpr (Gravity) {
        if (k == Dim - 1) {
          xj = _mm512_sub_pd(xj, _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(0.5 * s.g), dt), dt));
          vj = _mm512_sub_pd(vj, _mm512_mul_pd(_mm512_set1_pd(s.g), dt));
        }
      }
      const __m512d r = _mm512_sub_pd(_mm512_set1_pd(s.xi[k]), xj);
      const __m512d w = _mm512_sub_pd(_mm512_set1_pd(s.vi[k]), vj);
      b = _mm512_add_pd(b, _mm512_mul_pd(r, w));
      r2 = _mm512_add_pd(r2, _mm512_mul_pd(r, r));
      w2 = _mm512_add_pd(w2, _mm512_mul_pd(w, w));
    }
    __m512d sigma = _mm512_set1_pd(s.d0);
    if (s.diam)
      sigma = _mm512_add_pd(_mm512_set1_pd(s.ri),
                            _mm512_div_pd(_mm512_mask_i32gather_pd(zero, lanes, id, s.diam, 8), _mm512_set1_pd(2.0)));
    const __m512d gap = _mm512_sub_pd(r2, _mm512_mul_pd(sigma, sigma));
    const __m512d disc = _mm512_sub_pd(_mm512_mul_pd(b, b), _mm512_mul_pd(w2, gap));
    const unsigned hit = _mm512_cmp_pd_mask(gap, zero, _CMP_LE_OQ) | _mm512_cmp_pd_mask(disc, zero, _CMP_GT_OQ);
    const unsigned far = _mm512_cmp_pd_mask(gap, zero, _CMP_GT_OQ) &
                         _mm512_cmp_pd_mask(gap, _mm512_mul_pd(_mm512_mul_pd(minus_two, b), horizon), _CMP_GE_OQ);
    const unsigned other = _mm256_mask_cmpneq_epi32_mask(lanes, id, self);
    const auto keep = static_cast<__mmask8>(_mm512_cmp_pd_mask(b, zero, _CMP_LT_OQ) & hit & ~far & other);
    // Contact times of the kept lanes, as flight::pair_time computes them: 0 for an overlap
    // (gap <= 0), else gap / (sqrt(disc) - b), then now + that.
    const __mmask8 apart = static_cast<__mmask8>(keep & _mm512_cmp_pd_mask(gap, zero, _CMP_GT_OQ));
    const __m512d root = _mm512_maskz_div_pd(apart, gap, _mm512_sub_pd(_mm512_maskz_sqrt_pd(apart, disc), b));
    const __m512d t = _mm512_add_pd(now, root);
    _mm512_storeu_pd(out.t + n_roots, _mm512_maskz_compress_pd(keep, t));
    _mm512_storeu_pd(out.gap + n_roots, _mm512_maskz_compress_pd(keep, gap));
    _mm512_storeu_pd(out.b + n_roots, _mm512_maskz_compress_pd(keep, b));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.j + n_roots), _mm256_maskz_compress_epi32(keep, id));
    n_roots += __builtin_popcount(keep);
  }
  out.n_next = n_next;
  return n_roots;
}

}  // namespace

bool wide_scan_supported() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
}

int wide_scan_level(const WideScan& s, const std::uint32_t* ids, const std::uint32_t* cells, int n, WideLevel& out) {
  if (s.g != 0)
    return s.shift ? filter<true, true>(s, ids, cells, n, out) : filter<true, false>(s, ids, cells, n, out);
  return s.shift ? filter<false, true>(s, ids, cells, n, out) : filter<false, false>(s, ids, cells, n, out);
}

}  // namespace gw::particles::detail
