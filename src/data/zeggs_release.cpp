#include "data/zeggs_release.hpp"

#include <cctype>
#include <charconv>
#include <cmath>

#include "data/table_csv.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

std::vector<int64_t> integer_fields(const std::string& text, const std::string& separators, const std::string& where) {
  std::vector<int64_t> out;
  size_t i = 0;
  while (i <= text.size()) {
    size_t j = text.find_first_of(separators, i);
    if (j == std::string::npos) j = text.size();
    // Like Python's int(), surrounding spaces are allowed.
    size_t b = i, e = j;
    while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
    int64_t v = 0;
    auto [p, ec] = std::from_chars(text.data() + b, text.data() + e, v);
    DG_CHECK(ec == std::errc() && p == text.data() + e && e > b, where, ": bad time '", text, "'");
    out.push_back(v);
    i = j + 1;
  }
  return out;
}

// Solves the not-a-knot second-derivative system on the unit grid for every column at once.
// Returns M (n, cols) with S''(i) = M[i].
FeatureMatrix not_a_knot_second_derivatives(const FeatureMatrix& y) {
  const int64_t n = y.rows(), cols = y.cols();
  FeatureMatrix M = FeatureMatrix::Zero(n, cols);
  if (n < 4) return M;
  // Interior equations M[i−1] + 4M[i] + M[i+1] = 6·Δ²y[i] for i = 1…n−2. Not-a-knot at x1 and
  // x_{n−2} (M0 = 2M1 − M2 and M_{n−1} = 2M_{n−2} − M_{n−3}) turns the first and last into
  // 6M1 = 6Δ²y[1] and 6M_{n−2} = 6Δ²y[n−2]: a tridiagonal system in M1…M_{n−2}.
  const int64_t k = n - 2;  // unknowns
  std::vector<double> lower(k, 1.0), diag(k, 4.0), upper(k, 1.0);
  diag[0] = 6.0, upper[0] = 0.0;
  diag[k - 1] = 6.0, lower[k - 1] = 0.0;
  FeatureMatrix rhs(k, cols);
  for (int64_t i = 0; i < k; ++i) rhs.row(i) = 6.0 * (y.row(i + 2) - 2.0 * y.row(i + 1) + y.row(i));
  // Thomas algorithm (the system is diagonally dominant).
  std::vector<double> c(k);
  c[0] = upper[0] / diag[0];
  rhs.row(0) /= diag[0];
  for (int64_t i = 1; i < k; ++i) {
    const double denom = diag[i] - lower[i] * c[i - 1];
    c[i] = upper[i] / denom;
    rhs.row(i) = (rhs.row(i) - lower[i] * rhs.row(i - 1)) / denom;
  }
  for (int64_t i = k - 2; i >= 0; --i) rhs.row(i) -= c[i] * rhs.row(i + 1);
  M.middleRows(1, k) = rhs;
  M.row(0) = 2.0 * M.row(1) - M.row(2);
  M.row(n - 1) = 2.0 * M.row(n - 2) - M.row(n - 3);
  return M;
}

}  // namespace

int64_t timecode_to_sixtieths(const std::string& timecode, int frame_units, const std::string& where) {
  const std::vector<int64_t> f = integer_fields(timecode, ":", where);
  DG_CHECK(f.size() == 4, where, ": timecode '", timecode, "' is not HH:MM:SS:FF");
  return f[0] * 216000 + f[1] * 3600 + f[2] * 60 + f[3] * frame_units;
}

