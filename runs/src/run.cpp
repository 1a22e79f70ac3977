#include "gw/runs/run.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/common/log.hpp"
#include "gw/common/progress.hpp"
#include "gw/common/version.hpp"
#include "gw/runs/members.hpp"

namespace gw::runs {
namespace fs = std::filesystem;

// ---------------------------------------------------------------- manifest

Manifest read_manifest(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  std::ifstream in(file);
  if (!in) throw InputError("checkpoint " + file.string() + " cannot be read");
  try {
    nlohmann::json j;
    in >> j;
    Manifest m;
    m.format = j.at("format").get<int>();
    if (m.format != kManifestFormat) return m;  // the caller refuses it, naming both formats
    m.version = j.at("version").get<std::string>();
    m.git_commit = j.at("git_commit").get<std::string>();
    m.key = j.at("key").get<std::string>();
    m.generation = j.at("generation").get<int>();
    m.stage = j.at("stage").get<std::string>();
    m.engine = j.at("engine").get<std::string>();
    m.parts = j.at("parts").get<std::map<std::string, std::string>>();
    m.values = j.at("values").get<std::map<std::string, double>>();
    m.wall_seconds = j.at("wall_seconds").get<double>();
    m.cpu_seconds = j.at("cpu_seconds").get<double>();
    m.time = j.at("time").get<double>();
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("checkpoint " + file.string() + " is malformed (" + e.what() + "); remove " + dir.string() +
                     " to start afresh");
  }
}

void write_manifest(const fs::path& dir, const Manifest& m) {
  nlohmann::json j;
  j["format"] = m.format;
  j["version"] = m.version;
  j["git_commit"] = m.git_commit;
  j["key"] = m.key;
  j["generation"] = m.generation;
  j["stage"] = m.stage;
  j["engine"] = m.engine;
  j["parts"] = m.parts;
  j["values"] = m.values;
  j["wall_seconds"] = m.wall_seconds;
  j["cpu_seconds"] = m.cpu_seconds;
  j["time"] = m.time;
  write_text_atomically(dir / "manifest.json", j.dump(2) + "\n");
}

void remove_checkpoint(const fs::path& dir) {
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (ec) log::warn("could not remove the checkpoint {}: {}", dir.string(), ec.message());
}

std::string first_difference(const std::string& checkpoint, const std::string& now) {
  std::istringstream sa(checkpoint), sb(now);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return "no difference";
    if (!ga || !gb || la != lb)
      return "checkpoint: '" + (ga ? la : std::string("<end>")) + "', now: '" + (gb ? lb : std::string("<end>")) + "'";
  }
}

Manifest read_resumable_manifest(const fs::path& dir, const std::string& key, const std::string& label) {
  Manifest m = read_manifest(dir);
  if (m.format != kManifestFormat)
    throw InputError(fmt::format("checkpoint {} has manifest format {}, this program reads format {}; remove it "
                                 "or run without --resume to start afresh",
                                 (dir / "manifest.json").string(), m.format, kManifestFormat));
  if (m.version != version())
    throw InputError(fmt::format("checkpoint {} was written by version {}, this is version {}; finish it with "
                                 "that version, or run without --resume to start afresh",
                                 dir.string(), m.version, version()));
  if (m.key != key)
    throw InputError("checkpoint " + dir.string() + " belongs to a different case than '" + label +
                     "' as resolved now (" + first_difference(m.key, key) +
                     "); use the same case and settings, or run without --resume to start afresh");
  return m;
}

// ---------------------------------------------------------------- run

