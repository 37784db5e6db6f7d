#include "data/word_timings.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  DG_CHECK(in, "cannot open '", path, "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void append_utf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += char(cp);
  } else if (cp < 0x800) {
    out += char(0xC0 | (cp >> 6)), out += char(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += char(0xE0 | (cp >> 12)), out += char(0x80 | ((cp >> 6) & 0x3F)), out += char(0x80 | (cp & 0x3F));
  } else {
    out += char(0xF0 | (cp >> 18)), out += char(0x80 | ((cp >> 12) & 0x3F));
    out += char(0x80 | ((cp >> 6) & 0x3F)), out += char(0x80 | (cp & 0x3F));
  }
}

// Praat writes UTF-16 (with a byte-order mark) when a label is not ASCII.
std::string to_utf8(const std::string& raw) {
  const auto* b = reinterpret_cast<const unsigned char*>(raw.data());
  if (raw.size() >= 3 && b[0] == 0xEF && b[1] == 0xBB && b[2] == 0xBF) return raw.substr(3);
  if (raw.size() < 2 || !((b[0] == 0xFF && b[1] == 0xFE) || (b[0] == 0xFE && b[1] == 0xFF))) return raw;
  const bool little = b[0] == 0xFF;
  std::string out;
  for (size_t i = 2; i + 1 < raw.size(); i += 2) {
    uint32_t u = little ? (b[i] | (b[i + 1] << 8)) : ((b[i] << 8) | b[i + 1]);
    if (u >= 0xD800 && u < 0xDC00 && i + 3 < raw.size()) {
      const uint32_t lo = little ? (b[i + 2] | (b[i + 3] << 8)) : ((b[i + 2] << 8) | b[i + 3]);
      u = 0x10000 + ((u - 0xD800) << 10) + (lo - 0xDC00);
      i += 2;
    }
    append_utf8(out, u);
  }
  return out;
}

// Praat's text formats reduced to their values: numbers, "strings" ("" escapes a quote) and
// <flags>. Labels of the long format (xmin =, item [1]:, intervals: size =) are skipped.
struct Token {
  enum Kind { Number, String, Flag } kind;
  double number = 0;
  std::string text;
  int line = 0;
};

std::vector<Token> praat_tokens(const std::string& s, const std::string& path) {
  std::vector<Token> out;
  int line = 1;
  size_t i = 0;
  auto is_number_start = [&](size_t k) {
    if (k >= s.size()) return false;
    if (std::isdigit(static_cast<unsigned char>(s[k]))) return true;
    return (s[k] == '-' || s[k] == '+' || s[k] == '.') && k + 1 < s.size() &&
           (std::isdigit(static_cast<unsigned char>(s[k + 1])) || s[k + 1] == '.');
  };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line, ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '!') {  // comment to the end of the line
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (c == '"') {
      Token t{Token::String, 0, "", line};
      ++i;
      for (;;) {
        DG_CHECK(i < s.size(), path, ":", t.line, ": unterminated string");
        if (s[i] == '"') {
          if (i + 1 < s.size() && s[i + 1] == '"') {
            t.text += '"', i += 2;
            continue;
          }
          ++i;
          break;
        }
        if (s[i] == '\n') ++line;
        t.text += s[i++];
      }
      out.push_back(std::move(t));
    } else if (c == '<') {
      const size_t close = s.find('>', i);
      DG_CHECK(close != std::string::npos, path, ":", line, ": unterminated <flag>");
      out.push_back({Token::Flag, 0, s.substr(i + 1, close - i - 1), line});
      i = close + 1;
    } else if (c == '[') {  // "item [3]:" — an index label, not a value
      while (i < s.size() && s[i] != ']' && s[i] != '\n') ++i;
      if (i < s.size() && s[i] == ']') ++i;
    } else if (is_number_start(i)) {
      size_t j = i;
      while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
      double v = 0;
      const char* first = s.data() + (s[i] == '+' ? i + 1 : i);
      auto [ptr, ec] = std::from_chars(first, s.data() + j, v);
      DG_CHECK(ec == std::errc() && ptr == s.data() + j, path, ":", line, ": bad number '", s.substr(i, j - i), "'");
      out.push_back({Token::Number, v, "", line});
      i = j;
    } else {  // a label word such as xmin, =, intervals:, tiers?
      while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i])) && s[i] != '"') ++i;
    }
  }
  return out;
}

