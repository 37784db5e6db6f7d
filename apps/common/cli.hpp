// What every program shares: subcommands registered by the files that implement them, and one
// place that turns a dg::Error into "program: message" and a non-zero exit.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace dg::cli {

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

// Calls body() and maps exceptions to exit codes: dg::Error and parse errors -> message, 1.
int guarded(const std::string& program, const std::function<int()>& body);

}  // namespace dg::cli
