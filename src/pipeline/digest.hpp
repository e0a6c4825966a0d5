#pragma once
// FNV-1a 64 of a text as 16 hex digits: the stage hashes, skip keys and input identities. Not
// cryptographic; it only has to tell settings and file listings apart.
#include <cstdint>
#include <cstdio>
#include <string>

namespace debias::pipeline {

inline std::string digest(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace debias::pipeline
