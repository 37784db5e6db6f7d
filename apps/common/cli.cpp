#include "cli.hpp"

#include <omp.h>

#include <cstdio>
#include <cstring>
#include <exception>

#include "tensor/threads.hpp"

#ifndef DG_VERSION
#error "DG_VERSION (the project version from CMake) must be defined"
#endif

namespace dg::cli {

namespace {
std::vector<Subcommand>& registry() {
  static std::vector<Subcommand> r;
  return r;
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
}

// cxxopts says "Argument 'abc' failed to parse" without the option: find the token in argv
// that carried the value ("--opt abc" or "--opt=abc") and name the option.
std::string name_the_option(const std::string& message, int argc, char** argv) {
  const size_t open = message.find("Argument "), fail = message.rfind(" failed to parse");
  if (open == std::string::npos || fail == std::string::npos) return message;
  std::string value = message.substr(open + 9, fail - open - 9);  // with its quotes
  for (const char* quote : {"\xe2\x80\x98", "\xe2\x80\x99", "'"}) replace_all(value, quote, "");
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const size_t eq = a.find('=');
    std::string option;
    if (a.rfind("-", 0) == 0 && eq != std::string::npos && a.substr(eq + 1) == value) option = a.substr(0, eq);
    else if (a == value && i > 1 && argv[i - 1][0] == '-') option = argv[i - 1];
    if (!option.empty()) return option + ": '" + value + "' is not a valid value (see --help)";
  }
  return "'" + value + "' is not a valid value for its option (see --help)";
}
}  // namespace

std::string version_line(const std::string& program) {
  const size_t slash = program.rfind('/');  // argv[0] may be a path
  return (slash == std::string::npos ? program : program.substr(slash + 1)) + " " + DG_VERSION;
}

std::string help_text(cxxopts::Options& opts, const Usage& usage, const std::vector<std::string>& groups) {
  std::string text = groups.empty() ? opts.help() : opts.help(groups);
  replace_all(text, " (default: \"\")", "");
  replace_all(text, "(=)]", "]   ");  // same width: the columns stay aligned
  if (!usage.examples.empty()) {
    text += "\nexample" + std::string(usage.examples.size() > 1 ? "s" : "") + ":\n";
    for (const std::string& e : usage.examples) text += "  " + e + "\n";
  }
  if (!usage.notes.empty()) text += "\n" + usage.notes + (usage.notes.back() == '\n' ? "" : "\n");
  return text;
}

cxxopts::ParseResult parse(cxxopts::Options& opts, int argc, char** argv, const Usage& usage) {
  opts.add_options()("h,help", "show this help")("version", "print the version and exit");
  if (!usage.synopsis.empty()) {
    opts.custom_help(usage.synopsis);
    opts.positional_help("");
  }
  const cxxopts::ParseResult args = parse_options(opts, argc, argv);
  if (args.count("help")) {
    std::fputs(help_text(opts, usage).c_str(), stdout);
    throw Exit{0};
  }
  if (args.count("version")) {
    std::puts(version_line(argv[0]).c_str());
    throw Exit{0};
  }
  if (!args.unmatched().empty()) {
    std::string stray;
    for (const std::string& a : args.unmatched()) stray += (stray.empty() ? "'" : ", '") + a + "'";
    throw UsageError("unexpected argument" + std::string(args.unmatched().size() > 1 ? "s " : " ") + stray +
                     " (see --help)");
  }
  return args;
}

cxxopts::ParseResult parse_options(cxxopts::Options& opts, int argc, char** argv) {
  try {
    return opts.parse(argc, argv);
  } catch (const cxxopts::exceptions::incorrect_argument_type& e) {
    throw UsageError(name_the_option(e.what(), argc, argv));
  } catch (const cxxopts::exceptions::exception& e) {
    throw UsageError(std::string(e.what()) + " (see --help)");
  }
}

int max_threads() { return 4 * omp_get_num_procs(); }

