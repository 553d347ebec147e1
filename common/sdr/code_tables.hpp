#pragma once
// The signal-ICD code tables, embedded byte for byte from common/sdr/data/*.txt at build time
// (see embed_data.cmake and data/ provenance in /work/shared/data/icd/MANIFEST.md).
// tests/code_tables_test.cpp pins each table's SHA-256.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace ldrn::sdr::tables {
extern const std::string_view k_galileo_e1b_codes;       // PRN n hex (1023 hex = 4092 chips, MSB first)
extern const std::string_view k_galileo_e1c_codes;       // same format
extern const std::string_view k_galileo_e1c_secondary;   // CS25_1 HEX / BITS
extern const std::string_view k_gps_l2c_initial_states;  // PRN CM_INIT CL_INIT CM_END CL_END (octal)
extern const std::string_view k_sbas_prn_codes;          // PRN G2_DELAY G2_INIT FIRST10 (octal)
extern const std::string_view k_gps_ca_test_vectors;     // PRN TAP1 TAP2 G2_DELAY FIRST10 (octal)
}  // namespace ldrn::sdr::tables

namespace ldrn::sdr {
// SHA-256 (FIPS 180-4) of a byte string, lower-case hex. Used to pin the embedded tables.
std::string sha256_hex(std::string_view data);
}  // namespace ldrn::sdr
