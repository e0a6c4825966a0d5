#pragma once
// Strict reading of a YAML mapping: every key must be known, every value of the right type and
// range; errors name the file, the line and the YAML path, e.g.
//   jobs/x.yaml:12: stages.odometry.max_iterations: expected a positive integer, got -3
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "debias/base/error.hpp"

namespace debias::pipeline {

/// The --set overrides as (key path, text) in the order given: an error in a value that came
/// from the command line cites the override, not a line of the file it never was in.
using Overrides = std::vector<std::pair<std::string, std::string>>;

class YamlReader {
 public:
  YamlReader(YAML::Node node, std::string path, std::string file, std::shared_ptr<const Overrides> overrides = {})
      : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)), overrides_(std::move(overrides)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail(node_, "expected a mapping");
  }

  /// A reader of `node` (e.g. a list element) at YAML path `path`, in the same file.
  [[nodiscard]] YamlReader at(YAML::Node node, std::string path) const {
    return YamlReader(std::move(node), std::move(path), file_, overrides_);
  }

  [[nodiscard]] bool has(const std::string& key) const { return node_ && node_.IsMap() && node_[key]; }
  [[nodiscard]] const YAML::Node& node() const { return node_; }
  [[nodiscard]] std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  /// A nested mapping (empty reader if absent).
  YamlReader child(const std::string& key) {
    seen_.insert(key);
    return YamlReader(has(key) ? node_[key] : YAML::Node(), key_path(key), file_, overrides_);
  }

  void optional_string(const std::string& key, std::string& out, const std::vector<std::string>& allowed = {}) {
    if (!take(key)) return;
    const auto n = node_[key];
    if (!n.IsScalar()) fail(n, key, "expected a string");
    const auto v = n.as<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) {
        if (!list.empty()) list += ", ";
        list += a;
      }
      fail(n, key, "expected one of " + list + ", got '" + v + "'");
    }
    out = v;
  }

  void optional_bool(const std::string& key, bool& out) {
    if (!take(key)) return;
    const auto n = node_[key];
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(n, key, "expected true or false, got " + show(n));
    out = v;
  }

  template <typename Int>
  void optional_int(const std::string& key, Int& out, long long min, long long max = (1LL << 53)) {
    if (!take(key)) return;
    const auto n = node_[key];
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) {
      fail(n, key, std::string("expected ") + int_kind(min) + ", got " + show(n));
    }
    if (v < min || v > max) {
      // The kind alone when the bound that was crossed is the kind's own ("a positive integer, got -3").
      const std::string bound = (v < min && (min == 0 || min == 1)) ? "" : range(min, max);
      fail(n, key, std::string("expected ") + int_kind(min) + bound + ", got " + show(n));
    }
    out = static_cast<Int>(v);
  }

  void optional_double(const std::string& key, double& out, double min, double max, bool exclusive_min = false) {
    if (!take(key)) return;
    const auto n = node_[key];
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      fail(n, key, "expected a number, got " + show(n));
    }
    if (v < min || v > max || (exclusive_min && v == min)) {
      fail(n, key,
           "expected a number in " + std::string(exclusive_min ? "(" : "[") + fmt_num(min) + ", " + fmt_num(max) +
               "], got " + show(n));
    }
    out = v;
  }

  /// A number or the string "auto"; returns true for "auto".
  bool optional_double_or_auto(const std::string& key, double& out, double min, double max, bool current_auto) {
    if (!has(key)) return current_auto;
    if (node_[key].IsScalar() && node_[key].as<std::string>() == "auto") {
      seen_.insert(key);
      return true;
    }
    optional_double(key, out, min, max);
    return false;
  }

  /// A list of numbers, each in [min, max].
  void optional_doubles(const std::string& key, std::vector<double>& out, double min, double max) {
    if (!take(key)) return;
    const auto n = node_[key];
    if (!n.IsSequence()) fail(n, key, "expected a list of numbers, got " + show(n));
    out.clear();
    for (const auto& e : n) {
      double v = 0;
      if (!e.IsScalar() || !YAML::convert<double>::decode(e, v) || !std::isfinite(v) || v < min || v > max) {
        fail(e, key, "expected a list of numbers in [" + fmt_num(min) + ", " + fmt_num(max) + "], got " + show(e));
      }
      out.push_back(v);
    }
  }

  void optional_strings(const std::string& key, std::vector<std::string>& out) {
    if (!take(key)) return;
    const auto n = node_[key];
    if (!n.IsSequence()) fail(n, key, "expected a list of strings");
    out.clear();
    for (const auto& e : n) {
      if (!e.IsScalar()) fail(e, key, "expected a list of strings");
      out.push_back(e.as<std::string>());
    }
  }

  /// Rejects keys that were never read.
  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!seen_.count(key)) fail(kv.first, key, "unknown key");
    }
  }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& what) const {
    const std::string full = key_path(key);
    // An unknown key may be the first part of an override's path (--set stages.odometri.x=1).
    const std::string* o = override_for(full, true);
    throw InputError((o ? "--set " + *o : file_line(n)) + ": " + full + ": " + what);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const {
    const std::string* o = path_.empty() ? nullptr : override_for(path_, false);
    throw InputError((o ? "--set " + *o : file_line(n)) + ": " + (path_.empty() ? "(top level)" : path_) + ": " + what);
  }
  void mark_seen(const std::string& key) { seen_.insert(key); }

 private:
  bool take(const std::string& key) {
    seen_.insert(key);
    return has(key) && !node_[key].IsNull();
  }
  [[nodiscard]] std::string file_line(const YAML::Node& n) const {
    return n.Mark().is_null() ? file_ : file_ + ":" + std::to_string(n.Mark().line + 1);
  }
  /// The last override that set `full` or a mapping around it (or, with `below`, a key inside it).
  [[nodiscard]] const std::string* override_for(const std::string& full, bool below) const {
    if (!overrides_) return nullptr;
    auto starts = [](const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; };
    for (auto it = overrides_->rbegin(); it != overrides_->rend(); ++it) {
      const auto& [key, text] = *it;
      if (key == full || starts(full, key + ".") || starts(full, key + "[") || (below && starts(key, full + "."))) {
        return &text;
      }
    }
    return nullptr;
  }
  static std::string show(const YAML::Node& n) {
    if (n.IsScalar()) return n.as<std::string>();
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }
  static const char* int_kind(long long min) {
    return min == 1 ? "a positive integer" : (min == 0 ? "a non-negative integer" : "an integer");
  }
  static std::string range(long long min, long long max) {
    if (max >= (1LL << 53)) return min > 1 ? " >= " + std::to_string(min) : "";
    if (min == 0 || min == 1) return " (at most " + std::to_string(max) + ")";
    return " in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  }
  static std::string fmt_num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

  YAML::Node node_;
  std::string path_, file_;
  std::shared_ptr<const Overrides> overrides_;
  std::set<std::string> seen_;
};

}  // namespace debias::pipeline