namespace {

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

template <int D>
Run<D>::Run(Options options, const std::function<std::unique_ptr<Engine>()>& make)
    : opt_(std::move(options)), wall0_(wall_now()), cpu0_(cpu_now()) {
  install_interrupt_handler();
  stop_with_parent();  // a member process: its SIGTERM comes when its parent dies
  const bool present = fs::exists(opt_.checkpoint_dir / "manifest.json");
  if (!(opt_.resume && present && try_resume())) {
    if (opt_.resume && !present)
      log::info("{}: no checkpoint in {}; starting from the beginning", opt_.label, opt_.checkpoint_dir.string());
    if (!opt_.resume && present)
      log::warn("{}: replacing the checkpoint in {} (use --resume to continue it instead)", opt_.label,
                opt_.checkpoint_dir.string());
    // Without a manifest the directory holds at most an uncommitted generation: nothing to keep.
    if (fs::exists(opt_.checkpoint_dir)) remove_checkpoint(opt_.checkpoint_dir);
    engine_ = make();
  }
  events_start_ = engine_->stats().events;
}

template <int D>
bool Run<D>::try_resume() {
  const fs::path& dir = opt_.checkpoint_dir;
  Manifest m = read_resumable_manifest(dir, opt_.key, opt_.label);
  if (m.git_commit != git_commit())
    log::warn("{}: the checkpoint was written by commit {}, this is {}; it continues bit for bit only if the "
              "engine is unchanged",
              opt_.label, m.git_commit, git_commit());
  engine_ = std::make_unique<Engine>(dir / m.engine);
  stage_ = m.stage;
  values_ = m.values;
  earlier_wall_ = m.wall_seconds;
  earlier_cpu_ = m.cpu_seconds;
  last_ = std::move(m);
  resumed_ = true;
  log::info("{}: resuming {}at t = {:.6g} from {}", opt_.label, stage_.empty() ? "" : stage_ + " ",
            opt_.case_time(engine_->time()), dir.string());
  return true;
}

template <int D>
void Run<D>::replace_engine(std::unique_ptr<Engine> engine) {
  engine_ = std::move(engine);
  events_start_ = engine_->stats().events;
}

template <int D>
std::optional<fs::path> Run<D>::saved_part(const std::string& name) const {
  const auto it = last_.parts.find(name);
  if (!resumed_ || it == last_.parts.end()) return std::nullopt;
  return opt_.checkpoint_dir / it->second;
}

template <int D>
void Run<D>::add_part(Part part) {
  const auto same = [&](const Part& p) { return p.name == part.name; };
  parts_.erase(std::remove_if(parts_.begin(), parts_.end(), same), parts_.end());
  parts_.push_back(std::move(part));
}

template <int D>
double Run<D>::value(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() ? 0.0 : it->second;
}

template <int D>
double Run<D>::wall_seconds_this_process() const {
  return wall_now() - wall0_;
}

template <int D>
double Run<D>::wall_seconds() const {
  return earlier_wall_ + wall_seconds_this_process();
}

template <int D>
double Run<D>::cpu_seconds() const {
  return earlier_cpu_ + cpu_now() - cpu0_;
}

template <int D>
void Run<D>::save_checkpoint() {
  const fs::path& dir = opt_.checkpoint_dir;
  fs::create_directories(dir);
  Manifest m;
  m.version = std::string(version());
  m.git_commit = std::string(git_commit());
  m.key = opt_.key;
  m.generation = last_.generation + 1;
  m.stage = stage_;
  m.engine = fmt::format("engine-{}.h5", m.generation);
  engine_->save_checkpoint(dir / m.engine);
  for (const auto& p : parts_) {
    m.parts[p.name] = fmt::format("{}-{}.h5", p.name, m.generation);
    p.save(dir / m.parts[p.name]);
  }
  m.values = values_;
  m.wall_seconds = wall_seconds();
  m.cpu_seconds = cpu_seconds();
  m.time = engine_->time();
  write_manifest(dir, m);
  if (last_.generation > 0) {  // obsolete once the manifest names the new generation
    std::error_code ec;
    fs::remove(dir / last_.engine, ec);
    for (const auto& [name, file] : last_.parts) fs::remove(dir / file, ec);
  }
  last_ = std::move(m);
  log::debug("{}: checkpoint {} at t = {:.6g}", opt_.label, last_.generation, opt_.case_time(engine_->time()));
}

template <int D>
void Run<D>::stop(const std::string& why, const std::string& what) {
  engine_->set_progress(nullptr);
  save_checkpoint();
  throw Error(fmt::format("{}: {} at t = {:.6g} during {}; no output was written. The state is saved in {}: {}",
                          opt_.label, why, opt_.case_time(engine_->time()), what, opt_.checkpoint_dir.string(),
                          opt_.resume_hint));
}

template <int D>
void Run<D>::advance(double t_end, const std::string& what) {
  using clock = std::chrono::steady_clock;
  Engine& sim = *engine_;
  std::unique_ptr<Progress> progress;
  if (opt_.progress && Progress::terminal_wanted()) {
    progress = std::make_unique<Progress>(opt_.label + " " + what, t_end);
    sim.set_progress(progress.get());
  }
  auto last_save = clock::now();
  // The first chunk is one sample interval; later ones aim at 0.25 s of wall time, so Ctrl-C,
  // stop_at and the checkpoint clock are looked at a few times a second.
  double chunk = sim.params().sample_interval > 0 ? sim.params().sample_interval : 1.0;
  while (sim.time() < t_end) {
    double target = std::min(t_end, sim.time() + chunk);
    const bool stopping = sim.time() < opt_.stop_at && opt_.stop_at <= target;
    if (stopping) target = opt_.stop_at;
    const auto t0 = clock::now();
    const double sim0 = sim.time();
    sim.run_until(target);
    if (sim.interrupted()) stop("interrupted", what);
    if (stopping) stop("interrupted (stop_at reached)", what);
    const auto now = clock::now();
    if (opt_.checkpoint_interval > 0 &&
        std::chrono::duration<double>(now - last_save).count() >= opt_.checkpoint_interval) {
      save_checkpoint();
      last_save = clock::now();
    }
    const double spent = std::max(std::chrono::duration<double>(now - t0).count(), 1e-6);
    if (target > sim0) chunk = std::clamp(0.25 / spent * (target - sim0), 0.5 * chunk, 4.0 * chunk);
  }
  sim.set_progress(nullptr);
  if (progress) progress->finish();
}

template <int D>
void Run<D>::finish() {
  if (fs::exists(opt_.checkpoint_dir)) remove_checkpoint(opt_.checkpoint_dir);
}

template class Run<2>;
template class Run<3>;

}  // namespace gw::runs
