#pragma once
// The CSV reader of the golden experiment tests (table1_test, table2_test): a header line, then
// rows; commas inside double-quoted fields do not split. Each row maps a column name to its text.
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace ldrn::golden_test {

using Row = std::map<std::string, std::string>;

inline std::vector<Row> read_csv(const std::filesystem::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in) << p;
  auto split = [](const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    bool q = false;
    for (char c : line) {
      if (c == '"') q = !q;
      else if (c == ',' && !q) out.push_back(cur), cur.clear();
      else cur += c;
    }
    out.push_back(cur);
    return out;
  };
  std::string line;
  std::getline(in, line);
  const auto head = split(line);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto v = split(line);
    EXPECT_EQ(v.size(), head.size()) << p << ": " << line;
    Row r;
    for (size_t i = 0; i < head.size() && i < v.size(); ++i) r[head[i]] = v[i];
    rows.push_back(r);
  }
  return rows;
}

}  // namespace ldrn::golden_test
