// What every program shares: subcommands registered by the files that implement them, option
// parsing with --help/--version, and one place that turns errors into messages and exit codes.
//
// Exit codes (the same in every program, documented in README.md):
//   0    success
//   1    the work failed: a bad or missing input file, a failing job, a full disk, ...
//   2    a usage error: unknown option, a value that does not parse or is out of range, a
//        missing or stray argument. Nothing was read or written.
//   130  stopped by Ctrl-C / SIGTERM (dg-train saves a checkpoint first)
#pragma once
#include <cxxopts.hpp>

#include <functional>
#include <string>
#include <vector>

#include "tensor/error.hpp"

namespace dg::cli {

constexpr int kExitError = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInterrupted = 130;

// A mistake on the command line; guarded() exits with kExitUsage.
class UsageError : public Error {
 public:
  using Error::Error;
};

// Thrown after --help or --version have been printed; guarded() returns `code`.
struct Exit {
  int code = 0;
};

// "dg-train 0.1"
std::string version_line(const std::string& program);

// What --help prints besides the options.
struct Usage {
  std::string synopsis;               // "CONFIG.yaml [--set section.key=value ...]" (after the program name)
  std::vector<std::string> examples;  // whole command lines
  std::string notes;                  // paragraphs after the options; may be empty
};

// Parses argv with `opts`, adding -h/--help and --version (so programs do not declare them).
// --help prints help_text() and --version version_line(), then both throw Exit{0}. An unknown
// option, a value that does not parse (the message names the option), a missing value or a
// positional argument no option takes throws UsageError.
cxxopts::ParseResult parse(cxxopts::Options& opts, int argc, char** argv, const Usage& usage);
// Only the parse, for subcommands that declare their own --help: what cxxopts refuses (a value
// that does not parse, named with its option; an unknown option) throws UsageError.
cxxopts::ParseResult parse_options(cxxopts::Options& opts, int argc, char** argv);

// The option list without cxxopts' artefacts (`[=arg(=)]`, `(default: "")`), then the examples
// and the notes. `groups` empty = every group.
std::string help_text(cxxopts::Options& opts, const Usage& usage, const std::vector<std::string>& groups = {});

// Declares --threads N in `group`, read back by apply_threads_option: the one name and help
// text of the option. `default_value` "" leaves it unset (DG_THREADS, else every core); the
// benchmarks fix theirs ("2") so that runs on different machines compare. `help` replaces the
// help text where an unset option means something else (dg-train: the configuration's threads).
void add_threads_option(cxxopts::Options& opts, const std::string& group = "", const std::string& default_value = "",
                        const std::string& help = "");
// Declares --seed S (an unsigned 64-bit integer, so every program parses and names a bad one
// alike); what it seeds differs from program to program, so the caller says it in `help`.
void add_seed_option(cxxopts::Options& opts, const std::string& help, const std::string& default_value,
                     const std::string& group = "");
// --threads N, checked: 0 = the default (DG_THREADS, else every core); more than 4 threads per
// core only slows the work down and is refused. Applied to the thread team when present.
void apply_threads_option(const cxxopts::ParseResult& args, const std::string& option = "threads");
// The largest --threads accepted on this machine.
int max_threads();

// Takes every `--set section.key=value` (and `--set=...`) out of argv and returns the values in
// order; argc shrinks to what is left. Done before cxxopts sees argv, since cxxopts would
// split list values such as model.styles=[A,B] at the comma. "--set" without a value is a
// usage error.
std::vector<std::string> take_set_options(int& argc, char** argv);

// `text` as a number if all of it is one ("0.9", "1e-3"), for list options and CSV fields.
bool parse_number(const std::string& text, double& value);

using Run = std::function<int(int argc, char** argv)>;

struct Subcommand {
  std::string name;     // "features"; "" is the default subcommand
  std::string summary;  // one line for --help
  Run run;
};

// Each subcommand file defines one static Register object.
struct Register {
  Register(std::string name, std::string summary, Run run);
};

// Runs argv[1]'s subcommand with argv shifted by one (so its argv[0] is "program name"),
// or the default subcommand with argv unchanged when argv[1] names none.
int dispatch(const std::string& program, const std::string& about, int argc, char** argv);

// Calls body() and maps exceptions to exit codes: Exit -> its code, UsageError -> message and
// kExitUsage, any other error -> message and kExitError.
int guarded(const std::string& program, const std::function<int()>& body);

}  // namespace dg::cli

// DG_USAGE_CHECK(cond, "message parts", ...) throws dg::cli::UsageError (exit code 2).
#define DG_USAGE_CHECK(cond, ...)                                                          \
  do {                                                                                     \
    if (!(cond)) throw ::dg::cli::UsageError(::dg::detail::concat(__VA_ARGS__));           \
  } while (0)
