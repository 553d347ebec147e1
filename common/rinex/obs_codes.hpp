#pragma once
// Internal: RINEX observation codes -> (kind, signal). See obs.hpp for the RINEX 2 mapping.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/gnss/ids.hpp"

namespace ldrn::rinex::detail {

enum class ObsKind : uint8_t { kCode, kPhase, kDoppler, kSnr };

struct ObsCode {
  ObsKind kind;
  char band;
  char attr;
};

std::optional<ObsKind> kind_from_letter(char c);
char letter_from_kind(ObsKind k);

// RINEX 3 code "C1C". std::nullopt for codes that are not C/L/D/S + band digit + attribute.
std::optional<ObsCode> classify_v3(std::string_view code, gnss::System sys, double version);

// RINEX 2 code "L1" for one system, given all of the file's RINEX 2 types.
std::optional<ObsCode> map_v2(std::string_view code, gnss::System sys, const std::vector<std::string>& all_types);

}  // namespace ldrn::rinex::detail
