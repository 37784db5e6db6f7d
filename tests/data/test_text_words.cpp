// Word timings (TextGrid long/short, "start end word" lines) and their normalisation.
#include <catch2/catch.hpp>
#include <fstream>

#include "data/word_timings.hpp"
#include "speech_test_util.hpp"
#include "tensor/error.hpp"

using namespace dg;

namespace {
const char* kLong = R"(File type = "ooTextFile"
Object class = "TextGrid"

xmin = 0 
xmax = 2.5 
tiers? <exists> 
size = 2 
item []: 
    item [1]:
        class = "IntervalTier" 
        name = "words" 
        xmin = 0 
        xmax = 2.5 
        intervals: size = 4 
        intervals [1]:
            xmin = 0 
            xmax = 0.31 
            text = "" 
        intervals [2]:
            xmin = 0.31 
            xmax = 0.8 
            text = "Don't" 
        intervals [3]:
            xmin = 0.8 
            xmax = 1.2 
            text = "say ""hi""" 
        intervals [4]:
            xmin = 1.2 
            xmax = 2.5 
            text = "WORLD." 
    item [2]:
        class = "IntervalTier" 
        name = "phones" 
        xmin = 0 
        xmax = 2.5 
        intervals: size = 1 
        intervals [1]:
            xmin = 0 
            xmax = 2.5 
            text = "AH0" 
)";

const char* kShort = "File type = \"ooTextFile\"\r\nObject class = \"TextGrid\"\r\n\r\n0\r\n2.5\r\n<exists>\r\n2\r\n"
                     "\"IntervalTier\"\r\n\"phones\"\r\n0\r\n2.5\r\n1\r\n0\r\n2.5\r\n\"AH0\"\r\n"
                     "\"IntervalTier\"\r\n\"words\"\r\n0\r\n2.5\r\n4\r\n0\r\n0.31\r\n\"\"\r\n0.31\r\n0.8\r\n\"Don't\"\r\n"
                     "0.8\r\n1.2\r\n\"say \"\"hi\"\"\"\r\n1.2\r\n2.5\r\n\"WORLD.\"\r\n";

void write(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
}  // namespace

TEST_CASE("text: MFA TextGrids in the long and the short format give the words tier", "[text]") {
  const auto dir = dg_test::scratch_dir("textgrid");
  write(dir / "long.TextGrid", kLong);
  write(dir / "short.TextGrid", kShort);
  for (const char* name : {"long.TextGrid", "short.TextGrid"}) {
    INFO(name);
    std::vector<TimedWord> w = read_word_timings((dir / name).string());
    REQUIRE(w.size() == 3);  // the empty interval is silence
    CHECK(w[0].text == "Don't");
    CHECK(w[0].start == 0.31);
    CHECK(w[0].end == 0.8);
    CHECK(w[1].text == "say \"hi\"");
    CHECK(w[2].text == "WORLD.");
    CHECK(w[2].end == 2.5);
    CHECK(read_textgrid((dir / name).string(), "phones").at(0).text == "AH0");
    CHECK_THROWS_WITH(read_textgrid((dir / name).string(), "tokens"), Catch::Contains(name) && Catch::Contains("words"));
  }
}

TEST_CASE("text: UTF-16 TextGrids (as Praat writes them) are read", "[text]") {
  const auto dir = dg_test::scratch_dir("textgrid16");
  std::string utf16 = "\xFF\xFE";
  for (char c : std::string(kShort)) utf16 += c, utf16 += '\0';
  write(dir / "w.TextGrid", utf16);
  std::vector<TimedWord> w = read_textgrid((dir / "w.TextGrid").string());
  REQUIRE(w.size() == 3);
  CHECK(w[2].text == "WORLD.");
}

