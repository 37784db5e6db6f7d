// The progress display, the JSON-lines log and the stop signal of long-running programs.
#include <catch2/catch.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "jsonl.hpp"
#include "progress.hpp"
#include "stop_signal.hpp"

using namespace dg;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {
std::string read_all(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  return s;
}
std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
}  // namespace

TEST_CASE("progress: durations and bars", "[progress]") {
  CHECK(format_duration(42.4) == "42s");
  CHECK(format_duration(185) == "3m05s");
  CHECK(format_duration(7620) == "2h07m");
  CHECK(format_duration(-1) == "?");
  CHECK(render_bar(5, 10, 10) == "[#####.....]");
  CHECK(render_bar(20, 10, 4) == "[####]");
}

TEST_CASE("progress: plain lines every N items when not on a terminal", "[progress]") {
  std::FILE* f = std::tmpfile();
  {
    Progress p("train", 10, 0, 4, f);
    p.set_tty(false);
    for (int i = 1; i <= 10; ++i) p.update(i, "loss 0.5");
    p.message("validation loss 0.4");
    p.finish();
  }
  const std::string out = read_all(f);
  std::fclose(f);
  CHECK_THAT(out, Contains("train  4/10  loss 0.5") && Contains(" 8/10") && Contains("10/10") && Contains("ETA"));
  CHECK(out.find(" 3/10") == std::string::npos);
  CHECK(out.find('\r') == std::string::npos);
  CHECK_THAT(out, Contains("validation loss 0.4\n"));
}

TEST_CASE("progress: a redrawn bar on a terminal", "[progress]") {
  std::FILE* f = std::tmpfile();
  {
    Progress p("train", 3, 0, 100, f);
    p.set_tty(true);
    p.update(1, "loss 1");
    p.message("checkpoint");
    p.update(3, "loss 0.5");
    p.finish();
  }
  const std::string out = read_all(f);
  std::fclose(f);
  CHECK_THAT(out, Contains("\rtrain [########................] 1/3  loss 1"));
  CHECK_THAT(out, Contains("checkpoint\n"));
  CHECK_THAT(out, Contains("[########################] 3/3  loss 0.5"));
  CHECK(out.back() == '\n');
}

TEST_CASE("jsonl: records, escaping, and resuming keeps steps up to the checkpoint", "[progress]") {
  CHECK(JsonRecord().add("step", 3).add("loss", 0.25).add("name", std::string("a\"b")).str() ==
        R"({"step": 3, "loss": 0.25, "name": "a\"b"})");
  CHECK(JsonRecord().add("v", std::nan("")).str() == R"({"v": null})");
  const fs::path dir = fs::path(DG_BINARY_DIR) / "test_tmp";
  fs::create_directories(dir);
  const std::string path = (dir / "log.jsonl").string();
  {
    JsonlLog log(path);
    for (int s = 1; s <= 5; ++s) log.write(JsonRecord().add("step", s).add("loss", 1.0 / s));
  }
  CHECK(lines_of(path).size() == 5);
  {
    JsonlLog log(path, 3);  // the checkpoint was at step 3: steps 4 and 5 are redone
    log.write(JsonRecord().add("step", 4).add("loss", 9.0));
  }
  const auto lines = lines_of(path);
  REQUIRE(lines.size() == 4);
  CHECK(lines[2] == R"({"step": 3, "loss": 0.3333333333333333})");
  CHECK(lines[3] == R"({"step": 4, "loss": 9})");
  {
    JsonlLog fresh(path);  // a new run starts a new log
  }
  CHECK(lines_of(path).empty());
}

TEST_CASE("stop signal: SIGINT and SIGTERM set the flag instead of killing", "[progress]") {
  StopSignal stop;
  CHECK_FALSE(stop.requested());
  std::raise(SIGTERM);
  CHECK(stop.requested());
  CHECK(stop.signal_number() == SIGTERM);
  stop.reset();
  CHECK_FALSE(stop.requested());
  std::raise(SIGINT);
  CHECK(stop.signal_number() == SIGINT);
  stop.reset();
  CHECK_THROWS_WITH(StopSignal(), Contains("only one"));
}
