// The command line: every subcommand's flags as CLI11 parses them, then the values no flag may take
// (cli_common nonsense_value: non-finite numbers, negative seeds, empty paths ...), and the number
// and list parsers the jobs use on flag values. Arguments are the input's NUL-separated fields; the
// parsed command is never run (it would write files and take minutes).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "fuzz_support.hpp"
#include "saunter/util/parse_number.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"saunter"};
  std::string cur;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += static_cast<char>(data[i]);
    }
  }
  args.push_back(cur);
  if (args.size() > 64) return 0;

  for (std::size_t i = 1; i < args.size(); ++i) {
    using saunter::fuzz::expect_refusal_or_success;
    expect_refusal_or_success([&] { (void)saunter::parse_double(args[i], "fuzz"); });
    expect_refusal_or_success([&] { (void)saunter::parse_double_list(args[i], "fuzz"); });
  }

  CLI::App app{"saunter"};
  app.require_subcommand(1);
  const auto commands = saunter::cli::add_commands(app);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::Error&) {
    return 0;  // refused (or --help): main() prints it
  }
  for (const auto& [sub, cmd] : commands)
    if (sub->parsed()) {
      (void)saunter::cli::nonsense_value(*sub);
      std::string typed;
      for (const auto& [field, flag] : cmd.flag_of) typed += saunter::cli::flag_name(*sub, cmd, field);
    }
  return 0;
}
