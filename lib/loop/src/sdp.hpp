#pragma once
// A linear matrix inequality problem handed to CSDP (libsdp-dev), lib/loop's only SDP solver:
//   minimise c^T y  subject to  Z_b = sum_k y_k F_bk - C_b >= 0 for every block b,
// CSDP's dual form. The blocks are dense symmetric (or diagonal); the F and C entries are given as upper
// triangles, 1-based (CSDP's convention). Internal to lib/loop: the callers re-check what it returns.
#include <string>
#include <vector>

namespace wncs::loop::detail {

struct SdpEntry {
  int var;    // 1..m (0 for C)
  int block;  // 1..blocks
  int i, j;   // 1-based, i <= j
  double v;
};

struct SdpProblem {
  int m = 0;                    // variables
  std::vector<int> block_size;  // per block (index 0 = block 1)
  std::vector<bool> diagonal;   // per block: a DIAG block
  std::vector<double> c;        // objective, size m
  std::vector<SdpEntry> C;      // var = 0
  std::vector<SdpEntry> F;      // var >= 1
};

struct SdpSolution {
  std::vector<double> y;  // size m
  int status = -1;        // CSDP's return code (0 success, 3 partial success, ...)
  double primal = 0, dual = 0;
  std::string status_text() const;
};

// Solves with CSDP; its console output is discarded (the library never prints).
SdpSolution solve_sdp(const SdpProblem& p);

}  // namespace wncs::loop::detail