std::vector<ZeggsTake> read_zeggs_info(const std::string& info_csv, int audio_rate) {
  const CsvTable t = read_csv_table(info_csv);
  std::vector<ZeggsTake> takes;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const std::string where = info_csv + ":" + std::to_string(t.line_of_row[r]);
    ZeggsTake take;
    take.line = t.line_of_row[r];
    take.audio_filename = t.cell(r, "audio_filename");
    take.anim_bvh = t.cell(r, "anim_bvh");
    take.style = t.cell(r, "style");
    const std::string v = t.cell(r, "validation");
    DG_CHECK(v == "TRUE" || v == "FALSE" || v == "True" || v == "False", where, ": validation must be TRUE/FALSE, got '", v, "'");
    take.validation = v == "TRUE" || v == "True";
    const int64_t a0 = timecode_to_sixtieths(t.cell(r, "audio_start_time"), 2, where);  // a 30 fps timecode
    const int64_t n0 = timecode_to_sixtieths(t.cell(r, "anim_start_time"), 1, where);
    const int64_t s = timecode_to_sixtieths(t.cell(r, "acting_start_time"), 1, where);
    const int64_t e = timecode_to_sixtieths(t.cell(r, "acting_end_time"), 1, where);
    const double samples_per_unit = double(audio_rate) / 60.0;
    take.audio_start_sample = static_cast<int64_t>(std::nearbyint(double(s - a0) * samples_per_unit));
    take.audio_end_sample = static_cast<int64_t>(std::nearbyint(double(e - a0) * samples_per_unit));
    take.anim_start_frame = s - n0;
    take.anim_end_frame = e - n0;
    DG_CHECK(take.audio_start_sample >= 0 && take.audio_end_sample >= 0 && take.anim_start_frame >= 0 &&
                 take.anim_end_frame >= 0,
             where, ": the acting starts before the audio or the animation (", take.anim_bvh, ")");
    DG_CHECK(take.audio_end_sample > take.audio_start_sample && take.anim_end_frame > take.anim_start_frame, where,
             ": the acting ends before it starts (", take.anim_bvh, ")");
    takes.push_back(std::move(take));
  }
  return takes;
}

std::vector<uint8_t> speaker_mask(const std::string& csv_path, int64_t n_samples, int rate) {
  const CsvTable t = read_csv_table(csv_path);
  std::vector<uint8_t> mask(static_cast<size_t>(n_samples), 0);  // (N,)
  const int per_ms = rate / 1000;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    if (t.cell(r, "#").find('R') == std::string::npos) continue;  // markers, not regions
    const std::string where = csv_path + ":" + std::to_string(t.line_of_row[r]);
    auto sample_of = [&](const std::string& text) {
      const std::vector<int64_t> f = integer_fields(text, ":.", where);
      DG_CHECK(f.size() == 3, where, ": time '", text, "' is not M:SS.mmm");
      return f[0] * 60 * rate + f[1] * rate + f[2] * per_ms;
    };
    const int64_t start = std::max<int64_t>(0, sample_of(t.cell(r, "Start")));
    const int64_t end = std::min<int64_t>(n_samples, sample_of(t.cell(r, "End")));
    for (int64_t i = start; i < end; ++i) mask[i] = 1;
  }
  return mask;
}

int64_t stretched_length(int64_t n, double ratio) { return static_cast<int64_t>(ratio * double(n)); }

std::vector<double> stretch_positions(int64_t n, int64_t m) {
  std::vector<double> x(static_cast<size_t>(std::max<int64_t>(m, 0)));
  if (m == 1) x[0] = 0.0;
  if (m < 2) return x;
  const double stop = double(n - 1), step = stop / double(m - 1);
  for (int64_t i = 0; i < m; ++i) x[i] = double(i) * step;
  x[m - 1] = stop;  // numpy sets the end point exactly
  return x;
}

FeatureMatrix cubic_resample_not_a_knot(const FeatureMatrix& y, int64_t m) {
  const int64_t n = y.rows();
  DG_CHECK(n >= 2, "cubic resampling needs at least 2 samples, got ", n);
  const std::vector<double> x = stretch_positions(n, m);
  FeatureMatrix out(m, y.cols());  // (m, cols)
  if (n == 3) {  // not-a-knot with three points: the interpolating parabola
    for (int64_t i = 0; i < m; ++i) {
      const double t = x[i];
      out.row(i) = 0.5 * (t - 1) * (t - 2) * y.row(0) - t * (t - 2) * y.row(1) + 0.5 * t * (t - 1) * y.row(2);
    }
    return out;
  }
  const FeatureMatrix M = not_a_knot_second_derivatives(y);  // zero for n = 2: linear
  for (int64_t i = 0; i < m; ++i) {
    const int64_t k = std::min<int64_t>(static_cast<int64_t>(std::floor(x[i])), n - 2);
    const double a = x[i] - double(k), b = 1.0 - a;
    out.row(i) = b * y.row(k) + a * y.row(k + 1) + ((b * b * b - b) * M.row(k) + (a * a * a - a) * M.row(k + 1)) / 6.0;
  }
  return out;
}

