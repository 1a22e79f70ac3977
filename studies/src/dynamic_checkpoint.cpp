#include "gw/studies/dynamic_checkpoint.hpp"

#include <utility>

#include <fmt/format.h>

#include "gw/common/log.hpp"
#include "gw/common/version.hpp"

namespace gw::studies {

namespace fs = std::filesystem;

DynamicCheckpoint::DynamicCheckpoint(fs::path dir, std::string label, std::string key)
    : dir_(std::move(dir)), label_(std::move(label)), key_(std::move(key)) {}

bool DynamicCheckpoint::resume(bool requested, continuum::DynamicState& state, continuum::DynamicHistory& history) {
  const bool present = fs::exists(dir_ / "manifest.json");
  if (requested && present) {
    runs::Manifest m = runs::read_resumable_manifest(dir_, key_, label_);
    if (m.git_commit != git_commit())
      log::warn("{}: the checkpoint was written by commit {}, this is {}", label_, m.git_commit, git_commit());
    continuum::load_dynamic_checkpoint(dir_ / m.engine, state, history);
    last_ = std::move(m);
    log::info("{}: resuming at t = {:.6g} from {} (CVODE restarted from the saved state)", label_, state.t,
              dir_.string());
    return true;
  }
  if (requested) log::info("{}: no checkpoint in {}; starting from the beginning", label_, dir_.string());
  if (!requested && present)
    log::warn("{}: replacing the checkpoint in {} (use --resume to continue it instead)", label_, dir_.string());
  if (fs::exists(dir_)) runs::remove_checkpoint(dir_);
  return false;
}

double DynamicCheckpoint::value(const std::string& name) const {
  const auto it = last_.values.find(name);
  return it == last_.values.end() ? 0.0 : it->second;
}

void DynamicCheckpoint::save(const continuum::DynamicState& state, const continuum::DynamicHistory& history,
                             double restarts, double wall_seconds) {
  fs::create_directories(dir_);
  runs::Manifest m;
  m.version = version();
  m.git_commit = git_commit();
  m.key = key_;
  m.generation = last_.generation + 1;
  m.stage = "dynamic";
  m.engine = fmt::format("dynamic-{}.h5", m.generation);
  m.values["steps"] = static_cast<double>(state.steps);
  m.values["frames"] = static_cast<double>(history.frames());
  m.values["restarts"] = restarts;
  m.time = state.t;
  m.wall_seconds = last_.wall_seconds + wall_seconds;
  continuum::save_dynamic_checkpoint(dir_ / m.engine, state, history);
  runs::write_manifest(dir_, m);
  if (last_.generation > 0 && last_.engine != m.engine) fs::remove(dir_ / last_.engine);
  last_ = std::move(m);
}

void DynamicCheckpoint::remove() const { runs::remove_checkpoint(dir_); }

}  // namespace gw::studies
