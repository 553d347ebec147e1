#pragma once
// TOML configuration of the RTK engine: table [rtk], one key per RtkOptions field (same name).
// Unknown keys, wrong types and out-of-range values are errors naming file and key.
// `--set key=value` overrides use the same names ("rtk." prefix optional).
//
// Profiles (rover/config/rtk_profiles.hpp): the key `profile` — in the [rtk] table or as an
// override `profile=NAME` (what `--profile NAME` passes) — names the starting values. It is
// resolved first, whatever its position; an override's profile wins over the file's. Then the
// file's other keys apply, then the other overrides, in order. Without it: "default".
// An unknown profile is an error naming the known ones.
#include <string>
#include <vector>

#include "common/config/toml_table.hpp"
#include "common/gnss/result.hpp"
#include "rover/rtk/options.hpp"

namespace ldrn::rover {

inline constexpr const char* kProfileKey = "profile";

// Loads options from `path` ("" = defaults) and applies `overrides` ("key=value") in order.
gnss::Result<rtk::RtkOptions> load_rtk_options(const std::string& path, const std::vector<std::string>& overrides);
// Same from TOML text (for tests); `name` is used in error messages.
gnss::Result<rtk::RtkOptions> parse_rtk_options(const std::string& toml_text, const std::string& name,
                                                const std::vector<std::string>& overrides);
// Same from the [rtk] table of a document another module reads (the rover's live config).
gnss::Result<rtk::RtkOptions> parse_rtk_table(config::Table& rtk_table, const std::vector<std::string>& overrides);
// Checks ranges; error names the key ("rtk.<key>").
gnss::Status validate(const rtk::RtkOptions& o);
// Every key with its current value, as TOML (documents the defaults: `ldrn_rover config`). The
// output names no profile: it loads back to `o` whatever profile it was made from.
std::string dump_toml(const rtk::RtkOptions& o);

}  // namespace ldrn::rover
