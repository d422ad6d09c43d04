#include "wncs/core/state_space.hpp"

#include <fmt/format.h>

#include <boost/multiprecision/cpp_int.hpp>
#include <charconv>
#include <cmath>
#include <string>

#include "wncs/core/error.hpp"

namespace wncs {

namespace {

namespace mp = boost::multiprecision;
using Q = mp::cpp_rational;

// The exact rational of the shortest round-trip decimal of v ("0.1" -> 1/10).
Q decimal(double v) {
  if (!std::isfinite(v)) throw InputError(fmt::format("state-space entries must be finite, got {}", v));
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  std::string s(buf, res.ptr);  // "-4.159e+00"
  const auto e = s.find('e');
  const int exp10 = std::stoi(s.substr(e + 1));
  std::string mant = s.substr(0, e);
  const bool neg = !mant.empty() && mant[0] == '-';
  if (neg) mant.erase(0, 1);
  int frac = 0;
  if (auto dot = mant.find('.'); dot != std::string::npos) {
    frac = static_cast<int>(mant.size() - dot - 1);
    mant.erase(dot, 1);
  }
  Q r{mp::cpp_int(mant)};
  const int p = exp10 - frac;
  const mp::cpp_int ten = mp::pow(mp::cpp_int(10), static_cast<unsigned>(p < 0 ? -p : p));
  r = p < 0 ? r / Q(ten) : r * Q(ten);
  return neg ? -r : r;
}

using Mat = std::vector<std::vector<Q>>;

Mat mul(const Mat& a, const Mat& b) {
  const std::size_t n = a.size();
  Mat r(n, std::vector<Q>(n, Q(0)));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < n; ++k)
      if (a[i][k] != 0)
        for (std::size_t j = 0; j < n; ++j) r[i][j] += a[i][k] * b[k][j];
  return r;
}

}  // namespace

TransferFunction ss_to_tf(const StateSpace& ss) {
  const std::size_t n = ss.A.size();
  for (std::size_t i = 0; i < n; ++i)
    if (ss.A[i].size() != n)
      throw InputError(fmt::format("A must be square: {} rows but row {} has {} entries", n, i + 1, ss.A[i].size()));
  if (ss.B.size() != n) throw InputError(fmt::format("B must have {} entries (one per state), got {}", n, ss.B.size()));
  if (ss.C.size() != n) throw InputError(fmt::format("C must have {} entries (one per state), got {}", n, ss.C.size()));
  Mat A(n, std::vector<Q>(n));
  std::vector<Q> B(n), C(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) A[i][j] = decimal(ss.A[i][j]);
    B[i] = decimal(ss.B[i]);
    C[i] = decimal(ss.C[i]);
  }
  const Q D = decimal(ss.D);
  // Faddeev-LeVerrier: det(sI - A) = sum_k c_k s^k with c_n = 1, and
  // adj(sI - A) = sum_{k=1}^{n} M_k s^{n-k}, M_1 = I, M_{k+1} = A M_k + c_{n-k} I, c_{n-k} = -tr(A M_k)/k.
  std::vector<Q> c(n + 1, Q(0)), cadjb(n, Q(0));  // cadjb[j]: coefficient of s^j in C adj(sI - A) B
  c[n] = 1;
  Mat M(n, std::vector<Q>(n, Q(0)));
  for (std::size_t i = 0; i < n; ++i) M[i][i] = 1;
  for (std::size_t k = 1; k <= n; ++k) {
    Q cmb = 0;  // C M_k B
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) cmb += C[i] * M[i][j] * B[j];
    cadjb[n - k] = cmb;
    Mat AM = mul(A, M);
    Q tr = 0;
    for (std::size_t i = 0; i < n; ++i) tr += AM[i][i];
    c[n - k] = -tr / Q(static_cast<long long>(k));
    if (k < n) {
      M = std::move(AM);
      for (std::size_t i = 0; i < n; ++i) M[i][i] += c[n - k];
    }
  }
  std::vector<double> num(n + 1), den(n + 1);
  for (std::size_t j = 0; j <= n; ++j) {
    const Q v = (j < n ? cadjb[j] : Q(0)) + D * c[j];
    num[j] = v.convert_to<double>();
    den[j] = c[j].convert_to<double>();
  }
  TransferFunction tf;
  tf.num = Poly(num);
  tf.den = Poly(den);
  return tf;
}

}  // namespace wncs