class TokenReader {
 public:
  TokenReader(std::vector<Token> t, std::string path) : tokens_(std::move(t)), path_(std::move(path)) {}
  const Token& next(Token::Kind kind, const char* what) {
    DG_CHECK(pos_ < tokens_.size(), path_, ": unexpected end of file, expected ", what);
    const Token& t = tokens_[pos_++];
    DG_CHECK(t.kind == kind, path_, ":", t.line, ": expected ", what);
    return t;
  }
  double number(const char* what) {
    const double v = next(Token::Number, what).number;
    DG_CHECK(std::isfinite(v), path_, ":", tokens_[pos_ - 1].line, ": ", what, " is not finite");
    return v;
  }
  int64_t count(const char* what) {
    const double v = number(what);
    // 2^53: beyond it a double is no longer an exact count (and beyond 2^63 the cast is undefined).
    DG_CHECK(v >= 0 && v == std::floor(v) && v <= 9007199254740992.0, path_, ":", tokens_[pos_ - 1].line, ": bad ",
             what, " ", v);
    return static_cast<int64_t>(v);
  }
  int line() const { return pos_ ? tokens_[pos_ - 1].line : 0; }
  bool at_flag() const { return pos_ < tokens_.size() && tokens_[pos_].kind == Token::Flag; }

 private:
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  std::string path_;
};

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

}  // namespace

std::vector<TimedWord> read_textgrid(const std::string& path, const std::string& tier) {
  TokenReader r(praat_tokens(to_utf8(read_whole_file(path)), path), path);
  DG_CHECK(r.next(Token::String, "\"ooTextFile\"").text == "ooTextFile", path, ": not a Praat text file");
  DG_CHECK(r.next(Token::String, "\"TextGrid\"").text == "TextGrid", path, ": not a TextGrid");
  r.number("xmin");
  r.number("xmax");
  if (r.at_flag()) r.next(Token::Flag, "<exists>");
  const int64_t n_tiers = r.count("the number of tiers");
  std::vector<std::string> names;
  for (int64_t t = 0; t < n_tiers; ++t) {
    const std::string cls = r.next(Token::String, "a tier class").text;
    const std::string name = r.next(Token::String, "a tier name").text;
    names.push_back(name);
    r.number("tier xmin");
    r.number("tier xmax");
    const int64_t n = r.count("the number of intervals");
    const bool intervals = cls == "IntervalTier";
    DG_CHECK(intervals || cls == "TextTier", path, ":", r.line(), ": unknown tier class '", cls, "'");
    std::vector<TimedWord> words;
    for (int64_t k = 0; k < n; ++k) {
      TimedWord w;
      w.start = r.number("an interval start");
      w.end = intervals ? r.number("an interval end") : w.start;
      w.text = trim(r.next(Token::String, "an interval label").text);
      DG_CHECK(w.end >= w.start, path, ":", r.line(), ": interval ends (", w.end, ") before it starts (", w.start, ")");
      if (!w.text.empty()) words.push_back(std::move(w));
    }
    if (name == tier) return words;
  }
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  DG_FAIL(path, ": no tier '", tier, "' (tiers: ", known, ")");
}

std::vector<TimedWord> read_word_lines(const std::string& path) {
  std::ifstream in(path);
  DG_CHECK(in, "cannot open '", path, "'");
  std::vector<TimedWord> words;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::istringstream s(t);
    TimedWord w;
    std::string a, b;
    s >> a >> b;
    auto parse = [&](const std::string& text, double& v) {
      auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      DG_CHECK(ec == std::errc() && p == text.data() + text.size() && std::isfinite(v), path, ":", line_no,
               ": expected 'start end word', got '", t, "'");
    };
    parse(a, w.start);
    parse(b, w.end);
    std::getline(s, w.text);
    w.text = trim(w.text);
    DG_CHECK(!w.text.empty(), path, ":", line_no, ": no word after the times");
    DG_CHECK(w.end >= w.start && w.start >= 0, path, ":", line_no, ": bad interval [", w.start, ", ", w.end, "]");
    words.push_back(std::move(w));
  }
  return words;
}

