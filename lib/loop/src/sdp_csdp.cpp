// CSDP driver for sdp.hpp. CSDP's easy_sdp prints its iterations on stdout (and reads optional parameters from
// a file param.csdp in the working directory); the library must not print, so fd 1 is pointed at /dev/null for
// the call, under a mutex. Whatever CSDP returns is re-checked by the caller (switched.cpp verify_certificate).
#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <new>
#include <stdexcept>

#include "sdp.hpp"

extern "C" {
#include <csdp/declarations.h>
}

namespace wncs::loop::detail {

namespace {

template <class T>
T* cmalloc(std::size_t n) {
  void* p = std::calloc(n == 0 ? 1 : n, sizeof(T));
  if (!p) throw std::bad_alloc();
  return static_cast<T*>(p);
}

/// Redirects stdout to /dev/null while alive.
class Silence {
 public:
  Silence() {
    std::fflush(stdout);
    saved_ = dup(1);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) dup2(null, 1);
    if (null >= 0) close(null);
  }
  ~Silence() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      dup2(saved_, 1);
      close(saved_);
    }
  }
  Silence(const Silence&) = delete;
  Silence& operator=(const Silence&) = delete;

 private:
  int saved_ = -1;
};

std::mutex csdp_mutex;

/// CSDP's factorisations go through LAPACK; when that is OpenBLAS, its threads spin (sched_yield) on these small
/// Cholesky factors and multiply the wall time on a shared machine. One thread, if the library offers the call.
void single_threaded_blas() {
  using SetThreads = void (*)(int);
  if (auto* f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(1);
}

}  // namespace

std::string SdpSolution::status_text() const {
  switch (status) {
    case 0: return "success";
    case 1: return "primal infeasible";
    case 2: return "dual infeasible";
    case 3: return "partial success (full accuracy not reached)";
    case 4: return "maximum iterations reached";
    case 5: return "stuck at the edge of primal feasibility";
    case 6: return "stuck at the edge of dual feasibility";
    case 7: return "lack of progress";
    case 8: return "X, Z or O singular";
    case 9: return "NaN or Inf detected";
    default: return "not run";
  }
}

SdpSolution solve_sdp(const SdpProblem& p) {
  const int nb = static_cast<int>(p.block_size.size());
  int n = 0;
  for (int s : p.block_size) n += s;
  // C: dense blocks (Fortran order) or diagonal vectors, 1-based arrays as CSDP wants them.
  blockmatrix C;
  C.nblocks = nb;
  C.blocks = cmalloc<blockrec>(static_cast<std::size_t>(nb) + 1);
  for (int b = 1; b <= nb; ++b) {
    const int s = p.block_size[static_cast<std::size_t>(b - 1)];
    C.blocks[b].blocksize = s;
    if (p.diagonal[static_cast<std::size_t>(b - 1)]) {
      C.blocks[b].blockcategory = DIAG;
      C.blocks[b].data.vec = cmalloc<double>(static_cast<std::size_t>(s) + 1);
    } else {
      C.blocks[b].blockcategory = MATRIX;
      C.blocks[b].data.mat = cmalloc<double>(static_cast<std::size_t>(s) * s);
    }
  }
  for (const auto& e : p.C) {
    auto& blk = C.blocks[e.block];
    if (blk.blockcategory == DIAG) {
      blk.data.vec[e.i] = e.v;
    } else {
      blk.data.mat[ijtok(e.i, e.j, blk.blocksize)] = e.v;
      blk.data.mat[ijtok(e.j, e.i, blk.blocksize)] = e.v;
    }
  }
  double* a = cmalloc<double>(static_cast<std::size_t>(p.m) + 1);
  for (int k = 1; k <= p.m; ++k) a[k] = p.c[static_cast<std::size_t>(k - 1)];
  // Constraints: per variable a linked list of sparse blocks. Count the entries per (var, block) first.
  std::vector<std::vector<int>> count(static_cast<std::size_t>(p.m) + 1);
  for (const auto& e : p.F) {
    auto& c = count[static_cast<std::size_t>(e.var)];
    if (c.empty()) c.assign(static_cast<std::size_t>(nb) + 1, 0);
    ++c[static_cast<std::size_t>(e.block)];
  }
  constraintmatrix* cons = cmalloc<constraintmatrix>(static_cast<std::size_t>(p.m) + 1);
  std::vector<std::vector<sparseblock*>> blockof(static_cast<std::size_t>(p.m) + 1);
  for (int k = 1; k <= p.m; ++k) {
    cons[k].blocks = nullptr;
    auto& c = count[static_cast<std::size_t>(k)];
    blockof[static_cast<std::size_t>(k)].assign(static_cast<std::size_t>(nb) + 1, nullptr);
    if (c.empty()) continue;
    for (int b = nb; b >= 1; --b) {  // prepend: the list ends up in increasing block order
      if (c[static_cast<std::size_t>(b)] == 0) continue;
      auto* sb = cmalloc<sparseblock>(1);
      const int cnt = c[static_cast<std::size_t>(b)];
      sb->blocknum = b;
      sb->blocksize = p.block_size[static_cast<std::size_t>(b - 1)];
      sb->constraintnum = k;
      sb->next = cons[k].blocks;
      sb->nextbyblock = nullptr;
      sb->entries = cmalloc<double>(static_cast<std::size_t>(cnt) + 1);
      sb->iindices = cmalloc<int>(static_cast<std::size_t>(cnt) + 1);
      sb->jindices = cmalloc<int>(static_cast<std::size_t>(cnt) + 1);
      sb->numentries = 0;
      sb->issparse = 1;
      cons[k].blocks = sb;
      blockof[static_cast<std::size_t>(k)][static_cast<std::size_t>(b)] = sb;
    }
  }
  for (const auto& e : p.F) {
    auto* sb = blockof[static_cast<std::size_t>(e.var)][static_cast<std::size_t>(e.block)];
    const int q = ++sb->numentries;
    sb->entries[q] = e.v;
    sb->iindices[q] = e.i;
    sb->jindices[q] = e.j;
  }
  SdpSolution s;
  blockmatrix X, Z;
  double* y = nullptr;
  double pobj = 0, dobj = 0;
  {
    std::lock_guard<std::mutex> lock(csdp_mutex);
    Silence quiet;
    single_threaded_blas();
    initsoln(n, p.m, C, a, cons, &X, &y, &Z);
    s.status = easy_sdp(n, p.m, C, a, cons, 0.0, &X, &y, &Z, &pobj, &dobj);
  }
  s.primal = pobj;
  s.dual = dobj;
  s.y.assign(static_cast<std::size_t>(p.m), 0.0);
  for (int k = 1; k <= p.m; ++k) s.y[static_cast<std::size_t>(k - 1)] = y[k];
  free_prob(n, p.m, C, a, cons, X, y, Z);
  return s;
}

}  // namespace wncs::loop::detail
