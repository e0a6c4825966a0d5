#pragma once
// Small text helpers shared by the io readers (KITTI, TUM, scan folders, bags): private to io.
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace debias::io::detail {

/// 'path', for error messages. Appended in steps: GCC 12 warns falsely (-Wrestrict) on
/// "'" + std::string once inlined.
inline std::string quoted(const std::filesystem::path& p) {
  std::string out(1, '\'');
  out += p.string();
  out += '\'';
  return out;
}

/// Parses whitespace-separated doubles; false on any token that is not a number.
inline bool parse_numbers(const std::string& text, std::vector<double>& out) {
  out.clear();
  std::istringstream ss(text);
  std::string tok;
  while (ss >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') return false;
    out.push_back(v);
  }
  return true;
}

}  // namespace debias::io::detail
