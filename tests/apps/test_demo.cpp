// The engine demo (the README's main job until the trainer lands) must show learning.
#include <catch2/catch.hpp>
#include <regex>

#include "run_program.hpp"

TEST_CASE("dg-demo: the tiny network's loss falls") {
  const auto r = dgtest::run_program("dg-demo", "--steps 200 --seed 3");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::smatch m;
  REQUIRE(std::regex_search(r.output, m, std::regex("loss fell from ([0-9.]+) to ([0-9.]+)")));
  const double first = std::stod(m[1]), last = std::stod(m[2]);
  CHECK(first > 0.1);
  CHECK(last < 0.1 * first);
}

TEST_CASE("dg-demo: bad flags are reported with a non-zero exit") {
  const auto r = dgtest::run_program("dg-demo", "--steps notanumber");
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("dg-demo") != std::string::npos);
}
