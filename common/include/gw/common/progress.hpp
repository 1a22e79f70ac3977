#pragma once
// Progress of long runs on a terminal: simulated time, events per second, time left.
// Silent when stderr is not a terminal or when CI is set, so logs and CI stay clean.
#include <chrono>
#include <string>

namespace gw {

class Progress {
 public:
  /// `label` prefixes the line; `total` is the simulated time (or any unit) to reach.
  Progress(std::string label, double total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Report that `done` (same unit as total) is reached after `events` events in total.
  /// Cheap to call often: redraws at most a few times per second.
  void update(double done, std::uint64_t events);
  /// Final line (newline), once.
  void finish();
  bool enabled() const { return enabled_; }

  /// Whether progress output is shown at all in this process (tty and not CI).
  static bool terminal_wanted();

 private:
  std::string label_;
  double total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
  double last_done_ = 0;
  std::uint64_t last_events_ = 0;
  void draw(double done, std::uint64_t events, bool final);
};

/// Installs a SIGINT/SIGTERM/SIGHUP handler that sets a flag instead of killing the process, so
/// long runs can stop cleanly (checkpoint, no half-written output). SIGHUP stays ignored if it was
/// (nohup). Idempotent.
void install_interrupt_handler();
/// True once SIGINT, SIGTERM or SIGHUP has been received.
bool interrupted();

}  // namespace gw
