#pragma once
// One table per configuration struct: each entry names a YAML key, reaches a member, carries its
// range or allowed values and a one-line doc, and takes its default from the struct's default
// member initializer. From the table come the reader (yaml_reader.hpp's strict checks), the
// settings a stage hash covers, `debias config` and the JSON schema, so they cannot drift apart.
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "debias/base/enum_names.hpp"
#include "yaml_reader.hpp"

namespace debias::pipeline::fields {

using json = nlohmann::ordered_json;

/// Bounds of a number; exclusive_min for "> min".
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool exclusive_min = false;
};
/// Bounds of an integer; max at 2^53 means unbounded (JSON numbers).
struct IntRange {
  long long min = 0;
  long long max = 1LL << 53;
};

/// A resolved setting met while walking a table.
struct Leaf {
  std::string path, stage, sequence;
  json value, fallback, schema;
  std::string doc;
};
using LeafVisitor = std::function<void(const Leaf&)>;

/// Where a walk is: the YAML path, the hash the settings enter, the sequence they belong to.
struct Where {
  std::string path, stage, sequence;
  [[nodiscard]] std::string child(const std::string& key) const { return path.empty() ? key : path + "." + key; }
};

/// The spellings of an enum (one table per enum, kept beside the enum).
template <class E>
using Names = base::EnumNames<E>;

template <class S>
struct Field {
  std::string key, doc;
  std::optional<std::string> stage;  ///< unset: the enclosing table's
  bool required = false;
  std::function<void(YamlReader&, S&)> read;
  std::function<void(const S&, const Where&, const LeafVisitor&)> visit;
  std::function<json()> schema;           ///< with default and description
  std::function<bool(const S&)> applies;  ///< unset: always; else the key is rejected when false
  std::string applies_doc;                ///< e.g. "only allowed with kind: sim"
  Field in_stage(std::string s) && {
    stage = std::move(s);
    return std::move(*this);
  }
  Field needed() && {
    required = true;
    return std::move(*this);
  }
  Field only_if(std::function<bool(const S&)> p, std::string why) && {
    applies = std::move(p);
    applies_doc = std::move(why);
    return std::move(*this);
  }
};

template <class S>
struct FieldTable {
  std::vector<Field<S>> fields;

  /// Reads every key of the table (in table order, so a later key may build on an earlier one)
  /// and rejects the keys the table does not know.
  void read(YamlReader& r, S& s) const {
    for (const auto& f : fields) {
      const bool present = r.has(f.key) && !r.node()[f.key].IsNull();
      if (f.applies && !f.applies(s)) {
        if (present) r.fail(r.node()[f.key], f.key, f.applies_doc);
        r.mark_seen(f.key);
        continue;
      }
      if (f.required && !present) r.fail(r.node(), "'" + f.key + "' is required");
      f.read(r, s);
    }
    r.finish();
  }
  void visit(const S& s, const Where& at, const LeafVisitor& v) const {
    for (const auto& f : fields) {
      if (f.applies && !f.applies(s)) continue;
      f.visit(s, Where{at.child(f.key), f.stage.value_or(at.stage), at.sequence}, v);
    }
  }
  [[nodiscard]] json schema(const std::string& doc = "") const {
    json props = json::object();
    json required = json::array();
    for (const auto& f : fields) {
      props[f.key] = f.schema();
      if (f.required) required.push_back(f.key);
    }
    json out = {{"type", "object"}, {"additionalProperties", false}};
    if (!doc.empty()) out["description"] = doc;
    if (!required.empty()) out["required"] = required;
    out["properties"] = props;
    return out;
  }
};

/// s.*m for a member pointer, a(s) for an accessor (a generic lambda serves const and non-const).
template <class A, class S>
decltype(auto) access(const A& a, S& s) {
  if constexpr (std::is_member_object_pointer_v<A>) {
    return (s.*a);
  } else {
    return a(s);
  }
}

/// A leaf from its reader (YamlReader&, key, T&), its JSON form (const T&) and its type schema.
template <class S, class A, class Read, class ToJson>
Field<S> leaf(std::string key, A a, json type, std::string doc, Read read, ToJson to_json) {
  Field<S> f;
  f.key = key;
  f.doc = doc;
  f.read = [key, a, read](YamlReader& r, S& s) { read(r, key, access(a, s)); };
  auto value = [a, to_json](const S& s) { return json(to_json(access(a, s))); };
  f.visit = [value, type, doc](const S& s, const Where& at, const LeafVisitor& v) {
    v(Leaf{at.path, at.stage, at.sequence, value(s), value(S{}), type, doc});
  };
  f.schema = [value, type, doc] {
    json out = type;
    if (const json d = value(S{}); !d.is_null() && d != json("")) out["default"] = d;
    out["description"] = doc;
    return out;
  };
  return f;
}

inline json number_schema(const char* type, double min, double max, bool exclusive_min) {
  json s = {{"type", type}};
  if (std::isfinite(min)) s[exclusive_min ? "exclusiveMinimum" : "minimum"] = min;
  if (std::isfinite(max)) s["maximum"] = max;
  return s;
}
inline json int_schema(const IntRange& r) {
  json s = {{"type", "integer"}};
  if (r.min > -(1LL << 53)) s["minimum"] = r.min;
  if (r.max < (1LL << 53)) s["maximum"] = r.max;
  return s;
}

