#pragma once
// Spreading codes of the project's signals (DESIGN §2), as chip levels +1/-1 with the usual
// mapping logic 0 -> +1, logic 1 -> -1.
//
//  - GPS L1 C/A (IS-GPS-200 3.3.2.3): Gold code G1 xor G2 delayed; G1 = 1+x^3+x^10,
//    G2 = 1+x^2+x^3+x^6+x^8+x^9+x^10, both start all ones; G2 delays for PRN 1-63 from
//    data/gps_ca_test_vectors.txt (ICD Tables 3-I, 6-I). 1023 chips, 1.023 Mcps.
//  - SBAS L1 (PRN 120-158): same generator, G2 delays from data/sbas_prn_codes.txt (Table 6-I).
//  - Galileo E1-B / E1-C primary memory codes (OS SIS ICD Annex C), 4092 chips at 1.023 Mcps,
//    PRN 1-50, from data/galileo_e1{b,c}_codes.txt (first chip = MSB of the first hex digit);
//    E1-C secondary code CS25_1 (25 chips, one per 4 ms primary period).
//  - GPS L2C CM (10230 chips) and CL (767250 chips), 511.5 kcps each (IS-GPS-200 3.3.2.4):
//    modular register 1+x^3+x^4+x^5+x^6+x^9+x^11+x^13+x^16+x^19+x^21+x^24+x^27, output = LSB,
//    started from data/gps_l2c_initial_states.txt, short-cycled and reset every period.
// Unknown PRNs give std::nullopt. Results are computed on each call (cache them).
#include <cstdint>
#include <optional>
#include <vector>

#include "common/gnss/ids.hpp"

namespace ldrn::sdr {

using Chips = std::vector<int8_t>;

std::optional<Chips> gps_ca_code(int prn);      // PRN 1-63
std::optional<Chips> sbas_code(int prn);        // PRN 120-158
std::optional<Chips> galileo_e1b_code(int prn);  // PRN 1-50
std::optional<Chips> galileo_e1c_code(int prn);  // PRN 1-50
const Chips& galileo_e1c_secondary_code();       // 25 chips
std::optional<Chips> gps_l2cm_code(int prn);     // PRN 1-63, 159-210
std::optional<Chips> gps_l2cl_code(int prn);     // PRN 1-63, 159-210

// Register states of the L2C generators (octal values of the ICD tables).
struct L2cStates {
  uint32_t cm_init = 0, cl_init = 0, cm_end = 0, cl_end = 0;
};
std::optional<L2cStates> gps_l2c_states(int prn);
// Runs the L2C register from init for n_shifts shifts, returns the state (ICD "end state" after N-1).
uint32_t l2c_advance(uint32_t init, long n_shifts);
// G2 delay in chips of a C/A or SBAS PRN (1-63, 120-158).
std::optional<int> ca_g2_delay(int prn);
// The ICD "first 10 chips" octal value of a C/A (1-63) or SBAS (120-158) PRN, from the tables.
std::optional<int> ca_first10_octal(int prn);

inline constexpr double kCaChipRate_hz = 1.023e6;
inline constexpr int kCaCodeLength = 1023;
inline constexpr int kGalE1CodeLength = 4092;
inline constexpr int kL2cmCodeLength = 10230;
inline constexpr long kL2clCodeLength = 767250;
inline constexpr double kL2cChipRate_hz = 511.5e3;  // each of CM and CL; multiplexed at 1.023 Mcps

}  // namespace ldrn::sdr
