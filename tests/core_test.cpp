// lib/core: polynomials, the system file loader and its error messages.
#include <gtest/gtest.h>

#include <cmath>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/poly.hpp"
#include "wncs/core/system.hpp"

using namespace wncs;

TEST(Poly_Arithmetic, MultiplyAddEvaluate) {
  Poly a{1.0, 2.0};        // 1 + 2x
  Poly b{-1.0, 0.0, 3.0};  // -1 + 3x^2
  Poly p = a * b;          // -1 - 2x + 3x^2 + 6x^3
  EXPECT_EQ(p, (Poly{-1.0, -2.0, 3.0, 6.0}));
  EXPECT_DOUBLE_EQ(p(2.0), -1 - 4 + 12 + 48);
  EXPECT_EQ(a + b, (Poly{0.0, 2.0, 3.0}));
  EXPECT_TRUE((a - a).is_zero());
  EXPECT_EQ(p.derivative(), (Poly{-2.0, 6.0, 18.0}));
}

TEST(Poly_Roots, SatisfyThePolynomial) {
  Poly p = Poly{-1.0, 1.0} * Poly{2.0, 1.0} * Poly{1.0, 0.0, 1.0};  // (x-1)(x+2)(x^2+1)
  auto r = p.roots();
  ASSERT_EQ(r.size(), 4u);
  for (auto z : r) EXPECT_LT(std::abs(p(z)), 1e-12);
  EXPECT_NEAR(r.front().real(), 1.0, 1e-12);  // sorted by real part, descending
}

TEST(Poly_Descending, RoundTrip) {
  Poly p = Poly::from_descending({1.0, 3.888});
  EXPECT_DOUBLE_EQ(p.c[0], 3.888);
  EXPECT_EQ(p.descending(), (std::vector<double>{1.0, 3.888}));
}

TEST(Config_Builtin, IsThePaperSystem) {
  System s = system_from_config(Config::builtin_default());
  EXPECT_DOUBLE_EQ(s.plant.tf.num(0.0), 4.159);
  EXPECT_DOUBLE_EQ(s.plant.tf.den(0.0), 3.888);
  EXPECT_DOUBLE_EQ(s.T, 0.02);
  EXPECT_DOUBLE_EQ(s.pi.kp, 1.69);
  EXPECT_DOUBLE_EQ(s.pi.ki, 0.1488);
  EXPECT_DOUBLE_EQ(s.pi.drive_max, 255.0);
}

namespace {
std::string error_of(const std::string& text) {
  try {
    system_from_config(Config::from_string(text, "sys.toml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config_Errors, NameKeyLineAndConstraint) {
  std::string e = error_of("[sampling]\n\nT = -0.1\n");
  EXPECT_NE(e.find("sampling.T"), std::string::npos) << e;
  EXPECT_NE(e.find("must be in (0, 60] s"), std::string::npos) << e;
  EXPECT_NE(e.find("sys.toml:3"), std::string::npos) << e;
}

TEST(Config_Errors, MalformedEmptyUnknownWrongType) {
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
  EXPECT_NE(error_of("[plant\nnum = 1").find("malformed TOML"), std::string::npos);
  EXPECT_NE(error_of("[controller]\nkpp = 1\n").find("unknown key 'kpp'"), std::string::npos);
  EXPECT_NE(error_of("[controller]\nkp = \"big\"\n").find("must be a number"), std::string::npos);
  EXPECT_NE(error_of("[plant]\nnum = [1, 2]\nden = [1, 2]\n").find("strictly proper"), std::string::npos);
  EXPECT_NE(error_of("[controller]\ndrive_min = 10\ndrive_max = 5\n").find("drive_max"), std::string::npos);
  EXPECT_NE(error_of("[bogus]\nx = 1\n").find("unknown table"), std::string::npos);
}

// Found by tests/fuzz (seed 12345, 60 s): sim.seed = 1e39 reached a double -> long long conversion
// outside its range (undefined behaviour, a UBSan report). Whole numbers beyond 2^53 are refused.
TEST(Config_Integer, HugeWholeNumbersRefusedNotWrapped) {
  Config huge = Config::from_string("[sim]\nseed = 1e39\n", "s.toml");
  try {
    (void)huge.integer("sim.seed", 1, Range::non_negative());
    FAIL() << "1e39 accepted as a whole number";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 2^53"), std::string::npos) << e.what();
  }
  Config edge = Config::from_string("[sim]\nseed = 9007199254740992\n", "s.toml");
  EXPECT_EQ(edge.integer("sim.seed", 1, Range::non_negative()), 9007199254740992LL);
}

TEST(Config_Matrix, RaggedRowsRejected) {
  Config c = Config::from_string("[dde]\nA0 = [[1, 2], [3]]\n", "m.toml");
  EXPECT_THROW(c.matrix("dde.A0"), InputError);
  Config ok = Config::from_string("[dde]\nA = [ [[1, 2], [3, 4]], [[0, 0], [0, 1]] ]\n", "m.toml");
  auto m = ok.matrices("dde.A");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->size(), 2u);
  EXPECT_DOUBLE_EQ((*m)[1][1][1], 1.0);
}

TEST(Range_Check, NaNAndInfRejected) {
  EXPECT_THROW(require_in_range("tau", std::nan(""), Range::non_negative()), InputError);
  EXPECT_THROW(require_in_range("tau", INFINITY, Range::non_negative()), InputError);
  EXPECT_NO_THROW(require_in_range("tau", 0.0, Range::non_negative()));
  EXPECT_THROW(require_in_range("tau", 0.0, Range::positive()), InputError);
}

TEST(ParseFinite, WholeStringFiniteNumbersOnly) {
  EXPECT_EQ(wncs::parse_finite("0.02"), 0.02);
  EXPECT_EQ(wncs::parse_finite("-1e3"), -1000.0);
  EXPECT_EQ(wncs::parse_finite(" 5"), 5.0);  // std::stod skips leading blanks
  for (const char* bad : {"", "abc", "1.5x", "1 ", "inf", "-inf", "nan", "1e999"})
    EXPECT_FALSE(wncs::parse_finite(bad).has_value()) << bad;
}
