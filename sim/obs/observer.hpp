#pragma once
// The observation model. Two layers:
//  * GeometryModel::evaluate: deterministic, noise-free per satellite-signal values for one
//    receiver at one true reception time (transmit-time iteration with Sagnac, true satellite =
//    broadcast + error, ionosphere, troposphere, antenna PCV, line of sight by ray tests against
//    the city, knife-edge diffraction, foliage and gantry losses, specular reflections off the
//    nearest building faces: excess delay 2 d (u . n), reflection loss per face and satellite,
//    carrier phase shift of half a cycle plus 2 pi excess / lambda).
//  * Observer: one receiver over time: clock model, signal tracking state, and the receiver's
//    behaviour (sim/receiver_model/receiver_behaviour.hpp: calibrated from the IF receiver, or
//    ideal): after a signal's return the first output comes after a drawn re-acquisition delay,
//    with a new random integer ambiguity and LLI bit 0; a Costas-tracked signal may start with its
//    half cycle unresolved for a drawn time (LLI bit 1, and with probability 1/2 the carrier
//    half a cycle off until the resolution, as the IF receiver's telemetry adds it); unflagged
//    cycle slips at the calibrated rate (a whole cycle, or half a cycle); code and phase noise
//    sigma(C/N0) of the signal's family; then the RINEX observables:
//      P = rho + c (dt_r - dt_s + TGD) + I + T + pcv + mp_code + n_P
//      L = (rho + c (dt_r - dt_s + TGD) - I + T + pcv + mp_phase) / lambda + N + n_L
//      D = -(d rho/dt + c (ddt_r - ddt_s)) / lambda + n_D
//    with reflected-only signals carrying the reflected path's excess on P and L.
// Multipath on line-of-sight signals (strongest reflection, amplitude a, phase phi):
//   phase error = atan2(a sin phi, 1 + a cos phi) lambda / (2 pi)
//   code error  = a cos phi / (1 + a cos phi) * min(excess, D chip / 2), tapering to 0 at
//                 excess = chip (1 + D/2) (narrow early-late correlator of spacing D).
// Diffraction ([channel] diffraction_errors): the knife edge's complex field relative to free
// space (ITU-R P.526 section 4.1; the Fresnel integrals C, S by Simpson quadrature)
//   F(nu) = (1 + j)/2 * ((1/2 - C(nu)) - j (1/2 - S(nu))),  edge path excess Delta = nu^2 lambda / 4
// gives the carrier error -arg F / (2 pi) lambda (continuous in nu; lit side: the edge wave's
// ripple, shadow side: the path over the edge, lambda/8 more in deep shadow); the code error in
// the shadow (nu > 0) is Delta (the diffracted ray is all there is), on the lit side the
// multipath formula above with the edge wave D = F - 1 (amplitude |D|, phase arg D, excess Delta).
// The C/N0 loss stays J(nu) (city.hpp).
// Foliage ([channel] foliage_scatter_amplitude s): a canopy path of d metres removing L dB of
// the coherent wave adds a forward-scattered wave of relative amplitude
//   a = min(0.9, s sqrt(10^(L/10) - 1))  (s times the removed amplitude, relative to what is left)
// with excess delay d (a once-scattered path inside the canopy) and carrier phase 2 pi d / lambda
// (so it fades as the vehicle moves), applied with the multipath formula. A model, not a
// measurement: s = 0 turns it off.
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/antex/antex.hpp"
#include "common/gnss/frames.hpp"
#include "common/gnss/observation.hpp"
#include "sim/channel_state.hpp"
#include "sim/city/city.hpp"
#include "sim/obs/error_models.hpp"
#include "sim/receiver_model/receiver_behaviour.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/sky/sky.hpp"

namespace ldrn::sim {

struct ReceiverModel {
  std::string id;
  bool rover = false;              // rover: patch antenna, ray tests against the city
  gnss::Vec3 fixed_enu_m{0, 0, 0}; // stations: antenna (ARP) position, local ENU
  const antex::Antenna* antex = nullptr;  // stations: reference antenna pattern
  std::string antenna_model = "pco_pcv";
  const ReceiverBehaviour* behaviour = nullptr;  // nullptr: the ideal receiver of the scenario
};

struct ReflectionPath {
  double excess_m = 0;
  double amplitude = 0;     // relative to the direct path
  double phase_cyc = 0;     // carrier phase of the reflection relative to the direct path
  double excess_rate_mps = 0;
};

struct SignalGeom {
  gnss::SatId sat;
  gnss::Signal sig;
  double lambda_m = 0;
  PathState state = PathState::kBlocked;
  double cn0_dbhz = 0;      // nominal C/N0 of the tracked path (no fluctuation)
  double code_m = 0;        // noise-free pseudorange of the tracked path (incl. multipath), m
  double phase_m = 0;       // noise-free carrier range of the tracked path (incl. multipath), m
  double rate_mps = 0;      // d(code)/dt without the multipath terms (for Doppler)
  double direct_m = 0;      // pseudorange of the direct path without multipath
  double direct_phase_m = 0;  // carrier range of the direct path without multipath
  double el_rad = 0, az_rad = 0;
  gnss::GpsTime t_tx;
  std::vector<ReflectionPath> reflections;  // [0] = the strongest face reflection (if any)
};

class GeometryModel {
 public:
  GeometryModel(const Scenario& sc, const Sky& sky, const City& city, uint64_t seed);
  gnss::Vec3 ecef_from_enu(const gnss::Vec3& enu) const;
  gnss::Vec3 ecef_vel_from_enu(const gnss::Vec3& v_enu) const;
  gnss::Vec3 enu_from_ecef(const gnss::Vec3& ecef) const;
  const gnss::Geodetic& origin() const { return origin_; }
  // All signals of all satellites above the elevation mask, at true reception time t_true
  // (GPST), receiver ENU position/velocity, receiver clock bias/drift.
  std::vector<SignalGeom> evaluate(const ReceiverModel& rx, const gnss::GpsTime& t_true, const gnss::Vec3& p_enu_m,
                                   const gnss::Vec3& v_enu_mps, const ClockState& clk) const;
  const std::vector<gnss::Signal>& signals_of(const gnss::SatId& s) const;