void write_word_lines(const std::string& path, const std::vector<TimedWord>& words,
                      const std::vector<std::string>& comments) {
  std::string text;
  for (const std::string& c : comments) text += "# " + c + "\n";
  char times[64];
  for (const TimedWord& w : words) {
    std::snprintf(times, sizeof times, "%.3f\t%.3f\t", w.start, w.end);
    text += times + w.text + "\n";
  }
  write_file_atomically(path, text);
}

std::vector<TimedWord> read_word_timings(const std::string& path, const std::string& tier) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".textgrid" ? read_textgrid(path, tier) : read_word_lines(path);
}

std::vector<std::string> expand_contraction(const std::string& w) {
  // Irregular forms first, then the regular suffixes. "'s" is expanded only after pronouns and
  // question words, where it cannot be a possessive.
  static const std::map<std::string, std::vector<std::string>> irregular = {
      {"can't", {"can", "not"}},     {"won't", {"will", "not"}},   {"shan't", {"shall", "not"}},
      {"ain't", {"is", "not"}},      {"let's", {"let", "us"}},     {"y'all", {"you", "all"}},
      {"'cause", {"because"}},       {"o'clock", {"o'clock"}},     {"ma'am", {"madam"}},
      {"gonna", {"going", "to"}},    {"wanna", {"want", "to"}},    {"gotta", {"got", "to"}},
  };
  static const char* s_is[] = {"it", "he", "she", "that", "what", "there", "here", "where", "who", "how", "this"};
  if (auto it = irregular.find(w); it != irregular.end()) return it->second;
  auto ends_with = [&](const char* suffix) {
    const size_t n = std::char_traits<char>::length(suffix);
    return w.size() > n && w.compare(w.size() - n, n, suffix) == 0;
  };
  struct Suffix {
    const char* text;
    const char* expansion;
  };
  static const Suffix suffixes[] = {{"n't", "not"}, {"'re", "are"}, {"'m", "am"}, {"'ll", "will"}, {"'ve", "have"}, {"'d", "would"}};
  for (const Suffix& s : suffixes)
    if (ends_with(s.text)) return {w.substr(0, w.size() - std::char_traits<char>::length(s.text)), s.expansion};
  if (ends_with("'s")) {
    const std::string stem = w.substr(0, w.size() - 2);
    for (const char* p : s_is)
      if (stem == p) return {stem, "is"};
  }
  return {w};
}

std::vector<TimedWord> normalize_words(const std::vector<TimedWord>& words) {
  static const char* silence[] = {"sil", "sp", "spn", "<eps>", "<unk>", "<sil>"};
  std::vector<TimedWord> out;
  for (const TimedWord& w : words) {
    std::string s;
    for (size_t i = 0; i < w.text.size(); ++i) {
      // U+2019 (’) and U+2018 (‘) in UTF-8.
      if (w.text.compare(i, 3, "\xE2\x80\x99") == 0 || w.text.compare(i, 3, "\xE2\x80\x98") == 0) {
        s += '\'', i += 2;
        continue;
      }
      s += static_cast<char>(std::tolower(static_cast<unsigned char>(w.text[i])));
    }
    bool is_silence = false;
    for (const char* m : silence) is_silence |= s == m;
    if (is_silence) continue;
    auto punct = [](unsigned char c) { return c < 0x80 && std::ispunct(c) && c != '\''; };
    while (!s.empty() && punct(s.back())) s.pop_back();
    size_t b = 0;
    while (b < s.size() && punct(s[b])) ++b;
    s = s.substr(b);
    // A quote around a word ('hello') is not an apostrophe.
    if (s.size() >= 2 && s.front() == '\'' && s.back() == '\'') s = s.substr(1, s.size() - 2);
    if (s.empty()) continue;
    const std::vector<std::string> parts = expand_contraction(s);
    const double step = (w.end - w.start) / parts.size();
    for (size_t k = 0; k < parts.size(); ++k)
      out.push_back({w.start + step * k, k + 1 == parts.size() ? w.end : w.start + step * (k + 1), parts[k]});
  }
  return out;
}

DG_NAMESPACE_END
