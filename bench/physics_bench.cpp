// Cost of the physics loop: one full closed-loop step against a bare Bullet step of the same
// body, and a whole 220 s flight at 1 kHz (target: well under 1 s of wall time).

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "skyrelay/physics/bldc.hpp"
#include "skyrelay/physics/motor.hpp"
#include "skyrelay/physics/rigid_body.hpp"
#include "skyrelay/physics/rotor.hpp"
#include "skyrelay/physics/simulator.hpp"
#include "skyrelay/physics/vehicle_file.hpp"

namespace sp = skyrelay::physics;
using Eigen::Vector3d;

namespace {

sp::VehicleModel fdr_vehicle() {
  sp::VehicleModel m;
  m.payload_mass_kg = 12 * 8e-3;
  m.motor = sp::load_motor_curve_by_name("AT4130_KV230");
  m.payload_power_w = 18.0;
  return m;
}

// A closed circle of `slots` one-second slots at ~10 m/s.
sp::Reference circle_reference(int slots) {
  const double radius = 10.0 * slots / (2.0 * 3.141592653589793);
  std::vector<Vector3d> q;
  for (int n = 0; n < slots; ++n) {
    const double th = 2.0 * 3.141592653589793 * n / slots;
    q.emplace_back(radius * std::cos(th), radius * std::sin(th), 100.0);
  }
  return sp::Reference(q, 1.0, 5.0);
}

sp::WindModel wind(bool turbulence) {
  sp::WindModel w;
  w.mean_speed_mps = 2.5;
  w.turbulence = turbulence;
  return w;
}

void BM_FullLoopStep(benchmark::State& state) {
  auto model = fdr_vehicle();
  model.inflow_model = state.range(1) != 0;
  model.battery_energy_j = 1e15;  // millions of steps: a depleted battery would make step() free
  sp::Simulator sim(model, {}, wind(state.range(0) != 0), circle_reference(220), 1);
  for (auto _ : state) {
    sim.step();
    benchmark::DoNotOptimize(sim.state().p_world_m.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FullLoopStep)
    ->ArgNames({"turbulence", "inflow"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({1, 1});

// The first-principles power source: four BEMT rotors (tabulated), brushless motors with the
// rotor speed as state, the battery circuit and the ground plane, on the paper's FDR airframe.
void BM_BemtLoopStep(benchmark::State& state) {
  auto model = fdr_vehicle();
  const sp::VehicleFile f = sp::load_vehicle_by_name("at4130");
  model.power = sp::PowerSource::bemt;
  model.rotorcraft = f.rotorcraft;
  model.rotorcraft.battery.capacity_ah = 1e6;  // millions of steps: never at cut-off
  const sp::ControllerGains g = sp::derive_gains(sp::hover_rotor_time_constant_s(model));
  sp::Simulator sim(model, g, wind(state.range(0) != 0), circle_reference(220), 1);
  for (auto _ : state) {
    sim.step();
    benchmark::DoNotOptimize(sim.state().p_world_m.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BemtLoopStep)->ArgNames({"turbulence"})->Arg(0)->Arg(1);

sp::VehicleModel bemt_vehicle() {
  auto model = fdr_vehicle();
  const sp::VehicleFile f = sp::load_vehicle_by_name("at4130");
  model.power = sp::PowerSource::bemt;
  model.rotorcraft = f.rotorcraft;
  return model;
}

// The parts of a bemt step, one rotor each: the table lookup and the motor's exact step, over
// 64 inputs spread around hover (speed +-5 %, axial +-2 m/s, edgewise 0-12 m/s) so that the
// cell search and the branches see varied data, as in flight.
void BM_RotorTableLookup(benchmark::State& state) {
  const auto model = bemt_vehicle();
  const auto table = sp::flight_rotor_table(model);
  const sp::RotorLoads hover = table->loads(400.0, 0.0, 0.0);
  std::vector<Eigen::Vector3d> inputs;
  for (int n = 0; n < 64; ++n) {
    inputs.emplace_back(400.0 * (0.95 + 0.1 * ((n * 37) % 64) / 64.0),
                        -2.0 + 4.0 * ((n * 11) % 64) / 64.0, 12.0 * ((n * 23) % 64) / 64.0);
  }
  std::size_t n = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& x = inputs[n++ & 63];
    const sp::RotorLoads l = table->loads(x.x(), x.y(), x.z());
    benchmark::DoNotOptimize(l.thrust_n);
  }
  state.counters["hover_thrust_n"] = hover.thrust_n;
}
BENCHMARK(BM_RotorTableLookup);

void BM_BldcMotorStep(benchmark::State& state) {
  const auto model = bemt_vehicle();
  const sp::BldcConstants m(model.rotorcraft.motor);  // computed once, as the simulator does
  const auto table = sp::flight_rotor_table(model);
  sp::BldcState s;
  s.omega_radps = 400.0;
  const double q = table->loads(400.0, 0.0, 0.0).torque_nm;
  std::size_t n = 0;
  for (auto _ : state) {
    const double cmd = 400.0 * (0.97 + 0.06 * ((n++ * 37) % 64) / 64.0);
    sp::BldcLoad load{q * (cmd / 400.0) * (cmd / 400.0), q, 2.0 * q / 400.0};
    sp::bldc_step_with_load(m, s, cmd, load, 22.2, 1e-3);
    benchmark::DoNotOptimize(s.mean_electrical_power_w);
  }
}
BENCHMARK(BM_BldcMotorStep);

void BM_BareBulletStep(benchmark::State& state) {
  const auto model = fdr_vehicle();
  sp::RigidBody body(model.mass_kg(), model.inertia_kgm2(), Vector3d(0.25, 0.25, 0.075),
                     model.gravity_mps2, Vector3d(0, 0, 100));
  const Vector3d hover(0.0, 0.0, model.mass_kg() * model.gravity_mps2);
  for (auto _ : state) {
    body.step(1e-3, hover, Vector3d::Zero());
    benchmark::DoNotOptimize(body.p_world_m());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BareBulletStep);

// 220 s circle at 1 kHz (220 000 steps), light air with Dryden turbulence.
void BM_Flight220s(benchmark::State& state) {
  const auto model = fdr_vehicle();
  for (auto _ : state) {
    sp::Simulator sim(model, {}, wind(true), circle_reference(220), 1);
    sim.run_until(220.0);
    benchmark::DoNotOptimize(sim.state().energy_j);
  }
  state.SetItemsProcessed(state.iterations() * 220000);
}
BENCHMARK(BM_Flight220s)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
