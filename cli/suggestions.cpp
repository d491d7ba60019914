#include "suggestions.hpp"

#include <algorithm>

namespace saunter::cli {
namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

std::vector<std::string> flag_names(const CLI::App& sub) {
  std::vector<std::string> out;
  for (const CLI::Option* o : sub.get_options())
    for (const std::string& n : o->get_lnames()) out.push_back("--" + n);
  return out;
}

}  // namespace

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) best = c, best_d = d;
  }
  return best;
}

std::string parse_error_message(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  const CLI::App* sub = nullptr;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
    if (s->parsed()) sub = s;
  if (!sub) {
    std::vector<std::string> names;
    for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(s->get_name());
    if (argc > 1 && argv[1][0] != '-') {
      const std::string given = argv[1];
      const std::string m = closest(given, names);
      return "unknown command '" + given + "'" + (m.empty() ? "" : "; did you mean '" + m + "'?") +
             " (saunter --help lists them)";
    }
    return e.what();
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    for (const std::string& extra : sub->remaining())
      if (extra.rfind("--", 0) == 0) {
        const std::string flag = extra.substr(0, extra.find('='));
        const std::string m = closest(flag, flag_names(*sub));
        return "unknown flag " + flag + " for '" + sub->get_name() + "'" + (m.empty() ? "" : "; did you mean " + m + "?");
      }
  }
  return e.what();
}

}  // namespace saunter::cli
