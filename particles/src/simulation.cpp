// The public face of the engine: every call forwards to Engine<D> (engine.hpp).
#include "gw/particles/simulation.hpp"

#include "engine.hpp"

namespace gw::particles {

template <int D>
Simulation<D>::Simulation(const SystemParams<D>& params, const InitialState<D>& initial)
    : engine_(std::make_unique<Engine<D>>(params, initial)) {}

template <int D>
Simulation<D>::Simulation(const std::filesystem::path& checkpoint)
    : engine_(std::make_unique<Engine<D>>(checkpoint)) {}

template <int D>
Simulation<D>::~Simulation() = default;

template <int D>
void Simulation<D>::add_observer(Observer<D>* observer) { engine_->add_observer(observer); }
template <int D>
void Simulation<D>::set_progress(gw::Progress* progress) { engine_->set_progress(progress); }
template <int D>
void Simulation<D>::set_pair_law(std::unique_ptr<PairLaw<D>> law) { engine_->set_pair_law(std::move(law)); }
template <int D>
void Simulation<D>::run_until(double t) { engine_->run_until(t); }
template <int D>
void Simulation<D>::run_for_events(std::uint64_t n) { engine_->run_for_events(n); }
template <int D>
bool Simulation<D>::interrupted() const { return engine_->interrupted(); }
template <int D>
double Simulation<D>::time() const { return engine_->time(); }
template <int D>
std::size_t Simulation<D>::size() const { return engine_->size(); }
template <int D>
const SystemParams<D>& Simulation<D>::params() const { return engine_->params(); }
template <int D>
const Statistics& Simulation<D>::stats() const { return engine_->stats(); }
template <int D>
BoxView<D> Simulation<D>::box() const { return engine_->box(); }
template <int D>
const vibration::FloorMotion& Simulation<D>::floor_motion() const { return engine_->floor_motion(); }
template <int D>
double Simulation<D>::floor_height() const { return engine_->floor_height(); }
template <int D>
std::int64_t Simulation<D>::origin_quanta() const { return engine_->origin_quanta(); }
template <int D>
double Simulation<D>::time_quantum() const { return engine_->time_quantum(); }
template <int D>
bool Simulation<D>::moving_lid() const { return engine_->moving_lid(); }
template <int D>
double Simulation<D>::lid_height() const { return engine_->lid_height(); }
template <int D>
const vibration::RootStats& Simulation<D>::floor_root_stats() const { return engine_->floor_root_stats(); }
template <int D>
Snapshot<D> Simulation<D>::snapshot() { return engine_->snapshot(); }
template <int D>
PressureTensor<D> Simulation<D>::pressure() const { return engine_->pressure(); }
template <int D>
void Simulation<D>::reset_pressure() { engine_->reset_pressure(); }
template <int D>
const std::vector<TimeSeriesRow<D>>& Simulation<D>::time_series() const { return engine_->time_series(); }
template <int D>
TimeSeriesRow<D> Simulation<D>::measure() { return engine_->measure(); }
template <int D>
void Simulation<D>::check_state(double tolerance) const { engine_->check_state(tolerance); }
template <int D>
void Simulation<D>::save_checkpoint(const std::filesystem::path& path) const { engine_->save_checkpoint(path); }
template <int D>
double Simulation<D>::bytes_per_particle() const { return engine_->bytes_per_particle(); }
template <int D>
bool Simulation<D>::wide_scan() const { return engine_->wide_scan(); }

template class Simulation<2>;
template class Simulation<3>;

}  // namespace gw::particles
