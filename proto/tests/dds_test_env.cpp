// Linked into every dds-labelled test binary (ldrn_dds_test): pins Cyclone DDS to the loopback
// configuration before any participant exists, and tells tests where the programs are.
// (ctest's ENVIRONMENT property cannot carry several variables through gtest_discover_tests.)
#include <cstdlib>

namespace {
struct DdsTestEnv {
  DdsTestEnv() {
    ::setenv("CYCLONEDDS_URI", LDRN_DDS_URI, 1);
    ::setenv("LDRN_BIN_DIR", LDRN_BIN_DIR_PATH, 0);
  }
} const g_env;
}  // namespace
