#include "uvswarm/uvdar/camera_model.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::uvdar {

namespace {

using world::InputError;

// Polynomials longer than this are not OCamCalib fits (its tools stop far below).
constexpr int kMaxCoefficients = 64;

struct Token {
  std::string_view text;
  int col;  // 1-based column of the first character.
};

struct DataLine {
  int line;  // 1-based line number.
  std::vector<Token> tokens;
};

// Splits the text into the lines that carry data, each cut into whitespace-separated tokens.
// The strings are kept alive by `storage`.
std::vector<DataLine> data_lines(std::vector<std::string>& storage) {
  std::vector<DataLine> out;
  for (std::size_t i = 0; i < storage.size(); ++i) {
    std::string_view s = storage[i];
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);  // CRLF files.
    DataLine dl{static_cast<int>(i) + 1, {}};
    std::size_t pos = 0;
    while (true) {
      pos = s.find_first_not_of(" \t", pos);
      if (pos == std::string_view::npos) break;
      const std::size_t end = std::min(s.find_first_of(" \t", pos), s.size());
      dl.tokens.push_back({s.substr(pos, end - pos), static_cast<int>(pos) + 1});
      pos = end;
    }
    // Blank lines and comment lines carry nothing.
    if (dl.tokens.empty() || dl.tokens.front().text.front() == '#') continue;
    out.push_back(std::move(dl));
  }
  return out;
}

class Parser {
 public:
  Parser(std::string path, std::vector<DataLine> lines, int eof_line)
      : path_(std::move(path)), lines_(std::move(lines)), eof_line_(eof_line) {}