std::vector<float> cubic_resample_not_a_knot(const std::vector<float>& samples, int64_t m) {
  FeatureMatrix y(static_cast<int64_t>(samples.size()), 1);
  for (size_t i = 0; i < samples.size(); ++i) y(i, 0) = samples[i];
  const FeatureMatrix r = cubic_resample_not_a_knot(y, m);
  std::vector<float> out(static_cast<size_t>(m));
  for (int64_t i = 0; i < m; ++i) out[i] = static_cast<float>(r(i, 0));
  return out;
}

FeatureMatrix stretch_quaternions(const FeatureMatrix& quats, int64_t m) {
  DG_CHECK(quats.cols() % 4 == 0, "stretch_quaternions: expected joints·4 columns, got ", quats.cols());
  FeatureMatrix q = quats;  // (F, J·4)
  const int64_t joints = q.cols() / 4;
  for (int64_t t = 1; t < q.rows(); ++t)
    for (int64_t j = 0; j < joints; ++j)
      if (q.block(t, 4 * j, 1, 4).cwiseProduct(q.block(t - 1, 4 * j, 1, 4)).sum() < 0) q.block(t, 4 * j, 1, 4) *= -1.0;
  FeatureMatrix out = cubic_resample_not_a_knot(q, m);  // (m, J·4)
  for (int64_t t = 0; t < m; ++t)
    for (int64_t j = 0; j < joints; ++j) {
      auto b = out.block(t, 4 * j, 1, 4);
      b /= b.norm();
    }
  return out;
}

Motion trim_motion(const Motion& motion, int64_t begin, int64_t end, const std::string& what) {
  DG_CHECK(begin >= 0 && begin < end && end <= motion.frames, what, ": frames [", begin, ", ", end,
           ") are outside the motion's ", motion.frames, " frames");
  Motion out;
  out.skeleton = motion.skeleton;
  out.frame_time = motion.frame_time;
  out.frames = end - begin;
  const int64_t J = motion.joints();
  out.rotations.assign(motion.rotations.begin() + begin * J, motion.rotations.begin() + end * J);
  out.positions.assign(motion.positions.begin() + begin * J, motion.positions.begin() + end * J);
  return out;
}

Motion stretch_motion(const Motion& motion, int64_t m) {
  const int64_t F = motion.frames, J = motion.joints();
  FeatureMatrix pos(F, 3 * J), rot(F, 4 * J);  // (F, J·3), (F, J·4)
  for (int64_t t = 0; t < F; ++t)
    for (int64_t j = 0; j < J; ++j) {
      const Vec3& p = motion.pos(t, j);
      const Quat& q = motion.rot(t, j);
      pos.block(t, 3 * j, 1, 3) << p.x(), p.y(), p.z();
      rot.block(t, 4 * j, 1, 4) << q.w, q.x, q.y, q.z;
    }
  const FeatureMatrix p2 = cubic_resample_not_a_knot(pos, m), r2 = stretch_quaternions(rot, m);
  Motion out;
  out.skeleton = motion.skeleton;
  out.frame_time = motion.frame_time;
  out.resize(m);
  for (int64_t t = 0; t < m; ++t)
    for (int64_t j = 0; j < J; ++j) {
      out.pos(t, j) = Vec3(p2(t, 3 * j), p2(t, 3 * j + 1), p2(t, 3 * j + 2));
      out.rot(t, j) = Quat{r2(t, 4 * j), r2(t, 4 * j + 1), r2(t, 4 * j + 2), r2(t, 4 * j + 3)};
    }
  return out;
}

void centre_motion(Motion& motion) {
  if (motion.frames == 0) return;
  const Vec3 offset(motion.pos(0, 0).x(), 0.0, motion.pos(0, 0).z());
  const Quat r0 = motion.rot(0, 0);
  Quat yaw{r0.w, 0.0, r0.y, 0.0};
  // A root rotated by 180° about a horizontal axis has no yaw part to remove.
  if (norm(yaw) < 1e-12) return;
  const Quat undo = conjugate(normalized(yaw));
  for (int64_t t = 0; t < motion.frames; ++t) {
    motion.pos(t, 0) = rotate(undo, motion.pos(t, 0) - offset);
    motion.rot(t, 0) = undo * motion.rot(t, 0);
  }
}

DG_NAMESPACE_END
