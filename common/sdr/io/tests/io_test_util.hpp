#pragma once
// Test helpers: a per-test scratch directory and SigMF recordings whose sample k encodes k.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/sdr/io/sample_format.hpp"

namespace ldrn::sdr::io::testutil {

inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = std::filesystem::temp_directory_path() /
           ("ldrn_sdr_io_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The I and Q values written for sample k (they fit every datatype exactly).
inline int pattern_i(std::int64_t k) { return static_cast<int>(k % 101) - 50; }
inline int pattern_q(std::int64_t k) { return 50 - static_cast<int>((k * 7) % 97); }

inline void append_le(std::vector<char>& out, const void* p, std::size_t n) {
  const auto* b = static_cast<const char*>(p);
  out.insert(out.end(), b, b + n);  // hosts here are little-endian
}

inline std::vector<char> pattern_bytes(SampleType type, std::int64_t samples) {
  std::vector<char> out;
  for (std::int64_t k = 0; k < samples; ++k)
    for (int v : {pattern_i(k), pattern_q(k)}) {
      if (type == SampleType::kCi8) {
        const auto x = static_cast<std::int8_t>(v);
        append_le(out, &x, 1);
      } else if (type == SampleType::kCi16Le) {
        const auto x = static_cast<std::int16_t>(v * 300);  // beyond int8 range
        append_le(out, &x, 2);
      } else {
        const float x = static_cast<float>(v) * 0.25f;
        append_le(out, &x, 4);
      }
    }
  return out;
}

// Expected values as read back (ci16 pattern is scaled by 300, cf32 by 0.25).
inline double expected_i(SampleType type, std::int64_t k) {
  return type == SampleType::kCi8      ? pattern_i(k)
         : type == SampleType::kCi16Le ? pattern_i(k) * 300
                                       : pattern_i(k) * 0.25;
}
inline double expected_q(SampleType type, std::int64_t k) {
  return type == SampleType::kCi8      ? pattern_q(k)
         : type == SampleType::kCi16Le ? pattern_q(k) * 300
                                       : pattern_q(k) * 0.25;
}

inline void write_file(const std::filesystem::path& p, const std::vector<char>& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline nlohmann::json meta_json(SampleType type, double rate_hz) {
  nlohmann::json j;
  j["global"]["core:datatype"] = to_string(type);
  j["global"]["core:sample_rate"] = rate_hz;
  j["global"]["core:version"] = "1.0.0";
  j["captures"] = nlohmann::json::array({{{"core:sample_start", 0}, {"core:frequency", 1575.42e6}}});
  return j;
}

// Writes base.sigmf-meta (from j) and base.sigmf-data (`samples` pattern samples); returns the meta path.
inline std::string write_sigmf(const std::filesystem::path& base, const nlohmann::json& j, std::int64_t samples) {
  const auto type = *sample_type_from_string(j["global"]["core:datatype"].get<std::string>(), "test");
  write_file(base.string() + ".sigmf-data", pattern_bytes(type, samples));
  std::ofstream(base.string() + ".sigmf-meta") << j.dump(2);
  return base.string() + ".sigmf-meta";
}

}  // namespace ldrn::sdr::io::testutil