std::vector<std::string> take_set_options(int& argc, char** argv) {
  std::vector<std::string> sets;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set") {
      DG_USAGE_CHECK(i + 1 < argc, "--set needs section.key=value");
      sets.push_back(argv[++i]);
    } else if (a.rfind("--set=", 0) == 0) {
      sets.push_back(a.substr(6));
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  return sets;
}

bool parse_number(const std::string& text, double& value) {
  size_t used = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size() && used > 0;
}

void add_threads_option(cxxopts::Options& opts, const std::string& group, const std::string& default_value,
                        const std::string& help) {
  if (default_value.empty())
    opts.add_options(group)("threads", help.empty() ? "threads (default: DG_THREADS, else all cores)" : help,
                            cxxopts::value<int>(), "N");
  else
    opts.add_options(group)("threads", help.empty() ? "threads (0 = all cores)" : help,
                            cxxopts::value<int>()->default_value(default_value), "N");
}

void add_seed_option(cxxopts::Options& opts, const std::string& help, const std::string& default_value,
                     const std::string& group) {
  opts.add_options(group)("seed", help, cxxopts::value<uint64_t>()->default_value(default_value));
}

void apply_threads_option(const cxxopts::ParseResult& args, const std::string& option) {
  if (!args.count(option)) return;
  const int n = args[option].as<int>();
  DG_USAGE_CHECK(n >= 0, "--", option, " must be >= 0 (0 = all cores), got ", n);
  DG_USAGE_CHECK(n <= max_threads(), "--", option, " ", n, " is more than 4 threads per core on this machine (",
                 omp_get_num_procs(), " cores); use at most ", max_threads(), ", or 0 for all cores");
  set_num_threads(n > 0 ? n : default_num_threads());
}

Register::Register(std::string name, std::string summary, Run run) {
  registry().push_back({std::move(name), std::move(summary), std::move(run)});
}

int dispatch(const std::string& program, const std::string& about, int argc, char** argv) {
  const Subcommand* fallback = nullptr;
  for (const Subcommand& s : registry()) {
    if (s.name.empty()) fallback = &s;
    if (argc >= 2 && !s.name.empty() && s.name == argv[1]) {
      std::string sub_name = program + " " + s.name;
      std::vector<char*> args{sub_name.data()};
      for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
      args.push_back(nullptr);
      return guarded(sub_name, [&] { return s.run(static_cast<int>(args.size()) - 1, args.data()); });
    }
  }
  const bool asked_help = argc >= 2 && (std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0);
  if (argc >= 2 && std::strcmp(argv[1], "--version") == 0) {
    std::puts(version_line(program).c_str());
    return 0;
  }
  if (fallback && !(asked_help && registry().size() > 1)) return guarded(program, [&] { return fallback->run(argc, argv); });
  std::FILE* out = asked_help ? stdout : stderr;
  std::fprintf(out, "%s: %s\n\nusage: %s <command> [options]\n\ncommands:\n", program.c_str(), about.c_str(),
               program.c_str());
  for (const Subcommand& s : registry())
    std::fprintf(out, "  %-12s %s\n", s.name.empty() ? "(default)" : s.name.c_str(), s.summary.c_str());
  std::fprintf(out, "\nRun '%s <command> --help' for a command's options.\n", program.c_str());
  if (asked_help && fallback) {
    // The default command's own options, so `program --help` documents what `program ...` takes.
    std::fprintf(out, "\nThe default command:\n");
    std::fflush(out);
    std::string help = "--help";
    std::vector<char*> args{argv[0], help.data(), nullptr};
    return guarded(program, [&] { return fallback->run(2, args.data()); });
  }
  if (!asked_help && argc >= 2) std::fprintf(stderr, "%s: unknown command '%s'\n", program.c_str(), argv[1]);
  return asked_help ? 0 : kExitUsage;
}

int guarded(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const Exit& e) {
    return e.code;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: usage error: %s\n", program.c_str(), e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return kExitError;
  }
}

}  // namespace dg::cli
