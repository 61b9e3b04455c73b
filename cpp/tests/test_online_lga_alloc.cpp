// The hot path allocates nothing after warm-up: OnlineLGA::update and GoalBabbling::train on
// inputs near existing models (no insertion, buffers already grown) make no operator-new
// allocation (std containers: candidate lists, scratch buffers, hash cells). Counted with a
// replaced global operator new that forwards to malloc (counting only inside these tests).
// Eigen's own heap allocations go through malloc directly and are not seen here; the hot path
// uses only preallocated member vectors for them (OnlineLGA::xs_, xh_, diff_, u_, s1_).
#if defined(__GNUC__) && !defined(__clang__)
// The replaced operator delete frees what the replaced operator new malloc'ed: GCC cannot see the
// pairing and warns at every inlined `new TestClass` of gtest.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "lga/online/goal_babbling.hpp"
#include "lga/online/online_lga.hpp"
#include "lga/random_stream.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
// Every non-aligned form is replaced, so that whatever the standard library allocates (e.g. the
// nothrow new of std::stable_sort's temporary buffer) is freed by the matching replaced delete;
// otherwise AddressSanitizer reports an alloc-dealloc mismatch (its new, our free).
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return ::operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

using lga::Vector;

TEST(HotPath, OnlineLGAUpdateDoesNotAllocate) {
  lga::OnlineLGA m;
  lga::RandomStream rng(3);
  std::vector<Vector> cs, as;
  for (int t = 0; t < 300; ++t) {
    Vector c(6), a(3);
    for (int i = 0; i < 6; ++i) c[i] = rng.normal(0, 0.5);
    for (int i = 0; i < 3; ++i) a[i] = rng.normal(0, 0.8);
    m.update(c, a, rng.uniform());
    cs.push_back(c);
    as.push_back(a);
  }
  // Replay of stored samples (as consolidation does): warm up once, then count.
  for (int t = 0; t < 300; ++t) m.update(cs[t], as[(t * 7) % 300], 0.5);
  g_allocations = 0;
  g_counting = true;
  for (int t = 0; t < 300; ++t) m.update(cs[(t * 13) % 300], as[(t * 7) % 300], 0.5);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The counter works: a fresh map's first insertions grow its containers.
  lga::LocalLinearMap fresh(6, 1, 0.5);
  g_allocations = 0;
  g_counting = true;
  fresh.update(cs[0], Vector::Ones(1), 0.1);
  g_counting = false;
  EXPECT_GT(g_allocations.load(), 0);
}

TEST(HotPath, GoalBabblingTrainDoesNotAllocate) {
  lga::GoalBabbling gb;
  Vector goal(2), x(2), xp = Vector::Zero(2), gp = Vector::Zero(2), ap = gb.home();
  for (int t = 0; t < 200; ++t) {
    goal << 0.05 * std::cos(0.1 * t), 0.05 * std::sin(0.1 * t);
    Vector a = gb.action(goal);
    x << 0.1 * a[0], 0.1 * a[1];
    gb.train(x, xp, goal, gp, a, ap);
    xp = x;
    gp = goal;
    ap = a;
  }
  const Vector a = gb.action(goal);
  g_allocations = 0;
  g_counting = true;
  for (int t = 0; t < 100; ++t) gb.train(x, xp, goal, gp, a, ap);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}
