#include "gw/common/progress.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace gw {

namespace {
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_signal(int) { g_interrupted = 1; }
}  // namespace

void install_interrupt_handler() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // A closed terminal or ssh session (SIGHUP) would otherwise kill the run without a checkpoint.
  // A run started with SIGHUP ignored (nohup) asked to outlive its terminal: leave it ignored.
  struct sigaction old {};
  if (sigaction(SIGHUP, nullptr, &old) == 0 && old.sa_handler != SIG_IGN) sigaction(SIGHUP, &sa, nullptr);
}

bool interrupted() { return g_interrupted != 0; }

bool Progress::terminal_wanted() {
  const char* ci = std::getenv("CI");
  if (ci && *ci && std::strcmp(ci, "0") != 0 && std::strcmp(ci, "false") != 0) return false;
  return ::isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, double total)
    : label_(std::move(label)), total_(total), enabled_(terminal_wanted()),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(double done, std::uint64_t events) {
  if (!enabled_ || finished_) return;
  last_done_ = done;  // the final line reports the latest state, not the last drawn one
  last_events_ = events;
  auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(250)) return;
  draw(done, events, false);
  last_draw_ = now;
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  draw(last_done_, last_events_, true);
}

void Progress::draw(double done, std::uint64_t events, bool final) {
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double rate = elapsed > 0 ? static_cast<double>(events) / elapsed : 0.0;
  double frac = total_ > 0 ? done / total_ : 0.0;
  double left = frac > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
  std::fprintf(stderr, "\r%s: t = %.6g / %.6g (%5.1f%%), %.3g events/s, %s %.0f s   ", label_.c_str(),
               done, total_, 100.0 * frac, rate, final ? "elapsed" : "left", final ? elapsed : left);
  if (final) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace gw
