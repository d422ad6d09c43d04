// lib/discretize emitters: the emitted C99 compiled with the host compiler (cc) and evaluated equal to the
// library; the text and LaTeX renderings carry every coefficient of the derivation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "test_support.hpp"
#include "wncs/approx/series.hpp"
#include "wncs/core/error.hpp"
#include "wncs/discretize/emit.hpp"

using namespace wncs;
using namespace wncs::discretize;

namespace {

Plant emit_paper_plant() { return Plant{TransferFunction{Poly{4.159}, Poly{3.888, 1.0}}, 0.0}; }

std::string run_capture(const std::string& cmd, int& status) {
  std::string out;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) {
    status = -1;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  status = ::pclose(f);
  return out;
}

// A main() that prints, for each tau on the command line, the return code and every coefficient.
const char* kHarness = R"(
#include <stdio.h>
#include <stdlib.h>
int main(int argc, char** argv) {
  int i, k;
  for (i = 1; i < argc; ++i) {
    double tau = strtod(argv[i], 0), num[TST_NUM_LEN], den[TST_DEN_LEN], gn[TST_GDM_LEN], gd[TST_GDM_LEN];
    int rc = tst_coefficients(tau, num, den), rg = tst_gdm_coefficients(tau, gn, gd);
    printf("%d %d", rc, rg);
    if (rc == 0) {
      for (k = 0; k < TST_NUM_LEN; ++k) printf(" %.17g", num[k]);
      for (k = 0; k < TST_DEN_LEN; ++k) printf(" %.17g", den[k]);
      for (k = 0; k < TST_GDM_LEN; ++k) printf(" %.17g %.17g", gn[k], gd[k]);
    }
    printf("\n");
  }
  return 0;
}
)";

}  // namespace

TEST(Emit_C, CompiledWithHostCompilerEqualsLibrary) {
  const std::string dir = test::temp_dir();
  const std::vector<double> taus{0.0, 0.04, 0.24, 0.369, 1.0, 2.5};
  for (const char* name : {"dfr", "pade", "paynter", "pade(3,3)"}) {
    auto ex = derive_predictor(approx::series_by_name(name), emit_paper_plant(), 0.02);
    const std::string src = dir + "/sp.c";
    {
      std::ofstream o(src);
      o << emit_c(ex, {"tst"}) << kHarness;
    }
    int st = 0;
    const std::string exe = dir + "/sp";
    run_capture("cc -std=c99 -Wall -Wextra -pedantic -Werror -O2 -o " + exe + " " + src + " 2>&1", st);
    ASSERT_EQ(st, 0) << "cc failed for " << name;
    std::string args;
    for (double t : taus) args.append(" ").append(std::to_string(t));
    std::istringstream out(run_capture(exe + args + " -0.5", st));
    ASSERT_EQ(st, 0);
    const auto f = to_filter(ex), g = gdm_filter(ex);
    for (double tau : taus) {
      int rc = 1, rg = 1;
      out >> rc >> rg;
      ASSERT_EQ(rc, 0) << name << " tau " << tau;
      ASSERT_EQ(rg, 0);
      const auto c = evaluate(f, std::stod(std::to_string(tau)));
      const auto cg = evaluate(g, std::stod(std::to_string(tau)));
      for (double ref : c.num) {
        double v;
        out >> v;
        EXPECT_NEAR(v, ref, 1e-13 * (1 + std::abs(ref))) << name << " tau " << tau;
      }
      for (double ref : c.den) {
        double v;
        out >> v;
        EXPECT_NEAR(v, ref, 1e-13 * (1 + std::abs(ref))) << name << " tau " << tau;
      }
      for (std::size_t k = 0; k < std::max(cg.num.size(), cg.den.size()); ++k) {
        double vn, vd;
        out >> vn >> vd;
        const double rn = k < cg.num.size() ? cg.num[k] : 0.0, rd = k < cg.den.size() ? cg.den[k] : 0.0;
        EXPECT_NEAR(vn, rn, 1e-13 * (1 + std::abs(rn)));
        EXPECT_NEAR(vd, rd, 1e-13 * (1 + std::abs(rd)));
      }
    }
    int rc = 0, rg = 0;
    out >> rc >> rg;  // tau = -0.5 is rejected
    EXPECT_EQ(rc, -1);
    EXPECT_EQ(rg, -1);
  }
}

TEST(Emit_C, RejectsBadPrefix) {
  auto ex = derive_predictor(approx::series_by_name("dfr"), emit_paper_plant(), 0.02);
  EXPECT_THROW(emit_c(ex, {"9abc"}), InputError);
  EXPECT_THROW(emit_c(ex, {"a-b"}), InputError);
  EXPECT_NO_THROW(emit_c(ex, {"_ok1"}));
}

TEST(Emit_Text, ShowsEveryCoefficientAndTheDcCheck) {
  auto ex = derive_predictor(approx::series_by_name("dfr"), emit_paper_plant(), 0.02);
  const std::string t = emit_text(ex);
  for (int k = 0; k <= ex.sp.num.degree(); ++k) EXPECT_NE(t.find(to_string(ex.sp.num.at(k))), std::string::npos) << k;
  for (int k = 0; k <= ex.sp.den.degree(); ++k) EXPECT_NE(t.find(to_string(ex.sp.den.at(k))), std::string::npos) << k;
  EXPECT_NE(t.find("numerator at z = 1: 0"), std::string::npos);
  EXPECT_NE(t.find("y[n] ="), std::string::npos);
  const std::string l = emit_latex(ex);
  EXPECT_NE(l.find("\\begin{align}"), std::string::npos);
  EXPECT_NE(l.find("\\end{align}"), std::string::npos);
  EXPECT_NE(l.find("t_m"), std::string::npos);
}
