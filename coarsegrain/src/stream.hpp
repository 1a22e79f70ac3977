#pragma once
// Internal: one statistical stream of samples (all samples, or one drive-phase bin). Keeps
// per-sample primary values summed into micro-blocks (pairs are merged when the memory cap is
// reached, Flyvbjerg-Petersen style), plus the full per-sample series of a few global
// observables used to choose the block length from their integrated autocorrelation time.
#include <cstdint>
#include <vector>

#include "gw/analysis/statistics.hpp"
#include "gw/coarsegrain/coarse_grainer.hpp"

namespace gw::coarsegrain::detail {

struct Block {
  std::vector<double> kin;   // sum over samples of per-sample values (cells x kinetic quantities)
  std::vector<double> col;   // sum of collisional contributions (cells x collisional quantities)
  std::vector<double> wall;  // global sums (wall impulse, wall energy, pair virial)
  std::int64_t samples = 0;
  double duration = 0.0;     // summed length of the sampling intervals closed by these samples
  double t_first = 0.0, t_last = 0.0;

  void resize(std::size_t nk, std::size_t nc, std::size_t nw);
  void add(const Block& o);
  void subtract(const Block& o);  // this - o (leave-one-out)
};

class Stream {
 public:
  Stream(std::size_t nkin, std::size_t ncol, std::size_t nwall, std::size_t nglobal);

  void add_sample(double time, const double* kin, const double* col, const double* wall,
                  double duration, const double* globals);
  /// Appends `other` (an independent run, or a set of merged runs) as runs.
  void merge_runs(const Stream& other);

  std::int64_t samples() const;
  Block total() const;
  /// Blocks for error estimation: the merged runs (each run one block), or contiguous blocks
  /// of the chosen length (left-over samples join the last block).
  std::vector<Block> blocks(const Options& opt, analysis::BlockInfo& info) const;

 private:
  friend struct StreamIO;  // state save/load (state.cpp)
  Block empty_block() const;
  std::size_t nk_, nc_, nw_;
  std::size_t cap_;                 // maximum number of stored micro-blocks (even)
  std::int64_t micro_len_ = 1;      // samples per micro-block
  std::vector<Block> micro_;        // complete micro-blocks
  Block current_;                   // the micro-block being filled
  std::vector<std::vector<double>> series_;  // [observable][sample]
  std::vector<Block> runs_;         // totals of merged independent runs
};

}  // namespace gw::coarsegrain::detail
