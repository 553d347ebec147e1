// Writes the DDS fuzzer's seeds (dds_fuzz_body.hpp dds_fuzz_seeds) into OUT_DIR, one file each.
// and, given a RINEX navigation file, its first ephemerides of each system. Usage: dds_fuzz_seeds OUT_DIR [NAV]
#include <cstdio>
#include <fstream>
#include <map>
#include <variant>
#include <string>

#include "common/nav/rinex_nav.hpp"
#include "proto/fuzz/dds_fuzz_body.hpp"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s OUT_DIR [NAV]\n", argv[0]);
    return 2;
  }
  std::vector<ldrn::nav::Ephemeris> ephs;
  if (argc == 3) {
    const auto nav = ldrn::nav::read_nav(argv[2]);
    if (!nav) {
      std::fprintf(stderr, "%s\n", nav.error().message().c_str());
      return 1;
    }
    std::map<ldrn::gnss::System, int> per_system;
    for (const auto& e : nav->ephemerides) {
      const auto sys = std::visit([](const auto& x) { return x.sat.sys; }, e);
      if (++per_system[sys] <= 2) ephs.push_back(e);
    }
  }
  int n = 0;
  for (const auto& s : ldrn::proto::dds_fuzz_seeds(ephs)) {
    std::ofstream f(std::string(argv[1]) + "/" + s.name, std::ios::binary);
    f.write(reinterpret_cast<const char*>(s.bytes.data()), static_cast<std::streamsize>(s.bytes.size()));
    if (!f) {
      std::fprintf(stderr, "cannot write %s/%s\n", argv[1], s.name.c_str());
      return 1;
    }
    ++n;
  }
  std::printf("%d seeds\n", n);
  return 0;
}
