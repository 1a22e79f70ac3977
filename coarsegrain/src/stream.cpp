#include "stream.hpp"

#include <algorithm>
#include <cmath>

#include "gw/common/error.hpp"
#include "gw/common/log.hpp"

namespace gw::coarsegrain::detail {

void Block::resize(std::size_t nk, std::size_t nc, std::size_t nw) {
  kin.assign(nk, 0.0);
  col.assign(nc, 0.0);
  wall.assign(nw, 0.0);
}

void Block::add(const Block& o) {
  for (std::size_t i = 0; i < kin.size(); ++i) kin[i] += o.kin[i];
  for (std::size_t i = 0; i < col.size(); ++i) col[i] += o.col[i];
  for (std::size_t i = 0; i < wall.size(); ++i) wall[i] += o.wall[i];
  if (o.samples > 0) {
    t_first = samples > 0 ? std::min(t_first, o.t_first) : o.t_first;
    t_last = samples > 0 ? std::max(t_last, o.t_last) : o.t_last;
  }
  samples += o.samples;
  duration += o.duration;
}

void Block::subtract(const Block& o) {
  for (std::size_t i = 0; i < kin.size(); ++i) kin[i] -= o.kin[i];
  for (std::size_t i = 0; i < col.size(); ++i) col[i] -= o.col[i];
  for (std::size_t i = 0; i < wall.size(); ++i) wall[i] -= o.wall[i];
  samples -= o.samples;
  duration -= o.duration;
}

Stream::Stream(std::size_t nkin, std::size_t ncol, std::size_t nwall, std::size_t nglobal)
    : nk_(nkin), nc_(ncol), nw_(nwall), series_(nglobal) {
  // Memory budget ~32 MB of micro-blocks per stream, between 32 and 4096 of them.
  const std::size_t per = std::max<std::size_t>(1, nk_ + nc_ + nw_);
  cap_ = std::clamp<std::size_t>((std::size_t{1} << 22) / per, 32, 4096) & ~std::size_t{1};
  current_ = empty_block();
}

Block Stream::empty_block() const {
  Block b;
  b.resize(nk_, nc_, nw_);
  return b;
}

void Stream::add_sample(double time, const double* kin, const double* col, const double* wall,
                        double duration, const double* globals) {
  for (std::size_t i = 0; i < nk_; ++i) current_.kin[i] += kin[i];
  for (std::size_t i = 0; i < nc_; ++i) current_.col[i] += col[i];
  for (std::size_t i = 0; i < nw_; ++i) current_.wall[i] += wall[i];
  if (current_.samples == 0) current_.t_first = time;
  current_.t_last = time;
  current_.samples += 1;
  current_.duration += duration;
  for (std::size_t g = 0; g < series_.size(); ++g) series_[g].push_back(globals[g]);
  if (current_.samples == micro_len_) {
    micro_.push_back(std::move(current_));
    current_ = empty_block();
    if (micro_.size() == cap_) {
      for (std::size_t i = 0; i < cap_ / 2; ++i) {
        Block b = std::move(micro_[2 * i]);
        b.add(micro_[2 * i + 1]);
        micro_[i] = std::move(b);
      }
      micro_.resize(cap_ / 2);
      micro_len_ *= 2;
    }
  }
}

std::int64_t Stream::samples() const {
  std::int64_t n = current_.samples;
  for (const auto& b : micro_) n += b.samples;
  return n;
}

Block Stream::total() const {
  Block t = empty_block();
  for (const auto& b : micro_) t.add(b);
  t.add(current_);
  return t;
}

void Stream::merge_runs(const Stream& other) {
  if (other.nk_ != nk_ || other.nc_ != nc_ || other.nw_ != nw_)
    throw Error("coarsegrain merge: accumulators have different grids or dimensions");
  for (const auto& r : other.runs_) runs_.push_back(r);
  Block t = other.total();
  if (t.samples > 0) runs_.push_back(std::move(t));
}

std::vector<Block> Stream::blocks(const Options& opt, analysis::BlockInfo& info) const {
  std::vector<Block> out;
  info = analysis::BlockInfo{};
  if (!runs_.empty()) {
    out = runs_;
    Block own = total();
    if (own.samples > 0) out.push_back(std::move(own));
    info.independent_runs = true;
    info.blocks = static_cast<std::int64_t>(out.size());
    for (const auto& b : out) info.samples += b.samples;
    return out;
  }
  const std::int64_t N = samples();
  info.samples = N;
  if (N == 0) return out;
  double tau = 0.0;
  for (const auto& s : series_) tau = std::max(tau, analysis::integrated_autocorrelation_time(s));
  info.tau_int = tau;
  const analysis::BlockLength B =
      analysis::choose_block_length(N, micro_len_, tau, {opt.block_length, opt.block_factor, opt.min_blocks});
  info.adequate = B.adequate;
  info.block_length = B.samples;
  const auto per_block = static_cast<std::size_t>(B.samples / micro_len_);
  Block acc = empty_block();
  std::size_t in_acc = 0;
  for (const auto& m : micro_) {
    acc.add(m);
    if (++in_acc == per_block) {
      out.push_back(std::move(acc));
      acc = empty_block();
      in_acc = 0;
    }
  }
  acc.add(current_);
  if (acc.samples > 0) {
    if (out.empty()) out.push_back(std::move(acc));
    else out.back().add(acc);  // left-over samples join the last block
  }
  info.blocks = static_cast<std::int64_t>(out.size());
  // Short runs (tests, quick looks) are obviously not for error bars: only warn for real runs.
  if (!B.adequate && N >= 4 * opt.min_blocks)
    log::warn("coarsegrain: {} samples, tau_int = {:.3g}: fewer than {} blocks of {} x 2 tau_int; "
              "error bars may be too small", N, tau, opt.min_blocks, opt.block_factor);
  return out;
}

}  // namespace gw::coarsegrain::detail
