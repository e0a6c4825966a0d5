#pragma once
#include <stdexcept>
#include <string>

namespace debias {

/// Bad input from the user: a malformed file, a wrong job, a missing sequence. The `debias`
/// command maps it to exit code 2. The message always names the file (and line or frame).
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace debias
