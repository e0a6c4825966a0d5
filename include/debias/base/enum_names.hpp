#pragma once
// One table of spellings per enum, so writing, reading, the job schema and the error messages
// cannot disagree on a name.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "debias/base/error.hpp"

namespace debias::base {

/// The spellings of an enum: the first is written, every one is read (older jobs keep loading).
template <class E>
struct EnumNames {
  std::vector<std::pair<E, std::vector<std::string>>> spellings;

  [[nodiscard]] std::string to(E e) const {
    for (const auto& [v, s] : spellings)
      if (v == e) return s.front();
    return "?";
  }
  [[nodiscard]] std::optional<E> from(const std::string& text) const {
    for (const auto& [v, s] : spellings)
      for (const auto& t : s)
        if (t == text) return v;
    return std::nullopt;
  }
  /// Like from(), but an unknown spelling is an InputError: "unknown <what> '<text>' (expected ...)".
  [[nodiscard]] E parse(const std::string& text, const std::string& what) const {
    if (const auto e = from(text)) return *e;
    throw InputError("unknown " + what + " '" + text + "' (expected " + written() + ")");
  }
  /// Every spelling that is read, in table order.
  [[nodiscard]] std::vector<std::string> all() const {
    std::vector<std::string> out;
    for (const auto& [v, s] : spellings) out.insert(out.end(), s.begin(), s.end());
    return out;
  }
  /// The written spellings, comma separated.
  [[nodiscard]] std::string written() const {
    std::string out;
    for (const auto& [v, s] : spellings) out += (out.empty() ? "" : ", ") + s.front();
    return out;
  }
};

}  // namespace debias::base
