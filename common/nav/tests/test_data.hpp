#pragma once
// Shared-data lookup for nav tests: empty when LDRN_SHARED_DATA is unset or missing.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace ldrn::nav::test_data {

inline std::string shared_file(const std::string& rel) {
  const char* d = std::getenv("LDRN_SHARED_DATA");
  if (d == nullptr) return {};
  const std::filesystem::path p = std::filesystem::path(d) / rel;
  return std::filesystem::exists(p) ? p.string() : std::string{};
}

}  // namespace ldrn::nav::test_data