  [[noreturn]] void fail(int line, int col, const std::string& message) const {
    throw InputError(path_ + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " + message);
  }
  [[noreturn]] void fail(const DataLine& l, const Token& t, const std::string& message) const {
    fail(l.line, t.col, message);
  }

  // The next data line, which must be the section `what` (described by `format`).
  const DataLine& next(const std::string& what, const std::string& format) {
    if (next_ >= lines_.size())
      fail(eof_line_, 1, "the file ends before the " + what + " line (\"" + format + "\")");
    return lines_[next_++];
  }

  // After the last section: nothing may follow.
  void finish() const {
    if (next_ < lines_.size()) {
      const DataLine& l = lines_[next_];
      fail(l, l.tokens.front(), "unexpected line after the image size; an OCamCalib file ends with \"height width\"");
    }
  }

  double number(const DataLine& l, const Token& t, const std::string& what) const {
    std::string_view s = t.text;
    if (s.size() > 1 && s.front() == '+' && s[1] != '-') s.remove_prefix(1);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
      fail(l, t, "expected a number for " + what + ", got '" + std::string(t.text) + "'");
    return v;
  }

  int whole(const DataLine& l, const Token& t, const std::string& what, int min, int max) const {
    int v = 0;
    const auto [end, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
    if (ec != std::errc() || end != t.text.data() + t.text.size() || v < min || v > max)
      fail(l, t, "expected " + what + " as a whole number in [" + std::to_string(min) + ", " + std::to_string(max) +
                     "], got '" + std::string(t.text) + "'");
    return v;
  }

  // A line "N a0 .. aN-1".
  std::vector<double> polynomial(const std::string& name, const std::string& format) {
    const DataLine& l = next(name, format);
    last_ = &l;
    const Token& count_token = l.tokens.front();
    const int n = whole(l, count_token, "the number of " + name + " coefficients", 1, kMaxCoefficients);
    const int have = static_cast<int>(l.tokens.size()) - 1;
    if (have < n)
      fail(l, count_token, "the " + name + " line declares " + std::to_string(n) + " coefficients but has " +
                               std::to_string(have));
    if (have > n)
      fail(l, l.tokens[static_cast<std::size_t>(n) + 1],
           "the " + name + " line declares " + std::to_string(n) + " coefficients but has " + std::to_string(have));
    std::vector<double> out;
    for (int i = 0; i < n; ++i)
      out.push_back(number(l, l.tokens[static_cast<std::size_t>(i) + 1], name + "[" + std::to_string(i) + "]"));
    return out;
  }

  // A line of exactly `names.size()` values.
  const DataLine& fixed(const std::string& what, const std::vector<std::string>& names) {
    std::string format;
    for (const auto& n : names) format += (format.empty() ? "" : " ") + n;
    const DataLine& l = next(what, format);
    if (l.tokens.size() != names.size()) {
      const Token& at = l.tokens.size() > names.size() ? l.tokens[names.size()] : l.tokens.front();
      fail(l, at, "the " + what + " line needs " + std::to_string(names.size()) + " numbers (\"" + format +
                      "\"), got " + std::to_string(l.tokens.size()));
    }
    return l;
  }

  // The line most recently returned by polynomial().
  const DataLine& last_polynomial_line() const { return *last_; }

 private:
  std::string path_;
  std::vector<DataLine> lines_;
  int eof_line_;
  std::size_t next_ = 0;
  const DataLine* last_ = nullptr;
};

// Horner evaluation of sum p[i] x^i.
double polyval(const std::vector<double>& p, double x) {
  double y = 0.0;
  for (auto it = p.rbegin(); it != p.rend(); ++it) y = y * x + *it;
  return y;
}

}  // namespace

OcamModel load_ocam_model(const std::string& path) {
  // Read the whole file.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ":1:1: cannot read the file: it is a directory");
  std::ifstream in(path);
  if (!in) throw InputError(path + ":1:1: cannot open the file");
  std::vector<std::string> text;
  for (std::string s; std::getline(in, s);) text.push_back(std::move(s));
  Parser p(path, data_lines(text), static_cast<int>(text.size()) + 1);

  // The five sections, in the order OCamCalib writes them.
  OcamModel m;
  m.ss = p.polynomial("ss", "N ss[0] .. ss[N-1]");
  // Our frame C relies on OCamCalib's usual sign: rays into the scene have z_O < 0.
  if (!(m.ss[0] < 0.0)) {
    const DataLine& l = p.last_polynomial_line();
    p.fail(l, l.tokens[1], "ss[0] must be negative (rays into the scene have z < 0 in OCamCalib's frame), got '" +
                               std::string(l.tokens[1].text) + "'");
  }
  m.invpol = p.polynomial("invpol", "M invpol[0] .. invpol[M-1]");
  {
    const DataLine& l = p.fixed("centre", {"xc(row)", "yc(column)"});
    m.xc_row_px = p.number(l, l.tokens[0], "the centre row xc");
    m.yc_col_px = p.number(l, l.tokens[1], "the centre column yc");
  }
  {
    const DataLine& l = p.fixed("affine", {"c", "d", "e"});
    m.c = p.number(l, l.tokens[0], "the affine parameter c");
    m.d = p.number(l, l.tokens[1], "the affine parameter d");
    m.e = p.number(l, l.tokens[2], "the affine parameter e");
    if (std::abs(m.c - m.d * m.e) < 1e-9) p.fail(l, l.tokens[0], "the affine matrix [c d; e 1] is singular (c - d e = 0)");
  }
  {
    const DataLine& l = p.fixed("image size", {"height", "width"});
    m.height_px = p.whole(l, l.tokens[0], "the image height", 1, 1 << 16);
    m.width_px = p.whole(l, l.tokens[1], "the image width", 1, 1 << 16);
  }
  p.finish();
  return m;
}

const OcamModel& default_camera() {
  // calib_results_bf_uv_fe.txt (CTU-MRS uvdar_core), copied number for number.
  static const OcamModel model{
      .ss = {-2.595395e+02, 0, 1.626945e-03, -2.328091e-06, 6.601777e-09},
      .invpol = {388.557547, 220.910537, -10.127377, 31.174444, 16.299989, 0.874110, 31.882430, 44.770601,
                 21.586002, 3.593416},
      .xc_row_px = 229.581672,
      .yc_col_px = 364.430465,
      .c = 1.000314,
      .d = -0.000012,
      .e = -0.000158,
      .height_px = 480,
      .width_px = 752,
  };
  return model;
}

Vec3 cam2world(const OcamModel& m, double row_px, double col_px) {
  // Undo the centre and the affine transform: [u; v] = [c d; e 1]^-1 [row - xc; col - yc].
  const double dr = row_px - m.xc_row_px, dc = col_px - m.yc_col_px;
  const double inv_det = 1.0 / (m.c - m.d * m.e);
  const double u = inv_det * (dr - m.d * dc);
  const double v = inv_det * (-m.e * dr + m.c * dc);
  // The ss polynomial at the sensor radius gives the third coordinate; normalize.
  const double w = polyval(m.ss, std::hypot(u, v));
  return Vec3(u, v, w).normalized();
}

Pixel world2cam(const OcamModel& m, const Vec3& ray_O) {
  const double norm = std::hypot(ray_O.x(), ray_O.y());
  if (norm == 0.0) return {m.xc_row_px, m.yc_col_px};
  // Elevation of the ray above the sensor plane, then the fitted inverse gives the radius.
  const double theta = std::atan(ray_O.z() / norm);
  const double rho = polyval(m.invpol, theta);
  const double u = ray_O.x() / norm * rho, v = ray_O.y() / norm * rho;
  // Affine transform and centre.
  return {m.c * u + m.d * v + m.xc_row_px, m.e * u + v + m.yc_col_px};
}

Mat3 R_CO() {
  Mat3 r;
  r << 0, 1, 0,  //
      1, 0, 0,   //
      0, 0, -1;
  return r;
}

Vec3 ray_C(const OcamModel& model, double row_px, double col_px) {
  const Vec3 o = cam2world(model, row_px, col_px);
  return {o.y(), o.x(), -o.z()};  // R_CO * o
}

Pixel project_C(const OcamModel& model, const Vec3& ray_C) {
  return world2cam(model, Vec3(ray_C.y(), ray_C.x(), -ray_C.z()));  // R_CO^T * ray_C = R_CO * ray_C
}

}  // namespace uvswarm::uvdar
