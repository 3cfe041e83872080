#pragma once
// Schema<T>: one declaration per config struct says, for every YAML key, which member it
// sets, its unit, range and documentation. The same declaration loads YAML (unknown keys
// are errors with a suggestion, wrong types and out-of-range values name
// file:line:column and the key path, missing keys keep the struct's defaults), emits a
// complete file of defaults (`daasim schema`), and generates docs/scenarios.md — so the
// three cannot drift apart.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/suggest.h"

namespace daasim::scenarios {

// "a|b|c": how an enum's names are shown (its type in the docs, its error messages).
std::string ChoicesText(const std::vector<std::string>& names);

// Where a node came from: "file.yaml:12:5" (1-based line and column).
std::string Where(const std::string& file, const YAML::Node& node);
// Shortest text that reads back to exactly `v`.
std::string FormatDouble(double v);

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false, max_exclusive = false;
  static Range Any() { return {}; }
  static Range Positive() { return {0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  static Range Between(double lo, double hi) { return {lo, hi}; }
  static Range Open(double lo, double hi) { return {lo, hi, true, true}; }
  bool Contains(double v) const;
  bool IsAny() const;
  std::string ToString() const;  // "[0, 1]", "(0, inf)"
};

// What a key takes; code that checks values (the sweep loader) goes by this and the typed
// fields of DocRow, never by its display text.
enum class ValueKind {
  kNumber,
  kInteger,
  kBool,
  kString,
  kEnum,
  kNumbers,
  kStrings,
  kMap,
  kListOfMaps
};

struct DocRow {
  std::string key, type, unit, default_value, doc;  // type: display text ("integer", "a|b")
  ValueKind kind = ValueKind::kMap;
  Range range;                       // kNumber, kInteger: the allowed values
  std::vector<std::string> choices;  // kEnum: the names, in schema order
};

struct LoadContext {
  std::string file;
};

template <class T>
class Schema {
 private:
  template <class M, class Obj>
  static decltype(auto) Access(const M& m, Obj& obj) {
    if constexpr (std::is_member_object_pointer_v<M>) {
      return (obj.*m);
    } else {
      return m(obj);
    }
  }
  template <class M>
  using FieldType = std::remove_cvref_t<decltype(Access(std::declval<M>(), std::declval<T&>()))>;

 public:
  explicit Schema(std::string doc = {}) : doc_(std::move(doc)) {}

  // Each field names its target by a member pointer (&T::speed_mps) or by an accessor
  // lambda, [](auto& t) -> auto& { return t.sim.camera; }, for keys that live deeper in
  // the struct than they sit in the YAML.

  // double, int, bool, std::string, uint64_t members.
  template <class M>
  Schema& Value(std::string key, M member, std::string unit, std::string doc,
                Range range = Range::Any()) {
    using V = FieldType<M>;
    auto f = std::make_shared<Field>();
    f->key = key;
    f->unit = unit;
    f->doc = doc;
    f->range = range;
    f->type = TypeName<V>();
    f->kind = KindOf<V>();
    f->load = [member, range, key](const YAML::Node& n, T& obj, const LoadContext& ctx,
                                   const std::string& path) {
      Access(member, obj) = ParseScalar<V>(n, ctx, path, range);
    };
    f->emit = [member](YAML::Emitter& out, const T& obj) {
      out << ScalarText(Access(member, obj));
    };
    f->document = [member, fp = f.get()](std::vector<DocRow>& rows, const T& defaults,
                                         const std::string& path) {
      rows.push_back(fp->Row(path, ScalarText(Access(member, defaults))));
    };
    fields_.push_back(f);
    return *this;
  }

  // (Lambdas that read their Field hold a raw pointer to it: the Field owns them, and a
  // shared_ptr capture would be a reference cycle that never frees.)

  // A list of numbers (e.g. a 3-vector) of fixed length `size` (0: any length).
  template <class M>
  Schema& Numbers(std::string key, M member, size_t size, std::string unit, std::string doc) {
    using Vec = FieldType<M>;
    auto f = std::make_shared<Field>();
    f->key = key;
    f->unit = unit;
    f->doc = doc;
    f->type = size ? "list of " + std::to_string(size) + " numbers" : "list of numbers";
    f->kind = ValueKind::kNumbers;
    f->load = [member, size](const YAML::Node& n, T& obj, const LoadContext& ctx,
                             const std::string& path) {
      if (!n.IsSequence() || (size && n.size() != size)) {
        throw Error(
            "expected a list of " + (size ? std::to_string(size) + " " : std::string()) + "numbers",
            Dump(n), Where(ctx.file, n) + ": " + path);
      }
      Vec v{};
      if constexpr (requires { v.resize(0); }) v.resize(n.size());
      for (size_t i = 0; i < n.size(); ++i) {
        v[i] = ParseScalar<double>(n[i], ctx, path + "[" + std::to_string(i) + "]", Range::Any());
      }
      Access(member, obj) = v;
    };
    f->emit = [member](YAML::Emitter& out, const T& obj) {
      out << YAML::Flow << YAML::BeginSeq;
      for (double x : Access(member, obj)) out << FormatDouble(x);
      out << YAML::EndSeq;
    };
    f->document = [member, fp = f.get()](std::vector<DocRow>& rows, const T& d,
                                         const std::string& path) {
      std::string s = "[";
      for (double x : Access(member, d)) s += (s.size() > 1 ? ", " : "") + FormatDouble(x);
      rows.push_back(fp->Row(path, s + "]"));
    };
    fields_.push_back(f);
    return *this;
  }

  // A list of strings (a command's arguments).
  template <class M>
  Schema& Strings(std::string key, M member, std::string doc) {
    auto f = std::make_shared<Field>();
    f->key = key;
    f->doc = doc;
    f->type = "list of strings";
    f->kind = ValueKind::kStrings;
    f->load = [member](const YAML::Node& n, T& obj, const LoadContext& ctx,
                       const std::string& path) {
      if (!n.IsSequence())
        throw Error("expected a list of strings", Dump(n), Where(ctx.file, n) + ": " + path);
      std::vector<std::string> v(n.size());
      for (size_t i = 0; i < n.size(); ++i) {
        v[i] =
            ParseScalar<std::string>(n[i], ctx, path + "[" + std::to_string(i) + "]", Range::Any());
      }
      Access(member, obj) = std::move(v);
    };
    f->emit = [member](YAML::Emitter& out, const T& obj) {
      out << YAML::Flow << YAML::BeginSeq;
      for (const std::string& x : Access(member, obj)) out << YAML::DoubleQuoted << x;
      out << YAML::EndSeq;
    };
    f->document = [member, fp = f.get()](std::vector<DocRow>& rows, const T& d,
                                         const std::string& path) {
      std::string s = "[";
      for (const std::string& x : Access(member, d)) s += (s.size() > 1 ? ", " : "") + x;
      rows.push_back(fp->Row(path, s + "]"));
    };
    fields_.push_back(f);
    return *this;
  }

  // An enum spelt as one of `names`.
  template <class M, class E = FieldType<M>>
  Schema& Enum(std::string key, M member, std::vector<std::pair<std::string, E>> names,
               std::string doc) {
    auto f = std::make_shared<Field>();
    f->key = key;
    f->doc = doc;
    for (const auto& [name, value] : names) f->choices.push_back(name);
    f->type = ChoicesText(f->choices);
    f->kind = ValueKind::kEnum;
    f->load = [member, names, fp = f.get()](const YAML::Node& n, T& obj, const LoadContext& ctx,
                                            const std::string& path) {
      const std::string s = ParseScalar<std::string>(n, ctx, path, Range::Any());
      for (const auto& [name, value] : names) {
        if (name == s) {
          Access(member, obj) = value;
          return;
        }
      }
      throw Error("expected one of " + fp->type + DidYouMean(s, fp->choices), s,
                  Where(ctx.file, n) + ": " + path);
    };
    auto name_of = [names](E e) {
      for (const auto& [name, value] : names) {
        if (value == e) return name;
      }
      return std::string("?");
    };
    f->emit = [member, name_of](YAML::Emitter& out, const T& obj) {
      out << name_of(Access(member, obj));
    };
    f->document = [member, name_of, fp = f.get()](std::vector<DocRow>& rows, const T& d,
                                                  const std::string& path) {
      rows.push_back(fp->Row(path, name_of(Access(member, d))));
    };
    fields_.push_back(f);
    return *this;
  }

  // A nested struct with its own schema.
  template <class S, class M>
  Schema& Struct(std::string key, M member, const Schema<S>& sub) {
    auto f = std::make_shared<Field>();
    f->key = key;
    f->doc = sub.doc();
    f->type = "map";
    f->kind = ValueKind::kMap;
    f->load = [member, sub](const YAML::Node& n, T& obj, const LoadContext& ctx,
                            const std::string& path) {
      sub.Load(n, Access(member, obj), ctx, path);
    };
    f->emit = [member, sub](YAML::Emitter& out, const T& obj) {
      sub.Emit(out, Access(member, obj));
    };
    f->document = [member, sub, fp = f.get()](std::vector<DocRow>& rows, const T& d,
                                              const std::string& path) {
      rows.push_back(fp->Row(path, ""));
      sub.Document(rows, Access(member, d), path);
    };
    fields_.push_back(f);
    return *this;
  }

  // A list of structs (waypoints, model instances, sweep axes).
  template <class S, class M>
  Schema& List(std::string key, M member, const Schema<S>& sub) {
    auto f = std::make_shared<Field>();
    f->key = key;
    f->doc = sub.doc();
    f->type = "list of maps";
    f->kind = ValueKind::kListOfMaps;
    f->load = [member, sub](const YAML::Node& n, T& obj, const LoadContext& ctx,
                            const std::string& path) {
      if (!n.IsSequence())
        throw Error("expected a list", Dump(n), Where(ctx.file, n) + ": " + path);
      std::vector<S> v(n.size());
      for (size_t i = 0; i < n.size(); ++i) {
        sub.Load(n[i], v[i], ctx, path + "[" + std::to_string(i) + "]");
      }
      Access(member, obj) = std::move(v);
    };
    f->emit = [member, sub](YAML::Emitter& out, const T& obj) {
      out << YAML::BeginSeq;
      for (const auto& item : Access(member, obj)) sub.Emit(out, item);
      out << YAML::EndSeq;
    };
    f->document = [member, sub, fp = f.get()](std::vector<DocRow>& rows, const T& d,
                                              const std::string& path) {
      rows.push_back(fp->Row(path, std::to_string(Access(member, d).size()) + " items"));
      S item{};
      if (!Access(member, d).empty()) item = Access(member, d)[0];
      sub.Document(rows, item, path + "[]");
    };
    fields_.push_back(f);
    return *this;
  }

  const std::string& doc() const { return doc_; }

  // Reads the keys present in `node` (a map) into `obj`; absent keys keep their values.
  void Load(const YAML::Node& node, T& obj, const LoadContext& ctx, const std::string& path) const {
    if (node.IsNull()) return;
    if (!node.IsMap()) {
      throw Error("expected a map of keys", Dump(node),
                  Where(ctx.file, node) + (path.empty() ? "" : ": " + path));
    }
    std::vector<std::string> keys, seen;
    for (const auto& f : fields_) keys.push_back(f->key);
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      const std::string child = path.empty() ? key : path + "." + key;
      // yaml-cpp keeps both entries of a repeated key; a lookup sees the first, this loop
      // the last, so a repeated key would mean two things at once.
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
        throw Error("key given twice", key,
                    Where(ctx.file, kv.first) + (path.empty() ? "" : ": " + path));
      }
      seen.push_back(key);
      const Field* field = nullptr;
      for (const auto& f : fields_) {
        if (f->key == key) field = f.get();
      }
      if (!field) {
        throw Error("unknown key" + DidYouMean(key, keys), key,
                    Where(ctx.file, kv.first) + (path.empty() ? "" : ": " + path));
      }
      field->load(kv.second, obj, ctx, child);
    }
  }