 private:
  const Scenario& sc_;
  const Sky& sky_;
  const City& city_;
  uint64_t seed_;
  gnss::Geodetic origin_;
  gnss::Vec3 origin_ecef_;
  gnss::Mat3 R_enu_from_ecef_;
  WaveField iono_, tropo_;
  std::vector<gnss::Signal> gps_l1l2_, gps_l1_, gal_, sbas_, none_;
};

struct VisibilityRow {
  gnss::GpsTime t;
  gnss::SatId sat;
  gnss::Signal sig;
  PathState state;
  double cn0_dbhz, el_rad, az_rad;
  bool tracked;
};

// A new carrier lock, or a slip at a line-of-sight <-> reflected-only switch: from epoch t on,
// the signal's carrier phase carries the integer ambiguity_cyc (carrier_cyc = phase_m / lambda +
// ambiguity_cyc + noise) until the next event of the same receiver and signal. With mode
// reflected the carrier also holds the reflection's excess path and half cycle: no integer is
// true for it. The truth behind ldrn_eval's integer check (ambiguities.csv).
struct LockEvent {
  gnss::GpsTime t;
  gnss::SatId sat;
  gnss::Signal sig;
  double ambiguity_cyc = 0;
  PathState mode = PathState::kLineOfSight;
};

class Observer {
 public:
  Observer(const GeometryModel& geo, const Scenario& sc, ReceiverModel rx, uint64_t seed);
  // One epoch at receiver time tag t_tag, receiver true ENU state (stations: ignored, fixed).
  // Fills *vis (when non-null) with one row per signal above the mask.
  gnss::ObsEpoch step(const gnss::GpsTime& t_tag, const gnss::Vec3& p_enu_m, const gnss::Vec3& v_enu_mps,
                      std::vector<VisibilityRow>* vis);
  const ReceiverModel& receiver() const { return rx_; }
  const ClockState& clock() const { return clk_; }
  // The lock events of the epochs stepped since the last call, in order.
  std::vector<LockEvent> take_lock_events() { return std::exchange(lock_events_, {}); }

 private:
  struct Track {
    bool locked = false;
    double present_s = 0;
    double ambiguity_cyc = 0;
    PathState mode = PathState::kBlocked;
    // calibrated receiver: the drawn re-acquisition of the current return
    bool drawn = false;
    bool seen = false;       // present before (a return, not a first appearance)
    double absent_s = 0;     // since it went away
    double since_return_s = 0;
    ReacquisitionDraw draw;
    double half_cycle_left_s = 0;  // LLI bit 1 while > 0
    bool half_inverted = false;    // the carrier half a cycle off while unresolved
    // An unflagged slip the receiver will flag (ReceiverBehaviour::slip_flag_delay_s): the time
    // left until that epoch's LLI loss of lock (the phase then back on a whole cycle).
    std::optional<double> slip_flag_left_s;
    // ReceiverOptions::rover_phase_min_cn0_dbhz: the carrier phase is reported, and how long the
    // C/N0 has been back above the threshold while it is not.
    bool phase_valid = true;
    double phase_above_s = 0;
  };
  const GeometryModel& geo_;
  const Scenario& sc_;
  ReceiverModel rx_;
  ReceiverBehaviour ideal_;
  const ReceiverBehaviour* beh_;
  std::mt19937_64 rng_;
  std::mt19937_64 rng_rx_;  // the receiver behaviour's draws (the ideal receiver draws none)
  ClockState clk_;
  std::optional<gnss::GpsTime> last_t_;
  std::vector<Track> tracks_;  // by sat index * 4 + signal slot
  std::vector<LockEvent> lock_events_;
};

// Channel states for the IF generator, from the same geometry (no noise, no tracking state).
class ScenarioChannelSource : public ChannelSource {
 public:
  using Trajectory = std::function<void(const gnss::GpsTime&, gnss::Vec3&, gnss::Vec3&)>;  // t -> ENU p, v
  ScenarioChannelSource(const GeometryModel& geo, const Scenario& sc, ReceiverModel rx, Trajectory traj);
  std::vector<ChannelState> channels_at(const gnss::GpsTime& t_rx) const override;

 private:
  const GeometryModel& geo_;
  const Scenario& sc_;
  ReceiverModel rx_;
  Trajectory traj_;
};

}  // namespace ldrn::sim
