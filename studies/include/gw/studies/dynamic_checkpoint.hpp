#pragma once
// The checkpoint of a fixed-duration dynamic continuum run (continuum/dynamic_run.hpp), shared by
// `solve --dynamic` and `lfo --continuum`: a directory holding dynamic-<g>.h5 (the CVODE unknowns,
// t, steps and the history so far, continuum/history.hpp) and runs::Manifest (format, version,
// key, generation), with the particle runs' resume policy (runs/run.hpp).
#include <filesystem>
#include <string>

#include "gw/continuum/dynamic_run.hpp"
#include "gw/continuum/history.hpp"
#include "gw/runs/run.hpp"

namespace gw::studies {

class DynamicCheckpoint {
 public:
  /// `label` names the run in messages; `key` is everything that decides its result (a resumed
  /// run must have the same).
  DynamicCheckpoint(std::filesystem::path dir, std::string label, std::string key);

  /// The saved state and history if `requested` and a checkpoint of this run is there; refuses
  /// another run's (gw::InputError, nothing deleted); without `requested` replaces any checkpoint.
  bool resume(bool requested, continuum::DynamicState& state, continuum::DynamicHistory& history);

  /// A value the last save (or the resumed checkpoint) recorded, 0 if none.
  double value(const std::string& name) const;

  /// Generation g+1: the state file, then the manifest (the commit point), then g's file goes.
  void save(const continuum::DynamicState& state, const continuum::DynamicHistory& history, double restarts,
            double wall_seconds);

  void remove() const;
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::string label_, key_;
  runs::Manifest last_;
};

}  // namespace gw::studies
