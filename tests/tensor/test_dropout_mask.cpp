// Dropout masks (tensor/dropout_mask.hpp): every kernel variant (tensor/cpu_isa.hpp) fills
// exactly what the scalar reference keep(i) — tensor/rng.cpp's philox4x32 — says, so training
// runs stay bit for bit the same on any CPU and at any thread count.
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

#include "tensor/activations.hpp"
#include "tensor/cpu_isa.hpp"
#include "tensor/dropout_mask.hpp"
#include "tensor/threads.hpp"

using namespace dg;

namespace {
// The number of elements of out[0..n) that differ from the reference for elements begin + k.
int64_t mismatches(const DropoutMask& m, int64_t begin, int64_t n, const std::vector<real>& out) {
  int64_t bad = 0;
  for (int64_t k = 0; k < n; ++k) bad += out[k] != (m.keep(begin + k) ? m.scale : real(0));
  return bad;
}
}  // namespace

TEST_CASE("dropout mask: every variant equals keep(i) at odd offsets, lengths, p values and batch shares") {
  struct Range {
    int64_t begin, n;
  };
  // Inside one 64-element chunk, across chunk edges, whole chunks, past fill's 1024-element pass.
  const Range ranges[] = {{0, 1}, {1, 63}, {3, 64}, {64, 64}, {63, 130}, {5, 1000}, {1021, 2100}, {0, 4097}, {77, 7921}};
  for (Isa isa : available_isas()) {
    for (double p : {0.1, 0.5, 0.93, 1e-6}) {
      for (int share : {0, 1, 2}) {
        Generator g(static_cast<uint64_t>(17 + 1000 * p));
        if (share) g.set_batch_share({share == 1 ? 3 : 5, 2});  // samples [3, 5) or [5, 7) of a batch
        const DropoutMask m = DropoutMask::draw(g, p, true, 2 * 8000);
        REQUIRE(m.active);
        for (const Range& r : ranges) {
          INFO(isa_name(isa) << " p " << p << " share " << share << " begin " << r.begin << " n " << r.n);
          std::vector<real> out(static_cast<size_t>(r.n), real(-7));
          m.fill(r.begin, r.n, out.data(), isa);
          REQUIRE(mismatches(m, r.begin, r.n, out) == 0);
        }
      }
    }
  }
}

TEST_CASE("dropout mask: counters whose low 32-bit word wraps inside a chunk") {
  Generator g(5);
  DropoutMask m = DropoutMask::draw(g, 0.3, true);
  m.first = 4 * ((int64_t{1} << 32) - 5) - 6;  // Philox call 2³² − 5 and on: the carry into the high word
  for (Isa isa : available_isas()) {
    INFO(isa_name(isa));
    std::vector<real> out(301);
    m.fill(1, 301, out.data(), isa);
    REQUIRE(mismatches(m, 1, 301, out) == 0);
  }
}

TEST_CASE("dropout mask: variants agree with each other and keep the rate, inactive masks keep all") {
  Generator g(9);
  const DropoutMask m = DropoutMask::draw(g, 0.25, true);
  const int64_t n = 50000;
  std::vector<real> ref(n);
  m.fill(11, n, ref.data(), Isa::Generic);
  int64_t kept = 0;
  for (real v : ref) kept += v != 0;
  CHECK(kept == Approx(0.75 * n).margin(0.01 * n));
  for (Isa isa : available_isas()) {
    std::vector<real> out(n);
    m.fill(11, n, out.data(), isa);
    CHECK(out == ref);
  }
  const DropoutMask off = DropoutMask::draw(g, 0.25, false);
  std::vector<real> ones(70, real(0));
  off.fill(3, 70, ones.data(), active_isa());
  CHECK(ones == std::vector<real>(70, real(1)));
}

TEST_CASE("dropout mask: a threaded kernel drops the same elements at 1 and 2 threads") {
  Generator g(21);
  const DropoutMask m = DropoutMask::draw(g, 0.1, true);
  const int64_t n = 64 * 1024 + 37;  // (n,) GELU input, several of gelu_forward's blocks per thread
  std::vector<real> x(n, real(1)), y1(n), y2(n);
  const int saved = num_threads();
  set_num_threads(1);
  gelu_forward(x.data(), y1.data(), n, m);
  set_num_threads(2);
  gelu_forward(x.data(), y2.data(), n, m);
  set_num_threads(saved);
  CHECK(y1 == y2);
  int64_t bad = 0;
  for (int64_t i = 0; i < n; ++i) bad += (y1[i] != 0) != m.keep(i);
  CHECK(bad == 0);
}

TEST_CASE("cpu isa: names parse back, the active variant is available, a bad name is an error") {
  for (Isa isa : {Isa::Generic, Isa::AVX2, Isa::AVX512}) CHECK(parse_isa(isa_name(isa), "x") == isa);
  CHECK(isa_available(Isa::Generic));
  CHECK(isa_available(active_isa()));
  CHECK(available_isas().front() == Isa::Generic);
  CHECK_THROWS_WITH(parse_isa("sse9", "DG_FORCE_ISA"), Catch::Contains("DG_FORCE_ISA") && Catch::Contains("sse9"));
}