  void Emit(YAML::Emitter& out, const T& obj) const {
    out << YAML::BeginMap;
    for (const auto& f : fields_) {
      out << YAML::Key << f->key << YAML::Value;
      f->emit(out, obj);
      // Maps and lists carry their doc in the key reference, not as a comment.
      if (f->kind == ValueKind::kMap || f->kind == ValueKind::kListOfMaps) continue;
      std::string comment = f->unit.empty() ? "" : "[" + f->unit + "]";
      if (!f->doc.empty()) comment += (comment.empty() ? "" : " ") + f->doc;
      if (!comment.empty()) out << YAML::Comment(comment);
    }
    out << YAML::EndMap;
  }

  void Document(std::vector<DocRow>& rows, const T& defaults, const std::string& prefix) const {
    for (const auto& f : fields_)
      f->document(rows, defaults, prefix.empty() ? f->key : prefix + "." + f->key);
  }

 private:
  struct Field {
    std::string key, unit, doc, type;
    ValueKind kind = ValueKind::kMap;
    Range range;
    std::vector<std::string> choices;
    DocRow Row(const std::string& path, std::string default_value) const {
      return {path, type, unit, std::move(default_value), doc, kind, range, choices};
    }
    std::function<void(const YAML::Node&, T&, const LoadContext&, const std::string&)> load;
    std::function<void(YAML::Emitter&, const T&)> emit;
    std::function<void(std::vector<DocRow>&, const T&, const std::string&)> document;
  };

