#pragma once
/// One description of a job's options, read by every front end. For each option: its public name
/// (the Python keyword; the CLI flag is "--" + the name with '-' for '_' unless `flag` says
/// otherwise), its help text, unit, allowed range or choices, the option-struct fields an
/// OptionError about it names, and how to read and set it in the options struct. The CLI's flags,
/// Python's keywords and their docstrings are made from it, and `check` enforces every range here,
/// once, for both (the Ceres `Options::IsValid` idea: a request is checked without running it).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::app {

/// How an option's value is read from and written to an options struct `O`. A getter and a setter
/// rather than a reference, so that an option may stand for a transformed field (--no-lyapunov
/// for `lyapunov`).
template <class O, class T>
struct OptionAccess {
  using value_type = T;
  std::function<T(const O&)> get;
  std::function<void(O&, T)> set;
};

/// The value types options have. Front ends parse each the same way for every option: numbers and
/// text as given; lists as "a,b,c" on the command line and as sequences in Python; a range as two
/// values (--range1 LO HI, range1=(lo, hi)).
template <class O>
using AnyOptionAccess =
    std::variant<OptionAccess<O, bool>, OptionAccess<O, int>, OptionAccess<O, long>, OptionAccess<O, unsigned long>,
                 OptionAccess<O, unsigned long long>, OptionAccess<O, double>, OptionAccess<O, std::string>,
                 OptionAccess<O, std::optional<double>>, OptionAccess<O, std::optional<int>>,
                 OptionAccess<O, std::optional<long>>, OptionAccess<O, std::vector<int>>, OptionAccess<O, std::vector<long>>,
                 OptionAccess<O, std::vector<double>>, OptionAccess<O, std::vector<std::string>>,
                 OptionAccess<O, std::optional<std::pair<double, double>>>>;

/// What a front end does with an option besides taking its value.
enum class OptionRole {
  value,       ///< a value as its type says
  model,       ///< a model name (Python also takes a saunter.Model, which sets `params` too)
  controller,  ///< a controller spec (Python also takes a saunter.Controller or saunter.Policy)
  output,      ///< the job's main output path (Python: None writes nothing)
  policy,      ///< a policy file (Python also takes a saunter.Policy)
  input,       ///< a file the run reads (an output may not be it: run_inputs.hpp)
};

/// The allowed values of a number (each element of a list) or a text option.
struct OptionBounds {
  std::optional<double> min, max;
  bool min_open = false, max_open = false;
  std::vector<std::string> choices;  ///< text: one of these
  std::string note;                  ///< said after the range: "0: automatic"
  std::string reason;                ///< the refusal's text, when not made from the above

  bool empty() const { return !min && !max && choices.empty() && reason.empty(); }
  /// The allowed values without the note: "in [0, 64]", "> 0", "one of a, b". (Appended piece by
  /// piece: GCC 12 warns falsely, -Wrestrict, on some `"(" + std::string` chains.)
  std::string range() const {
    std::string r;
    if (!choices.empty()) {
      r = "one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) r.append(i ? ", " : "").append(choices[i]);
    } else if (min && max) {
      r.append("in ").append(min_open ? "(" : "[").append(format_g(*min)).append(", ").append(format_g(*max));
      r.append(max_open ? ")" : "]");
    } else if (min) {
      r.append(min_open ? "> " : ">= ").append(format_g(*min));
    } else if (max) {
      r.append(max_open ? "< " : "<= ").append(format_g(*max));
    }
    return r;
  }
  /// "must be in [0, 64] (0: automatic)", "must be > 0", "must be one of a, b".
  std::string refusal() const {
    if (!reason.empty()) return reason;
    std::string r = "must be ";
    r.append(range());
    if (!note.empty()) r.append(" (").append(note).append(")");
    return r;
  }
  bool allows(double v) const {
    if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
    if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
    return true;
  }
  bool allows(const std::string& v) const {
    if (choices.empty()) return true;
    for (const auto& c : choices)
      if (c == v) return true;
    return false;
  }
};

