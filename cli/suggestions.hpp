#pragma once
// "did you mean ...?" for a mistyped subcommand or flag.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace saunter::cli {

/// The candidate closest to `word` by edit distance, if it is close enough to be a typo ("" if none).
std::string closest(const std::string& word, const std::vector<std::string>& candidates);

/// A one-line message for a parse error of `app` (argv as given), with a suggestion where a
/// subcommand or flag looks mistyped; the parse error's own text otherwise.
std::string parse_error_message(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv);

}  // namespace saunter::cli
