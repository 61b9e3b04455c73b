// OnlineLGA: the update with eps = 0 is a gradient step on e^2/2 (finite differences over every
// parameter), the eps terms as docs/design/reaching.md §4 writes them, prediction identity, batching, save/load.
#include <gtest/gtest.h>

#include <cmath>

#include "lga/byte_stream.hpp"
#include "lga/online/online_lga.hpp"
#include "lga/random_stream.hpp"
#include "test_helpers.hpp"

using lga::Index;
using lga::OnlineLGA;
using lga::OnlineLGAParams;
using lga::RowMatrix;
using lga::Vector;
using lga_test::randn;

namespace {

OnlineLGAParams small_params(double eps) {
  OnlineLGAParams p;
  p.context_dim = 3;
  p.action_dim = 2;
  p.latent_dim = 2;
  p.radius_h = 0.8;
  p.radius_f = 0.5;
  p.radius_ec = 0.6;
  p.radius_ea = 0.6;
  p.epsilon = eps;
  p.init_sd = 0.3;
  p.seed = 3;
  return p;
}

// A model trained on a toy reward so that all parameters are non-trivial.
OnlineLGA trained(double eps, std::vector<Vector>* cs = nullptr, std::vector<Vector>* as = nullptr) {
  OnlineLGA m(small_params(eps));
  lga::RandomStream rng(1);
  for (int t = 0; t < 400; ++t) {
    Vector c = randn(rng, 3, 0.7), a = randn(rng, 2, 0.7);
    const double r = -(c.head(2) - a).squaredNorm() + 0.3;
    m.update(c, a, r);
    if (cs) cs->push_back(c);
    if (as) as->push_back(a);
  }
  return m;
}

double half_sq_error(const OnlineLGA& m, const Vector& c, const Vector& a, double r) {
  const double e = r - m.predict(c, a);
  return 0.5 * e * e;
}

}  // namespace

TEST(OnlineLGA, PredictIsTheLatentDistanceModel) {
  OnlineLGA m = trained(0.05);
  lga::RandomStream rng(2);
  for (int t = 0; t < 10; ++t) {
    Vector c = randn(rng, 3), a = randn(rng, 2);
    const double expect =
        -(m.goal(c) - m.outcome(a)).squaredNorm() + m.effort_context(c) + m.effort_action(a) + m.bias();
    EXPECT_NEAR(m.predict(c, a), expect, 1e-12);
  }
  EXPECT_GT(m.h().size(), 1);
  EXPECT_GT(m.f().size(), 1);
  EXPECT_NE(m.bias(), 0.0);
}

TEST(OnlineLGA, UpdateWithZeroEpsilonIsAGradientStepOnHalfSquaredError) {
  std::vector<Vector> cs, as;
  OnlineLGA m = trained(0.0, &cs, &as);
  // A sample at a stored (c, a): every map already has a centre within r, so no insertion.
  const Vector c = cs[123], a = as[321];
  const double r = 0.7;
  const auto& p = m.params();
  // Finite-difference gradient of L = e^2/2 over the parameters of each map and k.
  auto fd_grad = [&](lga::LocalLinearMap& map) {
    const Vector theta = map.parameters();
    Vector g(theta.size());
    for (Index i = 0; i < theta.size(); ++i) {
      Vector tp = theta, tm = theta;
      tp[i] += 1e-6;
      tm[i] -= 1e-6;
      map.set_parameters(tp);
      const double lp = half_sq_error(m, c, a, r);
      map.set_parameters(tm);
      const double lm = half_sq_error(m, c, a, r);
      g[i] = (lp - lm) / 2e-6;
    }
    map.set_parameters(theta);
    return g;
  };
  const Vector gh = fd_grad(m.h_mut()), gf = fd_grad(m.f_mut()), gc = fd_grad(m.ec_mut()), ga = fd_grad(m.ea_mut());
  const double k0 = m.bias();
  m.set_bias(k0 + 1e-6);
  const double lp = half_sq_error(m, c, a, r);
  m.set_bias(k0 - 1e-6);
  const double lm = half_sq_error(m, c, a, r);
  m.set_bias(k0);
  const double gk = (lp - lm) / 2e-6;

  const Vector h0 = m.h().parameters(), f0 = m.f().parameters(), c0 = m.ec().parameters(), a0 = m.ea().parameters();
  const double e = m.update(c, a, r);
  EXPECT_TRUE(std::isfinite(e));
  ASSERT_EQ(m.h().parameters().size(), h0.size()) << "unexpected insertion";
  ASSERT_EQ(m.f().parameters().size(), f0.size()) << "unexpected insertion";
  // d theta = -eta grad(e^2/2), eta = eta_d / 2 for h^, f^ and eta_c for e^_c, e^_a, k.
  auto close = [](const Vector& d, const Vector& expect) {
    return (d - expect).norm() <= 1e-6 * (1e-3 + expect.norm());
  };
  EXPECT_TRUE(close(m.h().parameters() - h0, -0.5 * p.eta_d * gh));
  EXPECT_TRUE(close(m.f().parameters() - f0, -0.5 * p.eta_d * gf));
  EXPECT_TRUE(close(m.ec().parameters() - c0, -p.eta_c * gc));
  EXPECT_TRUE(close(m.ea().parameters() - a0, -p.eta_c * ga));
  EXPECT_NEAR(m.bias() - k0, -p.eta_c * gk, 1e-9);
  EXPECT_GT(gh.norm(), 1e-6);
  EXPECT_GT(gf.norm(), 1e-6);
  EXPECT_GT(gc.norm(), 1e-6);
}