/// The CLI flag of an option named `name`: "--slope-min" for "slope_min".
inline std::string flag_for(const std::string& name) {
  std::string f = "--" + name;
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

/// One option of a job.
template <class O>
struct OptionField {
  std::string name;                 ///< public name: the Python keyword ("slope_min")
  std::string flag_;                ///< the CLI flag when it is not "--" + name with '-' for '_'
  std::string help;                 ///< one line, for both front ends
  std::string unit;                 ///< "rad", "s", "N m"; "" for none
  std::vector<std::string> fields;  ///< option-struct fields an OptionError names for this option
  OptionBounds bounds;
  OptionRole role = OptionRole::value;
  bool required = false;            ///< the CLI insists on the flag (Python: the job refuses a missing value)
  bool cli = true, python = true;   ///< where it is offered
  bool repeated = false;            ///< a list given as a repeated flag (--controller A --controller B), not "a,b"
  bool positional = false;          ///< the CLI takes it without a flag (saunter evaluate FILE)
  int max_values = 0;               ///< a repeated list: at most this many values (0: any number)
  char split = 0;                   ///< a repeated list: one argument may also hold several, split at this
  std::vector<std::string> aliases; ///< other names the CLI takes (--eval-threads for --threads)
  /// Set before every other option a call gives (a named task that sets several options, which
  /// the others given beside it then change), whatever the order they are given in.
  bool first = false;
  AnyOptionAccess<O> access;
  /// Python's starting value where it differs from the CLI's (the struct's default): a call in a
  /// notebook is not a command run on purpose (train's budget). Null: the struct's default.
  std::function<void(O&)> python_default;

  /// The CLI flag: "--slope-min" for "slope_min", unless set otherwise; a positional's name
  /// ("file"), which is its name unless set otherwise.
  std::string flag() const {
    if (positional) return flag_.empty() ? name : flag_;
    return flag_.empty() ? flag_for(name) : flag_;
  }
  /// How the CLI's messages name the option: its flag, a positional in capitals ("FILE").
  std::string cli_label() const {
    std::string l = flag();
    if (positional)
      for (char& c : l) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return l;
  }
  /// The option-struct field OptionError reports for this option (its own check included).
  const std::string& field() const { return fields.empty() ? name : fields.front(); }
  /// The help with the unit and the allowed range (one text for `saunter CMD --help` and help()).
  std::string described() const {
    std::string d = help, u;
    if (!unit.empty()) u.append("[").append(unit).append("]");
    if (!u.empty() && d.find(u) == std::string::npos) d.append(" ").append(u);
    if (!bounds.choices.empty() || bounds.empty() || !bounds.reason.empty()) return d;
    d.append(" (").append(bounds.range());
    if (!bounds.note.empty()) d.append("; ").append(bounds.note);
    return d.append(")");
  }

  // Fluent settings, for the tables.
  OptionField& flag(std::string f) { flag_ = std::move(f); return *this; }
  OptionField& also(std::string field) { fields.push_back(std::move(field)); return *this; }
  OptionField& in(double lo, double hi) { bounds.min = lo; bounds.max = hi; return *this; }
  OptionField& at_least(double lo) { bounds.min = lo; return *this; }
  OptionField& above(double lo) { bounds.min = lo; bounds.min_open = true; return *this; }
  OptionField& one_of(std::vector<std::string> c) { bounds.choices = std::move(c); return *this; }
  OptionField& note(std::string n) { bounds.note = std::move(n); return *this; }
  OptionField& refused_as(std::string r) { bounds.reason = std::move(r); return *this; }
  OptionField& in_unit(std::string u) { unit = std::move(u); return *this; }
  OptionField& as(OptionRole r) { role = r; return *this; }
  OptionField& needed() { required = true; return *this; }
  OptionField& repeatable() { repeated = true; return *this; }
  OptionField& without_flag() { positional = true; return *this; }
  OptionField& at_most_values(int n) { max_values = n; return *this; }
  OptionField& split_at(char c) { split = c; return *this; }
  OptionField& alias(std::string a) { aliases.push_back(std::move(a)); return *this; }
  OptionField& applied_first() { first = true; return *this; }
  /// Python starts from `v` (of the option's type) instead of the struct's default.
  template <class V>
  OptionField& default_in_python(V v) {
    python_default = std::visit(
        [&](const auto& a) -> std::function<void(O&)> {
          using T = typename std::remove_cvref_t<decltype(a)>::value_type;
          if constexpr (std::is_constructible_v<T, V>) return [set = a.set, t = T(v)](O& o) { set(o, t); };
          else throw std::logic_error("default_in_python: " + name + " is not of that type");
        },
        access);
    return *this;
  }
};

namespace detail {

// The refusal of a value outside `b` (nullopt: allowed); `text` is the value as the refusal shows it.
template <class T>
struct BoundsCheck {
  static std::optional<std::string> refusal(const OptionBounds&, const T&, std::string&) { return std::nullopt; }
};
template <class T>
  requires std::is_arithmetic_v<T>
struct BoundsCheck<T> {
  static std::optional<std::string> refusal(const OptionBounds& b, const T& v, std::string& text) {
    if constexpr (std::is_same_v<T, bool>) {
      return std::nullopt;
    } else {
      const double x = static_cast<double>(v);
      if constexpr (std::is_floating_point_v<T>) {
        text = format_g(x);
        // No quantity of saunter is infinite or NaN.
        if (!std::isfinite(x)) return std::string("must be a finite number");
      } else {
        text = std::to_string(v);
      }
      if (b.allows(x)) return std::nullopt;
      return b.refusal();
    }
  }
};
template <>
struct BoundsCheck<std::string> {
  static std::optional<std::string> refusal(const OptionBounds& b, const std::string& v, std::string& text) {
    text = v;
    if (b.allows(v)) return std::nullopt;
    return b.refusal();
  }
};
template <class T>
struct BoundsCheck<std::optional<T>> {
  static std::optional<std::string> refusal(const OptionBounds& b, const std::optional<T>& v, std::string& text) {
    if (!v) return std::nullopt;
    return BoundsCheck<T>::refusal(b, *v, text);
  }
};
template <class T>
struct BoundsCheck<std::vector<T>> {
  static std::optional<std::string> refusal(const OptionBounds& b, const std::vector<T>& v, std::string& text) {
    for (const auto& e : v)
      if (auto r = BoundsCheck<T>::refusal(b, e, text)) return r;
    return std::nullopt;
  }
};

}  // namespace detail

/// The options of one job (or of a part several jobs share, such as the model).
template <class O>
class OptionSpec {
 public:
  /// An option for the member `m` of O.
  template <class T>
  OptionField<O>& add(std::string name, T O::*m, std::string help) {
    return add_access<T>(std::move(name), [m](const O& o) { return o.*m; }, [m](O& o, T v) { o.*m = std::move(v); },
                         std::move(help));
  }
  /// An option for whatever `ref(o)` returns a reference to (a nested member).
  template <class F>
  OptionField<O>& add_ref(std::string name, F ref, std::string help) {
    using T = std::remove_cvref_t<decltype(ref(std::declval<O&>()))>;
    return add_access<T>(
        std::move(name), [ref](const O& o) { return ref(const_cast<O&>(o)); },
        [ref](O& o, T v) { ref(o) = std::move(v); }, std::move(help));
  }
  /// An option with its own getter and setter.
  template <class T>
  OptionField<O>& add_access(std::string name, std::function<T(const O&)> get, std::function<void(O&, T)> set,
                             std::string help) {
    OptionField<O> f;
    f.name = std::move(name);
    f.help = std::move(help);
    f.access = OptionAccess<O, T>{std::move(get), std::move(set)};
    fields_.push_back(std::move(f));
    return fields_.back();
  }
  /// Every option of `part`, reached through `sub(o)` (the model's options in each job).
  template <class P, class F>
  void include(const OptionSpec<P>& part, F sub, const std::vector<std::string>& except = {}) {
    for (const OptionField<P>& pf : part.fields()) {
      if (std::find(except.begin(), except.end(), pf.name) != except.end()) continue;
      OptionField<O> f;
      f.name = pf.name;
      f.flag_ = pf.flag_;
      f.help = pf.help;
      f.unit = pf.unit;
      f.fields = pf.fields;
      f.bounds = pf.bounds;
      f.role = pf.role;
      f.required = pf.required;
      f.cli = pf.cli;
      f.python = pf.python;
      f.repeated = pf.repeated;
      f.positional = pf.positional;
      f.max_values = pf.max_values;
      f.split = pf.split;
      f.aliases = pf.aliases;
      f.first = pf.first;
      if (pf.python_default) f.python_default = [d = pf.python_default, sub](O& o) { d(sub(o)); };
      f.access = std::visit(
          [&sub](const auto& a) -> AnyOptionAccess<O> {
            using T = typename std::remove_cvref_t<decltype(a)>::value_type;
            return OptionAccess<O, T>{[a, sub](const O& o) { return a.get(sub(const_cast<O&>(o))); },
                                      [a, sub](O& o, T v) { a.set(sub(o), std::move(v)); }};
          },
          pf.access);
      fields_.push_back(std::move(f));
    }
  }

  const std::deque<OptionField<O>>& fields() const { return fields_; }
  const OptionField<O>* find(const std::string& name) const {
    for (const auto& f : fields_)
      if (f.name == name) return &f;
    return nullptr;
  }
  /// The option `name`, to change what a job says of an included one (its help).
  OptionField<O>& at(const std::string& name) {
    for (auto& f : fields_)
      if (f.name == name) return f;
    throw std::logic_error("OptionSpec::at: no option " + name);
  }

  /// The option that field `field` belongs to (its name, or one of its fields), or null.
  const OptionField<O>* owner(const std::string& field) const {
    for (const auto& f : fields_) {
      if (f.name == field) return &f;
      for (const auto& x : f.fields)
        if (x == field) return &f;
    }
    return nullptr;
  }
  /// `text` with each "{name}" of an option of this spec replaced by `name_of(option)` (a flag, a
  /// keyword); other braces ("s_{k+1}") are left as they are.
  std::string named(const std::string& text, const std::function<std::string(const OptionField<O>&)>& name_of) const {
    return name_fields(text, [&](const std::string& field) {
      const OptionField<O>* f = owner(field);
      return f ? name_of(*f) : std::string("{").append(field).append("}");
    });
  }

  /// Every option's range and choices: OptionError on the first value outside them.
  void check(const O& o) const {
    for (const auto& f : fields_) {
      if (f.bounds.empty()) continue;
      std::visit(
          [&](const auto& a) {
            using T = typename std::remove_cvref_t<decltype(a)>::value_type;
            std::string text;
            if (auto why = detail::BoundsCheck<T>::refusal(f.bounds, a.get(o), text))
              throw OptionError(f.field(), text, *why);
          },
          f.access);
    }
  }

 private:
  std::deque<OptionField<O>> fields_;  // a deque: the reference add() returns stays valid
};

}  // namespace saunter::app
