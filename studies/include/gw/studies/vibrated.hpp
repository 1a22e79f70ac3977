#pragma once
// Vibrated scaling studies (thesis sec. 5.4, Figs. 5.4-5.5; docs/scaling.md "Vibrated
// studies"): the member run of a vibrated S_d (engine with z_cm every 0.05 T, coarse-grained z
// profiles or x-z maps, checkpoints). The estimators of the reports are in analysis/: a0 and w0
// with block errors (gw/analysis/lfo.hpp), the power-law fit (gw/analysis/fit.hpp), the
// convection intensity C and the critical shaking strength S* (gw/analysis/convection.hpp).
#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>

#include "gw/config/case.hpp"

namespace gw::studies {

// ---- Member runs ------------------------------------------------------------------------------

/// What a vibrated member coarse-grains: z profiles (column) or x-z maps averaged over y (wide box).
enum class MemberFields { z, xz };
std::string to_string(MemberFields f);
/// Parses "z" | "xz"; throws gw::InputError naming `what` otherwise.
MemberFields member_fields_from_string(const std::string& s, const std::string& what);

struct VibratedRunOptions {
  MemberFields fields = MemberFields::z;
  std::size_t lfo_blocks = 8;  // blocks of the analysed z_cm series for the errors of a0 and w0
  /// For tests: at this simulated time (case units) save a checkpoint and stop as for Ctrl-C.
  double stop_at = std::numeric_limits<double>::quiet_NaN();
};

/// Runs one vibrated member case into `output_dir`, resuming from <output_dir>/checkpoint if it
/// holds a state of the same resolved case: the engine samples every run.sample_interval at drive
/// phase 0 (the study sets 0.05 T), the coarse-grainer runs after run.equilibration. Writes
/// fields.h5 (+ .xmf; case units), lfo.h5 (spectrum and analysed z_cm, particle units) and
/// member.json (a0, w0 with errors in case units, events, CPU seconds; with check.convection_window
/// also <C> over the windows, and every window's C in convection_windows.json), then removes the
/// checkpoint. Ctrl-C / stop_at: checkpoint saved, gw::Error thrown. Every file is atomic.
void run_vibrated_member(const config::Case& c, const std::filesystem::path& output_dir,
                         const VibratedRunOptions& options);

}  // namespace gw::studies