template <class S, class A>
Field<S> flag(std::string key, A a, std::string doc) {
  return leaf<S>(
      std::move(key), a, json{{"type", "boolean"}}, std::move(doc),
      [](YamlReader& r, const std::string& k, bool& out) { r.optional_bool(k, out); }, [](bool v) { return v; });
}

template <class S, class A>
Field<S> integer(std::string key, A a, IntRange range, std::string doc) {
  return leaf<S>(
      std::move(key), a, int_schema(range), std::move(doc),
      [range](YamlReader& r, const std::string& k, auto& out) { r.optional_int(k, out, range.min, range.max); },
      [](const auto& v) { return v; });
}

template <class S, class A>
Field<S> number(std::string key, A a, Range range, std::string doc) {
  return leaf<S>(
      std::move(key), a, number_schema("number", range.min, range.max, range.exclusive_min), std::move(doc),
      [range](YamlReader& r, const std::string& k, auto& out) {
        double v = static_cast<double>(out);
        r.optional_double(k, v, range.min, range.max, range.exclusive_min);
        out = static_cast<std::remove_reference_t<decltype(out)>>(v);
      },
      [](const auto& v) { return static_cast<double>(v); });
}

template <class S, class A>
Field<S> numbers(std::string key, A a, Range range, std::size_t min_items, std::string doc) {
  json type = {{"type", "array"}, {"items", number_schema("number", range.min, range.max, range.exclusive_min)}};
  if (min_items > 0) type["minItems"] = min_items;
  return leaf<S>(
      std::move(key), a, type, std::move(doc),
      [range, min_items](YamlReader& r, const std::string& k, std::vector<double>& out) {
        r.optional_doubles(k, out, range.min, range.max);
        if (out.size() < min_items) {
          r.fail(r.node()[k], k, "expected at least " + std::to_string(min_items) + " number(s)");
        }
      },
      [](const std::vector<double>& v) { return v; });
}

template <class S, class A>
Field<S> text(std::string key, A a, std::string doc) {
  return leaf<S>(
      std::move(key), a, json{{"type", "string"}}, std::move(doc),
      [](YamlReader& r, const std::string& k, std::string& out) { r.optional_string(k, out); },
      [](const std::string& v) { return v; });
}

template <class S, class A>
Field<S> texts(std::string key, A a, std::string doc) {
  return leaf<S>(
      std::move(key), a, json{{"type", "array"}, {"items", {{"type", "string"}}}}, std::move(doc),
      [](YamlReader& r, const std::string& k, std::vector<std::string>& out) { r.optional_strings(k, out); },
      [](const std::vector<std::string>& v) { return v; });
}

template <class S, class A, class E>
Field<S> choice(std::string key, A a, const Names<E>& names, std::string doc) {
  return leaf<S>(
      std::move(key), a, json{{"enum", names.all()}}, std::move(doc),
      [&names](YamlReader& r, const std::string& k, E& out) {
        std::string v = names.to(out);
        r.optional_string(k, v, names.all());
        out = *names.from(v);
      },
      [&names](const E& v) { return names.to(v); });
}

/// A mapping read by its own table; `Sub` is reached from S by `a`.
/// `after(reader, sub)` checks what needs several keys of the mapping.
template <class S, class Sub, class A>
Field<S> nested(std::string key, A a, const FieldTable<Sub>& table, std::string doc,
                std::function<void(YamlReader&, std::type_identity_t<Sub>&)> after = {}) {
  Field<S> f;
  f.key = key;
  f.doc = doc;
  f.read = [key, a, &table, after](YamlReader& r, S& s) {
    auto child = r.child(key);
    table.read(child, access(a, s));
    if (after) after(child, access(a, s));
  };
  f.visit = [a, &table](const S& s, const Where& at, const LeafVisitor& v) { table.visit(access(a, s), at, v); };
  f.schema = [&table, doc] { return table.schema(doc); };
  return f;
}

/// A list of mappings, each read by `table` after `init(parent, element)` and completed by
/// `done(parent, element, reader)`; `name(element)` is the sequence its settings belong to.
template <class S, class E, class A, class Init, class Done, class Name>
Field<S> list(std::string key, A a, const FieldTable<E>& table, Init init, Done done, Name name, std::string doc) {
  Field<S> f;
  f.key = key;
  f.doc = doc;
  f.read = [key, a, &table, init, done](YamlReader& r, S& s) {
    r.mark_seen(key);
    if (!r.has(key) || r.node()[key].IsNull()) return;
    const auto n = r.node()[key];
    if (!n.IsSequence()) r.fail(n, key, "expected a list");
    auto& out = access(a, s);
    out.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      E e;
      init(s, e);
      YamlReader er = r.at(n[i], r.key_path(key) + "[" + std::to_string(i) + "]");
      table.read(er, e);
      done(s, e, er);
      out.push_back(std::move(e));
    }
  };
  f.visit = [a, &table, name](const S& s, const Where& at, const LeafVisitor& v) {
    const auto& items = access(a, s);
    for (std::size_t i = 0; i < items.size(); ++i) {
      table.visit(items[i], Where{at.path + "[" + std::to_string(i) + "]", at.stage, name(items[i])}, v);
    }
  };
  f.schema = [&table, doc] { return json{{"type", "array"}, {"description", doc}, {"items", table.schema()}}; };
  return f;
}

}  // namespace debias::pipeline::fields
