#include "core/model_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "support/temp_dir.hpp"

namespace orient::detail {
namespace {

using test_support::TempDir;

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::string& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// The reason of the BadInput that reading `p` as a two-section test file throws ("" if none).
std::string read_error(const std::string& p) {
  try {
    ModelFileReader r(p, "orient-test", "an orient test file", 3);
    double a = 0.0;
    int b = 0;
    r.values("pair", a, b);
    r.section("first");
    r.section("second");
    r.finish();
  } catch (const BadInput& e) {
    EXPECT_EQ(e.file(), p);
    return e.reason();
  }
  return "";
}

class ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    ModelFileWriter("orient-test", 3)
        .header("pair", 0.1, 7)
        .section("first", "abc\n")
        .section("second", std::string("\0binary\n", 8))
        .save(good_);
  }
  TempDir dir_;
  const std::string good_ = dir_.file("good.model");
};

TEST_F(ModelFile, ReadsBackWhatWasWritten) {
  ModelFileReader r(good_, "orient-test", "an orient test file", 3);
  double a = 0.0;
  int b = 0;
  r.values("pair", a, b);
  EXPECT_EQ(a, 0.1);  // exactly: doubles are written in their shortest exact form
  EXPECT_EQ(b, 7);
  EXPECT_EQ(r.section("first"), "abc\n");
  EXPECT_EQ(r.section("second"), std::string("\0binary\n", 8));
  EXPECT_NO_THROW(r.finish());
  EXPECT_EQ(read_error(good_), "");
}

TEST_F(ModelFile, AnOptionalHeaderLineIsReadOnlyWhenItIsThere) {
  const std::string with = dir_.file("with.model");
  ModelFileWriter("orient-test", 3)
      .header("pair", 0.1, 7)
      .header("extra", 2.5)
      .section("first", "abc\n")
      .save(with);
  ModelFileReader r(with, "orient-test", "an orient test file", 3);
  double a = 0.0, extra = 0.0;
  int b = 0;
  r.values("pair", a, b);
  EXPECT_FALSE(r.optional_values("extr", extra));  // a whole key, not a prefix
  EXPECT_TRUE(r.optional_values("extra", extra));
  EXPECT_EQ(extra, 2.5);
  EXPECT_EQ(r.section("first"), "abc\n");

  ModelFileReader without(good_, "orient-test", "an orient test file", 3);
  without.values("pair", a, b);
  EXPECT_FALSE(without.optional_values("extra", extra));
  EXPECT_EQ(without.section("first"), "abc\n");  // nothing was consumed
}

TEST_F(ModelFile, EveryDamageIsNamed) {
  const std::string text = slurp(good_);
  const std::string bad = dir_.file("bad.model");
  auto damaged = [&](const std::string& s) {
    spit(bad, s);
    return read_error(bad);
  };
  EXPECT_NE(
      damaged("orient-other\n" + text.substr(text.find('\n') + 1)).find("not an orient test file"),
      std::string::npos);
  std::string v4 = text;
  v4.replace(v4.find("version 3"), 9, "version 4");
  EXPECT_NE(damaged(v4).find("unsupported model format version 4 (this build reads version 3)"),
            std::string::npos);
  std::string header = text;
  header.replace(header.find("pair 0.1 7"), 10, "pair 0.1 x");
  EXPECT_NE(damaged(header).find("expected 'pair' with 2 value(s)"), std::string::npos);
  EXPECT_NE(
      damaged(text.substr(0, text.size() - 3)).find("truncated: the second payload has 5 of 8"),
      std::string::npos);
  EXPECT_NE(damaged(text.substr(0, 16)).find("truncated: header line 2 is incomplete"),
            std::string::npos);
  std::string flipped = text;
  flipped[flipped.find("abc")] = 'x';
  EXPECT_NE(damaged(flipped).find("checksum mismatch"), std::string::npos);
  EXPECT_NE(damaged(text + "more").find("trailing data: 4 bytes"), std::string::npos);
  EXPECT_NE(read_error(dir_.file("missing.model")).find("cannot open"), std::string::npos);
}

TEST_F(ModelFile, LibsvmTextRoundTrips) {
  svm_node sv[] = {{1, 0.5}, {3, -2.0}, {-1, 0.0}};
  svm_node* rows[] = {sv};
  double coef[] = {1.0};
  double* coefs[] = {coef};
  double rho[] = {0.25};
  int labels[] = {1, -1};
  int counts[] = {1, 0};
  svm_model m{};
  m.param.svm_type = C_SVC;
  m.param.kernel_type = LINEAR;
  m.nr_class = 2;
  m.l = 1;
  m.SV = rows;
  m.sv_coef = coefs;
  m.rho = rho;
  m.label = labels;
  m.nSV = counts;
  const std::string text = svm_model_text(m, "x.model");
  const SvmModelPtr back = svm_model_from_text(text, "x.model");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->rho[0], 0.25);
  EXPECT_EQ(back->SV[0][1].index, 3);
  EXPECT_EQ(back->SV[0][1].value, -2.0);
  EXPECT_THROW(svm_model_from_text("not a model", "x.model"), BadInput);
}

TEST(RoundToSvmPrecision, KeepsEightSignificantDigits) {
  EXPECT_EQ(round_to_svm_precision(0.123456789123), 0.12345679);
  EXPECT_EQ(round_to_svm_precision(-1234567891.0), -1234567900.0);
  EXPECT_EQ(exact_text(0.1), "0.1");
}

}  // namespace
}  // namespace orient::detail