TEST(OnlineLGA, EpsilonTermsFollowTheSpec) {
  std::vector<Vector> cs, as;
  OnlineLGA m = trained(0.05, &cs, &as);
  const Vector c = cs[10], a = as[20];
  const double r = 0.2, eps = m.params().epsilon;
  const double eta_d = m.params().eta_d, eta_c = m.params().eta_c;
  const Vector xs = m.goal(c), xh = m.outcome(a);
  const double ehc = m.effort_context(c), eha = m.effort_action(a);
  const double e_expect = r - m.predict(c, a);
  const double s = e_expect + eps * (eha + ehc);
  const Vector gf = m.f().parameter_gradient(a, s * (xs - xh));  // (x^* - x^)^T df^/dtheta_f, scaled by s
  const Vector gh = m.h().parameter_gradient(c, -s * (xs - xh));
  const Vector gea = m.ea().parameter_gradient(a, Vector::Constant(1, e_expect - eps * eha));
  const Vector gec = m.ec().parameter_gradient(c, Vector::Constant(1, e_expect - eps * ehc));
  const Vector f0 = m.f().parameters(), h0 = m.h().parameters(), a0 = m.ea().parameters(), c0 = m.ec().parameters();
  const double k0 = m.bias();
  const double e = m.update(c, a, r);
  EXPECT_NEAR(e, e_expect, 1e-14);
  EXPECT_LT((m.f().parameters() - f0 - eta_d * gf).norm(), 1e-13);
  EXPECT_LT((m.h().parameters() - h0 - eta_d * gh).norm(), 1e-13);
  EXPECT_LT((m.ea().parameters() - a0 - eta_c * gea).norm(), 1e-13);
  EXPECT_LT((m.ec().parameters() - c0 - eta_c * gec).norm(), 1e-13);
  EXPECT_NEAR(m.bias() - k0, eta_c * e_expect, 1e-15);
}

TEST(OnlineLGA, LearnsAToyDistanceReward) {
  // r = -||c_(0:2) - a||^2: the error must fall well below the reward's spread.
  OnlineLGAParams p = small_params(0.0);
  p.eta_d = 0.05;
  p.eta_c = 0.02;
  p.init_sd = 0.1;
  OnlineLGA m(p);
  lga::RandomStream rng(5);
  double first = 0, last = 0;
  const int n = 30000;
  for (int t = 0; t < n; ++t) {
    Vector c(3), a(2);
    for (Index i = 0; i < 3; ++i) c[i] = rng.uniform(-1, 1);
    for (Index i = 0; i < 2; ++i) a[i] = rng.uniform(-1, 1);
    const double r = -(c.head(2) - a).squaredNorm();
    const double e = m.update(c, a, r);
    if (t < 1000) first += e * e;
    if (t >= n - 1000) last += e * e;
  }
  EXPECT_LT(last, 0.1 * first) << "first " << first / 1000 << " last " << last / 1000;
}

