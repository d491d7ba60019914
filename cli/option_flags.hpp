#pragma once
// A job's options as CLI flags, made from the job's one description (app::OptionSpec): each
// option's flag, help and shown default come from there. The given values are kept as CLI11 parsed
// them and applied to the options struct after parsing (apply), so that a list that does not
// parse is an OptionError of the run, reported like every other bad option.
#include <cmath>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include "saunter/app/option_spec.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter::cli {

namespace detail {

template <class T>
struct is_vector : std::false_type {};
template <class T>
struct is_vector<std::vector<T>> : std::true_type {};

/// The text CLI11 shows as a default ("" when there is none to show); a list's values joined by
/// `sep`, as the flag takes them.
template <class T>
std::string default_text(const T& v, char sep = ',') {
  if constexpr (std::is_same_v<T, bool>) {
    return {};
  } else if constexpr (std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (std::is_arithmetic_v<T>) {
    return CLI::detail::to_string(v);
  } else if constexpr (requires { v.has_value(); }) {
    if constexpr (requires { v->first; }) {
      return v ? CLI::detail::to_string(v->first) + " " + CLI::detail::to_string(v->second) : std::string();
    } else {
      return v ? default_text(*v) : std::string();
    }
  } else {
    std::string s;
    for (const auto& e : v) {
      if (!s.empty()) s += sep;
      s += default_text(e);
    }
    return s;
  }
}

/// A list given as "a,b,c": names, or numbers (whole numbers for an integer list).
template <class E>
std::vector<E> parse_list(const std::string& text, const std::string& field) {
  if constexpr (std::is_same_v<E, std::string>) {
    return split_commas(text);
  } else {
    std::vector<E> out;
    for (double v : parse_double_list(text, field)) {
      if constexpr (std::is_integral_v<E>) {
        if (v != std::floor(v) || std::abs(v) > 9e15)
          throw OptionError(field, text, "must be whole numbers");
        out.push_back(static_cast<E>(v));
      } else {
        out.push_back(v);
      }
    }
    return out;
  }
}

}  // namespace detail

template <class O>
class OptionFlags {
 public:
  /// Registers the flag of every CLI option of `spec` on `app`.
  OptionFlags(CLI::App& app, const app::OptionSpec<O>& spec) {
    const O defaults{};
    for (const auto& f : spec.fields()) {
      if (!f.cli) continue;
      const std::string help = spec.named(f.described(), [](const app::OptionField<O>& g) { return g.cli_label(); });
      std::visit([&](const auto& a) { bind(app, f, help, a, defaults); }, f.access);
      const std::string shown = f.cli_label();
      for (const auto& field : f.fields) flag_of_[field] = shown;
      if (shown != app::flag_for(f.name)) flag_of_[f.name] = shown;
    }
  }

  /// `o` with the value of every flag given on the command line, those applied first (a task)
  /// before the rest.
  void apply(O& o) const {
    for (bool first : {true, false})
      for (std::size_t k = 0; k < appliers_.size(); ++k)
        if (first_[k] == first) appliers_[k](o);
  }
  /// The flags of option-struct fields that are not "--" + the field with '-' for '_'.
  const std::map<std::string, std::string>& flag_of() const { return flag_of_; }

 private:
  template <class T>
  void bind(CLI::App& app, const app::OptionField<O>& f, const std::string& help, const app::OptionAccess<O, T>& a,
            const O& defaults) {
    std::string flag = f.flag();
    for (const auto& alias : f.aliases) flag += "," + app::flag_for(alias);
    const std::string shown = detail::default_text(a.get(defaults), f.repeated && f.split ? f.split : ',');
    CLI::Option* opt = nullptr;
    if constexpr (std::is_same_v<T, bool>) {
      auto v = store<bool>();
      opt = app.add_flag(flag, *v, help);
      appliers_.push_back([opt, v, a](O& o) {
        if (opt->count() > 0) a.set(o, *v);
      });
    } else if constexpr (detail::is_vector<T>::value) {
      using E = typename T::value_type;
      if (f.repeated) {
        auto v = store<T>();
        opt = app.add_option(flag, *v, help);
        if (f.max_values > 0) opt->expected(1, f.max_values);
        if (f.split) opt->delimiter(f.split);
        appliers_.push_back([opt, v, a](O& o) {
          if (opt->count() > 0) a.set(o, *v);
        });
      } else {
        auto v = store<std::string>();
        opt = app.add_option(flag, *v, help);
        const std::string field = f.field();
        appliers_.push_back([opt, v, a, field](O& o) {
          if (opt->count() > 0) a.set(o, detail::parse_list<E>(*v, field));
        });
      }
    } else if constexpr (requires(T t) { t->first; }) {  // a range LO HI
      auto v = store<std::vector<double>>();
      opt = app.add_option(flag, *v, help)->expected(2)->allow_extra_args(false);
      const std::string field = f.field();
      appliers_.push_back([opt, v, a, field](O& o) {
        if (opt->count() == 0) return;
        if (!(std::isfinite((*v)[0]) && std::isfinite((*v)[1])))
          throw OptionError(field, "", "bounds must be finite numbers");
        a.set(o, std::make_pair((*v)[0], (*v)[1]));
      });
    } else {
      // A plain value; an optional one is set only when given.
      using V = std::conditional_t<requires(T t) { t.has_value(); }, typename OptionalValue<T>::type, T>;
      auto v = store<V>();
      opt = app.add_option(flag, *v, help);
      appliers_.push_back([opt, v, a](O& o) {
        if (opt->count() > 0) a.set(o, T(*v));
      });
    }
    if (!shown.empty()) opt->default_str(shown);
    if (f.required) opt->required();
    first_.push_back(f.first);
  }

  template <class T>
  struct OptionalValue {
    using type = T;
  };
  template <class T>
  struct OptionalValue<std::optional<T>> {
    using type = T;
  };

  template <class T>
  std::shared_ptr<T> store() {
    auto p = std::make_shared<T>();
    keep_.push_back(p);
    return p;
  }

  std::vector<std::function<void(O&)>> appliers_;
  std::vector<bool> first_;  // per applier: app::OptionField::first
  std::vector<std::shared_ptr<void>> keep_;
  std::map<std::string, std::string> flag_of_;
};

}  // namespace saunter::cli