  static std::string Dump(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a map";
    return "nothing";
  }

  template <class V>
  static ValueKind KindOf() {
    if constexpr (std::is_same_v<V, bool>) {
      return ValueKind::kBool;
    } else if constexpr (std::is_same_v<V, std::string>) {
      return ValueKind::kString;
    } else if constexpr (std::is_integral_v<V>) {
      return ValueKind::kInteger;
    } else {
      return ValueKind::kNumber;
    }
  }

  template <class V>
  static std::string TypeName() {
    switch (KindOf<V>()) {
      case ValueKind::kBool:
        return "bool";
      case ValueKind::kString:
        return "string";
      case ValueKind::kInteger:
        return "integer";
      default:
        return "number";
    }
  }

  static std::string WithArticle(const std::string& type) {
    return (type[0] == 'i' ? "an " : "a ") + type;
  }

  template <class V>
  static std::string ScalarText(const V& v) {
    if constexpr (std::is_same_v<V, bool>)
      return v ? "true" : "false";
    else if constexpr (std::is_same_v<V, std::string>)
      return v;
    else if constexpr (std::is_integral_v<V>)
      return std::to_string(v);
    else
      return FormatDouble(v);
  }

  template <class V>
  static V ParseScalar(const YAML::Node& n, const LoadContext& ctx, const std::string& path,
                       const Range& range) {
    const std::string where = Where(ctx.file, n) + ": " + path;
    if (!n.IsScalar()) throw Error("expected " + WithArticle(TypeName<V>()), Dump(n), where);
    V v{};
    try {
      v = n.as<V>();
    } catch (const YAML::Exception&) {
      throw Error("expected " + WithArticle(TypeName<V>()), n.Scalar(), where);
    }
    if constexpr (std::is_arithmetic_v<V> && !std::is_same_v<V, bool>) {
      if constexpr (std::is_floating_point_v<V>) {
        if (!std::isfinite(v)) throw Error("expected a finite number", n.Scalar(), where);
      }
      if (!range.Contains(static_cast<double>(v))) {
        throw Error("expected a value in " + range.ToString(), n.Scalar(), where);
      }
    }
    return v;
  }

  std::string doc_;
  std::vector<std::shared_ptr<Field>> fields_;
};

// The text of the file at `path`. Anything but a readable regular file (a folder, a
// device, a pipe) is a daasim::Error that says what it is and that `expected` ("a
// scenario YAML file") was expected.
std::string ReadTextFile(const std::string& path, const std::string& expected);

// Parses a YAML file (ReadTextFile, then LoadYamlString).
YAML::Node LoadYamlFile(const std::string& path, const std::string& expected);
// Parses YAML text; syntax errors become daasim::Error with name:line:column, and so does
// nesting deeper than yaml-cpp's parser allows (500 levels), which would otherwise
// recurse without bound.
YAML::Node LoadYamlString(const std::string& text, const std::string& name);

}  // namespace daasim::scenarios