TEST_CASE("text: malformed TextGrids and word lines are errors with file and line", "[text]") {
  const auto dir = dg_test::scratch_dir("textgrid_bad");
  std::string bad = kShort;
  bad.replace(bad.find("0.31\r\n0.8"), 9, "0.9\r\n0.8");  // ends before it starts
  write(dir / "bad.TextGrid", bad);
  CHECK_THROWS_WITH(read_textgrid((dir / "bad.TextGrid").string()), Catch::Contains("bad.TextGrid:"));
  write(dir / "cut.TextGrid", std::string(kShort).substr(0, 200));
  CHECK_THROWS_WITH(read_textgrid((dir / "cut.TextGrid").string()), Catch::Contains("cut.TextGrid"));
  write(dir / "notgrid.TextGrid", "hello");
  CHECK_THROWS_AS(read_textgrid((dir / "notgrid.TextGrid").string()), Error);
  write(dir / "w.tsv", "0.1 0.2 a\n0.3 x b\n");
  CHECK_THROWS_WITH(read_word_lines((dir / "w.tsv").string()), Catch::Contains("w.tsv:2"));
  write(dir / "v.tsv", "0.5 0.2 a\n");
  CHECK_THROWS_WITH(read_word_lines((dir / "v.tsv").string()), Catch::Contains("v.tsv:1"));
}

TEST_CASE("text: the DSG TTS word timings are read", "[text]") {
  if (dg_test::fixtures_missing("speech/tts_words.tsv")) return;
  std::vector<TimedWord> w = read_word_timings(dg_test::fixture("speech/tts_words.tsv"));
  REQUIRE(w.size() >= 10);
  CHECK(w[0].text == "Nice");
  CHECK(w[0].start == 0.13);
  CHECK(w[0].end == 0.43);
  CHECK(w[7].end == Approx(1.9));
  for (size_t i = 1; i < w.size(); ++i) REQUIRE(w[i].start >= w[i - 1].start);
  CHECK(w.back().end < 9.3);  // the wav is 9.26 s
}

TEST_CASE("text: lower-casing, punctuation and contraction expansion", "[text]") {
  CHECK(expand_contraction("don't") == std::vector<std::string>{"do", "not"});
  CHECK(expand_contraction("can't") == std::vector<std::string>{"can", "not"});
  CHECK(expand_contraction("won't") == std::vector<std::string>{"will", "not"});
  CHECK(expand_contraction("we're") == std::vector<std::string>{"we", "are"});
  CHECK(expand_contraction("i'm") == std::vector<std::string>{"i", "am"});
  CHECK(expand_contraction("they'll") == std::vector<std::string>{"they", "will"});
  CHECK(expand_contraction("it's") == std::vector<std::string>{"it", "is"});
  CHECK(expand_contraction("john's") == std::vector<std::string>{"john's"});  // possessive
  CHECK(expand_contraction("hello") == std::vector<std::string>{"hello"});
  std::vector<TimedWord> in = {{0.0, 0.4, "Don\xE2\x80\x99t"}, {0.4, 0.5, "sil"}, {0.5, 0.9, "WORLD."},
                               {0.9, 1.0, "!"}, {1.0, 1.2, "'Quoted'"}};
  std::vector<TimedWord> out = normalize_words(in);
  REQUIRE(out.size() == 4);
  CHECK(out[0].text == "do");
  CHECK(out[0].end == Approx(0.2));
  CHECK(out[1].text == "not");
  CHECK(out[1].start == Approx(0.2));
  CHECK(out[1].end == 0.4);
  CHECK(out[2].text == "world");
  CHECK(out[3].text == "quoted");
}

TEST_CASE("text: a TextGrid count too large for an integer is an error naming its line, not undefined", "[text]") {
  const auto dir = dg_test::scratch_dir("textgrid_huge_count");
  std::string s = kShort;
  s.replace(s.find("<exists>\r\n2\r\n"), 13, "<exists>\r\n8.88889e+31\r\n");
  write(dir / "huge.TextGrid", s);
  CHECK_THROWS_WITH(read_word_timings((dir / "huge.TextGrid").string()),
                    Catch::Contains("huge.TextGrid:7") && Catch::Contains("8.88889e+31"));
}
