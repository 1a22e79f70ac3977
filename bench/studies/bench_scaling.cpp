// Cost of the members of a vibrated scaling family: for every d, the member
// S_d of the study generator (gw/studies/plan.hpp) is set up exactly as `scaling` runs it (engine
// parameters in particle units, perturbed lattice start, z_cm sampled every 0.05 T at phase 0) and
// run for a number of drive periods, without coarse-graining. Prints one JSON line per member:
// N, events, CPU seconds (this process; the machine is shared), events per CPU second, drive
// periods per CPU second, setup CPU seconds.
//
//   bench_scaling [case=wide-box] [container=wide|column] [d list=1,1/2,1/4,1/8,1/16] [periods=10]
//                 [S list=case value]
//
// The d = 1/16 member of wide-box is the thesis' largest system, N = 768 000 (sec. 5.4: ~8e5).
#include <time.h>

#include <cstdio>
#include <stdexcept>
#include <numbers>
#include <string>

#include <fmt/format.h>

#include "gw/compare/setup.hpp"
#include "gw/config/case.hpp"
#include "gw/particles/simulation.hpp"
#include "gw/studies/plan.hpp"
#include "gw/studies/scaling.hpp"

namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <int D>
void bench_member(const gw::studies::Member& m, double periods) {
  const double c0 = cpu_seconds();
  auto p = gw::compare::particle_params<D>(m.resolved);
  p.sample_phase = m.resolved.run.sample_phase >= 0 ? p.sample_phase : 0.0;  // as the member runner
  p.first_sample = 0.0;
  gw::particles::Simulation<D> sim(p, gw::compare::initial_state<D>(m.resolved, p));
  const double c1 = cpu_seconds();
  const double T = 2 * std::numbers::pi / p.drive.frequency;  // particle units
  sim.run_until(periods * T);
  const double cpu = cpu_seconds() - c1;
  const auto& s = sim.stats();
  std::printf("%s\n",
              fmt::format("{{\"bench\":\"scaling_member\",\"case\":\"{}\",\"member\":\"{}\",\"d\":{:.6g},\"S\":{:.6g},"
                          "\"N\":{},\"periods\":{:.6g},\"events\":{},\"pair_collisions\":{},\"cpu_seconds\":{:.4g},"
                          "\"setup_cpu_seconds\":{:.4g},\"events_per_cpu_second\":{:.4g},"
                          "\"periods_per_cpu_second\":{:.4g},\"bytes_per_particle\":{:.4g}}}",
                          m.resolved.info.name, m.label, m.system.d, m.strength, m.system.N, periods, s.events,
                          s.pair_collisions, cpu, c1 - c0, static_cast<double>(s.events) / cpu, periods / cpu,
                          sim.bytes_per_particle())
                  .c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string name = argc > 1 ? argv[1] : "wide-box";
    const std::string container = argc > 2 ? argv[2] : "wide";
    const std::string ds = argc > 3 ? argv[3] : "1,1/2,1/4,1/8,1/16";
    const double periods = argc > 4 ? std::stod(argv[4]) : 10.0;
    const auto ref = gw::config::load_case(name);
    gw::studies::PlanOptions po;
    if (container != "wide" && container != "column") throw std::runtime_error("container: wide or column");
    po.container = container == "wide" ? gw::studies::scaling::Container::wide : gw::studies::scaling::Container::column;
    if (argc > 5) po.strengths = gw::studies::parse_strength_list(argv[5]);
    const auto plan = gw::studies::make_plan(ref, gw::studies::scaling::parse_d_list(ds), "/tmp", "bench", po);
    for (const auto& m : plan.members) {
      if (m.resolved.system.dimension == 2) {
        bench_member<2>(m, periods);
      } else {
        bench_member<3>(m, periods);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_scaling: %s\n", e.what());
    return 1;
  }
  return 0;
}