TEST(OnlineLGA, BatchedCallsEqualSingleCalls) {
  OnlineLGA m = trained(0.05);
  lga::RandomStream rng(6);
  RowMatrix C(7, 3), A(7, 2);
  for (Index i = 0; i < 7; ++i) {
    C.row(i) = randn(rng, 3).transpose();
    A.row(i) = randn(rng, 2).transpose();
  }
  const RowMatrix G = m.goals(C), X = m.outcomes(A);
  const Vector P = m.predict_many(C, A);
  for (Index i = 0; i < 7; ++i) {
    EXPECT_EQ(Vector(G.row(i).transpose()), m.goal(C.row(i).transpose()));
    EXPECT_EQ(Vector(X.row(i).transpose()), m.outcome(A.row(i).transpose()));
    EXPECT_EQ(P[i], m.predict(C.row(i).transpose(), A.row(i).transpose()));
  }
  OnlineLGA m2 = OnlineLGA::from_bytes(m.to_bytes());
  Vector R = randn(rng, 7);
  const Vector E = m.update_many(C, A, R);
  for (Index i = 0; i < 7; ++i) EXPECT_EQ(E[i], m2.update(C.row(i).transpose(), A.row(i).transpose(), R[i]));
  EXPECT_TRUE(m == m2);
}

TEST(OnlineLGA, SaveLoadContinuesBitIdentically) {
  OnlineLGA m(OnlineLGAParams{});  // the paper's dimensions and rates
  lga::RandomStream rng(7);
  for (int t = 0; t < 500; ++t) m.update(randn(rng, 6, 0.5), randn(rng, 3, 0.8), rng.uniform());
  lga::ByteWriter w;
  m.save(w);
  const std::string blob = w.str();
  OnlineLGA c;
  lga::ByteReader r(blob, "checkpoint");
  c.load(r);
  EXPECT_TRUE(r.at_end());
  EXPECT_TRUE(c == m);
  for (int t = 0; t < 500; ++t) {
    Vector cc = randn(rng, 6, 0.5), aa = randn(rng, 3, 0.8);
    const double rr = rng.uniform();
    ASSERT_EQ(m.update(cc, aa, rr), c.update(cc, aa, rr));
  }
  EXPECT_EQ(m.to_bytes(), c.to_bytes());
  EXPECT_THROW(OnlineLGA::from_bytes(blob.substr(0, blob.size() - 9)), std::invalid_argument);
}

