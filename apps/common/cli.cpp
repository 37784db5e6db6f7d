#include "cli.hpp"

#include <cstdio>
#include <exception>

namespace dg::cli {

namespace {
std::vector<Subcommand>& registry() {
  static std::vector<Subcommand> r;
  return r;
}
}  // namespace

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
  const bool asked_help = argc >= 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help");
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
  return asked_help ? 0 : 2;
}

int guarded(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return 1;
  }
}

}  // namespace dg::cli