TEST(OnlineLGA, BadParametersRaise) {
  OnlineLGAParams p;
  p.radius_f = 0;
  EXPECT_THROW(OnlineLGA{p}, std::invalid_argument);
  p = OnlineLGAParams{};
  p.latent_dim = 0;
  EXPECT_THROW(OnlineLGA{p}, std::invalid_argument);
  p = OnlineLGAParams{};
  p.eta_d = -1;
  EXPECT_THROW(OnlineLGA{p}, std::invalid_argument);
  OnlineLGA m;
  try {
    m.update(Vector::Zero(5), Vector::Zero(3), 0.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("context_dim = 6, got 5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(m.update(Vector::Zero(6), Vector::Zero(3), NAN), std::invalid_argument);
  EXPECT_THROW(m.goals(RowMatrix::Zero(2, 3)), std::invalid_argument);
  // A latent dimension other than 2 is allowed.
  p = OnlineLGAParams{};
  p.latent_dim = 3;
  OnlineLGA m3(p);
  m3.update(Vector::Zero(6), Vector::Zero(3), 0.5);
  EXPECT_EQ(m3.goal(Vector::Zero(6)).size(), 3);
}

// The replay memo (consolidation's neighbour-set reuse) changes no bit: the same updates with and
// without it, over passes that insert models (memo cleared), reuse slots, prime a slot with
// another input, and reuse one memo for a different model.
TEST(OnlineLGA, ReplayMemoGivesBitIdenticalUpdates) {
  OnlineLGA plain = trained(0.05), memod = plain;
  lga::RandomStream rng(11);
  const Index n = 150;
  std::vector<Vector> C, A;
  std::vector<double> R;
  for (Index i = 0; i < n; ++i) {
    // Wider than the training data: the first pass inserts models in every map.
    C.push_back(randn(rng, 3, 1.2));
    A.push_back(randn(rng, 2, 1.2));
    R.push_back(-(C.back().head(2) - A.back()).squaredNorm() + 0.3);
  }
  const Index models_before = plain.ec().size();
  OnlineLGA::ReplayMemo memo;
  memo.reset(n);
  std::vector<Index> order(n);
  for (int pass = 0; pass < 4; ++pass) {
    for (Index k = 0; k < n; ++k) order[k] = k;
    for (Index k = n - 1; k > 0; --k) std::swap(order[k], order[rng.below(static_cast<std::uint64_t>(k + 1))]);
    for (Index k = 0; k < n; ++k) {
      const Index s = order[k];
      if (k + 1 < n) memo.prefetch(order[k + 1]);
      const double e0 = plain.update(C[s], A[s], R[s]);
      const double e1 = memod.update(C[s], A[s], R[s], memo, s);
      ASSERT_EQ(e0, e1) << "pass " << pass << " sample " << s;
    }
    EXPECT_EQ(plain.to_bytes(), memod.to_bytes()) << "after pass " << pass;
  }
  EXPECT_GT(plain.ec().size(), models_before);  // the insertion path was exercised
  EXPECT_EQ(memo.ec.filled(), n);               // every slot holds an entry after the last pass
  EXPECT_EQ(memo.h.filled(), n);
  // A slot primed with another input is refilled, not misused.
  const Vector c2 = randn(rng, 3, 0.5), a2 = randn(rng, 2, 0.5);
  EXPECT_EQ(plain.update(c2, a2, 0.1), memod.update(c2, a2, 0.1, memo, 0));
  EXPECT_EQ(plain.update(C[0], A[0], R[0]), memod.update(C[0], A[0], R[0], memo, 0));
  EXPECT_EQ(plain.to_bytes(), memod.to_bytes());
  // The same memo with a model of other centres: emptied, then correct.
  OnlineLGA other(small_params(0.0)), other_memod = other;
  for (Index k = 0; k < n; ++k) {
    ASSERT_EQ(other.update(C[k], A[k], R[k]), other_memod.update(C[k], A[k], R[k], memo, k));
  }
  EXPECT_EQ(other.to_bytes(), other_memod.to_bytes());
  // Bad slots are refused with the range in the message.
  try {
    memod.update(C[0], A[0], R[0], memo, n);
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("slot 150 out of range [0, 150)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(memo.reset(-1), std::invalid_argument);
}

// A memo entry is tied to the map's centres: a map replaced by one with other centres of the same
// count (a load) does not see the first map's entries.
TEST(OnlineLGA, ReplayMemoDetectsReplacedCentres) {
  lga::LocalLinearMap m1(2, 1, 0.5), m2(2, 1, 0.5);
  const lga::RowMatrix M = lga::RowMatrix::Constant(1, 2, 0.5);
  for (int k = 0; k < 3; ++k) {
    m1.add_model(Vector::Constant(2, 0.2 * k), Vector::Constant(1, 1.0 * k), M);
    m2.add_model(Vector::Constant(2, 0.2 * k + 0.05), Vector::Constant(1, 1.0 * k), M);
  }
  lga::LocalLinearMap::NeighbourMemo memo(1);
  const Vector x = Vector::Constant(2, 0.15);
  lga::LocalLinearMap replaced = m1;
  replaced.prime(x, memo, 0);
  const Vector y1 = replaced.predict(x);
  EXPECT_EQ(y1, m1.predict(x));
  replaced = lga::LocalLinearMap::from_bytes(m2.to_bytes());
  replaced.prime(x, memo, 0);
  const Vector y2 = replaced.predict(x);
  EXPECT_EQ(y2, m2.predict(x));
  EXPECT_NE(y1, y2);
  EXPECT_EQ(memo.filled(), 1);
}

// replay() is the consolidation loop: the same updates in the same shuffled orders as a
// hand-written loop of plain updates with the same random stream, bit for bit, and the mean e^2.
TEST(OnlineLGA, ReplayIsTheShuffledLoopOfPlainUpdates) {
  OnlineLGA fast = trained(0.05), plain = fast;
  lga::RandomStream data(21);
  const Index n = 120, passes = 3;
  RowMatrix C(n, 3), A(n, 2);
  Vector R(n);
  for (Index i = 0; i < n; ++i) {
    C.row(i) = randn(data, 3, 0.8).transpose();
    A.row(i) = randn(data, 2, 0.8).transpose();
    R[i] = -(C.row(i).head(2) - A.row(i)).squaredNorm() + 0.3;
  }
  lga::RandomStream rng_fast(4), rng_plain(4);
  OnlineLGA::ReplayMemo memo;
  std::vector<Index> order;
  const double mse = fast.replay(C, A, R, passes, rng_fast, memo, order);
  double sse = 0.0;
  std::vector<Index> ord(n);
  for (Index pass = 0; pass < passes; ++pass) {
    for (Index k = 0; k < n; ++k) ord[k] = k;
    for (Index k = n - 1; k > 0; --k) std::swap(ord[k], ord[rng_plain.below(static_cast<std::uint64_t>(k + 1))]);
    for (Index k = 0; k < n; ++k) {
      const double e = plain.update(C.row(ord[k]).transpose(), A.row(ord[k]).transpose(), R[ord[k]]);
      sse += e * e;
    }
  }
  EXPECT_EQ(fast.to_bytes(), plain.to_bytes());
  EXPECT_EQ(mse, sse / static_cast<double>(n * passes));
  EXPECT_EQ(rng_fast, rng_plain);  // the stream advanced alike
  // A memo over its budget stores what fits and gathers the rest: the same updates.
  OnlineLGA small = trained(0.05), plain2 = small;
  lga::RandomStream rs(9), rp(9);
  OnlineLGA::ReplayMemo tight;
  tight.set_max_entries(200);
  std::vector<Index> order2;
  const double mse_small = small.replay(C, A, R, passes, rs, tight, order2);
  OnlineLGA::ReplayMemo roomy;
  EXPECT_EQ(mse_small, plain2.replay(C, A, R, passes, rp, roomy, order2));
  EXPECT_EQ(small.to_bytes(), plain2.to_bytes());
  EXPECT_GT(tight.ec.filled(), 0);
  EXPECT_LT(tight.ec.filled(), n);
  EXPECT_LE(tight.ec.entries(), std::size_t(200));
  EXPECT_EQ(roomy.ec.filled(), n);
  EXPECT_EQ(fast.replay(C.topRows(0), A.topRows(0), R.head(0), passes, rng_fast, memo, order), 0.0);
  EXPECT_THROW(fast.replay(C, A, R, -1, rng_fast, memo, order), std::invalid_argument);
  EXPECT_THROW(fast.replay(C, A.topRows(3), R, 1, rng_fast, memo, order), std::invalid_argument);
}

// Consecutive replays with one memo keep the entries of unchanged rows (prepare), and the updates
// stay those of a fresh memo each time: over replays that change some rows, insert models (all
// entries dropped by the fingerprint) and change the buffer's size (reset).
TEST(OnlineLGA, ReplayKeepsTheMemoOfUnchangedRows) {
  OnlineLGA kept = trained(0.05), fresh = kept;
  lga::RandomStream data(31), rk(5), rf(5);
  const Index n = 100, passes = 2;
  RowMatrix C(n, 3), A(n, 2);
  Vector R(n);
  const auto sample = [&](Index i, double sd) {
    C.row(i) = randn(data, 3, sd).transpose();
    A.row(i) = randn(data, 2, sd).transpose();
    R[i] = -(C.row(i).head(2) - A.row(i)).squaredNorm() + 0.3;
  };
  for (Index i = 0; i < n; ++i) sample(i, 0.6);
  OnlineLGA::ReplayMemo memo;
  std::vector<Index> order;
  for (int round = 0; round < 6; ++round) {
    const Index models = kept.ec().size();
    const std::size_t before = memo.ec.entries();
    OnlineLGA::ReplayMemo once;
    const Index rows = round == 4 ? n / 2 : n;  // round 4: a smaller buffer (reset)
    const double mk = kept.replay(C.topRows(rows), A.topRows(rows), R.head(rows), passes, rk, memo, order);
    const double mf = fresh.replay(C.topRows(rows), A.topRows(rows), R.head(rows), passes, rf, once, order);
    ASSERT_EQ(mk, mf) << "round " << round;
    ASSERT_EQ(kept.to_bytes(), fresh.to_bytes()) << "round " << round;
    // Rounds 1 and 2 changed 10 rows and inserted no model: the kept memo holds the 10 old entries
    // besides the current ones (a fresh memo: the current ones only).
    if (round == 1 || round == 2) {
      ASSERT_EQ(kept.ec().size(), models);
      EXPECT_GT(memo.ec.entries(), once.ec.entries());
      EXPECT_GT(memo.ec.entries(), before);
    }
    for (Index i = 0; i < 10; ++i) sample(i, round == 2 ? 2.0 : 0.6);  // round 3: new models (wide rows)
  }
  EXPECT_EQ(memo.ec.slots(), n);
  EXPECT_THROW(memo.prepare(-1), std::invalid_argument);
}
