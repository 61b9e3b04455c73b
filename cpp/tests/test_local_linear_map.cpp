// LocalLinearMap: output/Jacobian against finite differences, insertion invariance, parameter
// derivatives, neighbour search against brute force, far-field behaviour, save/load, bad input.
// Also the ByteWriter/ByteReader and RandomStream utilities it relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "lga/byte_stream.hpp"
#include "lga/online/local_linear_map.hpp"
#include "lga/random_stream.hpp"
#include "test_helpers.hpp"

using lga::Index;
using lga::LocalLinearMap;
using lga::RowMatrix;
using lga::Vector;
using lga_test::randm;
using lga_test::randn;

namespace {

// A map with n models at centres uniform in [-w, w]^din and random parameters.
LocalLinearMap random_map(Index din, Index dout, double r, Index n, double w, std::uint64_t seed, double cutoff = 3.0) {
  lga::RandomStream rng(seed);
  LocalLinearMap m(din, dout, r, cutoff);
  for (Index k = 0; k < n; ++k) {
    Vector c(din);
    for (Index i = 0; i < din; ++i) c[i] = rng.uniform(-w, w);
    m.add_model(c, randn(rng, dout), randm(rng, dout, din));
  }
  return m;
}

// Independent reference: y(x) = sum_k phi_k (o_k + M_k (x - c_k)) over all models.
Vector reference_output(const LocalLinearMap& m, const Vector& x) {
  const Index n = m.size();
  Vector z(n);
  for (Index k = 0; k < n; ++k) z[k] = -(x - m.centre(k)).squaredNorm() / (m.radius() * m.radius());
  const double zmax = z.maxCoeff();
  Vector b = (z.array() - zmax).exp();
  b /= b.sum();
  Vector y = Vector::Zero(m.output_dim());
  for (Index k = 0; k < n; ++k) y += b[k] * (m.offset(k) + m.matrix(k) * (x - m.centre(k)));
  return y;
}

}  // namespace

TEST(ByteStream, RoundTripAndTruncation) {
  lga::ByteWriter w;
  w.put<std::int32_t>(-7);
  w.put<double>(3.25);
  w.put_string("hello");
  Eigen::MatrixXd M(2, 3);
  M << 1, 2, 3, 4, 5, 6;
  w.put_eigen(M);
  std::mt19937_64 e(42);
  e.discard(5);
  w.put_rng(e);
  const std::string s = w.str();
  lga::ByteReader r(s, "test");
  EXPECT_EQ(r.get<std::int32_t>("i"), -7);
  EXPECT_EQ(r.get<double>("d"), 3.25);
  EXPECT_EQ(r.get_string("s"), "hello");
  EXPECT_EQ(r.get_eigen("M"), M);
  std::mt19937_64 e2;
  r.get_rng(e2, "rng");
  EXPECT_EQ(e2, e);
  EXPECT_TRUE(r.at_end());
  const std::string cut = s.substr(0, s.size() - 3);
  lga::ByteReader r2(cut, "test");
  r2.get<std::int32_t>("i");
  r2.get<double>("d");
  r2.get_string("s");
  r2.get_eigen("M");
  try {
    r2.get_rng(e2, "rng");
    FAIL() << "truncated read did not throw";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("truncated"), std::string::npos) << ex.what();
    EXPECT_NE(std::string(ex.what()).find("'rng'"), std::string::npos) << ex.what();
  }
}

TEST(RandomStream, MomentsAndSaveLoadContinuesIdentically) {
  lga::RandomStream a(7);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = a.normal();
    s += v;
    s2 += v * v;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform();
    ASSERT_TRUE(u >= 0 && u < 1);
    ASSERT_LT(a.below(5), 5u);
  }
  lga::ByteWriter w;
  a.save(w);
  lga::RandomStream b(0);
  const std::string blob = w.str();
  lga::ByteReader r(blob, "rng");
  b.load(r);
  EXPECT_TRUE(a == b);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.normal(), b.normal());
  EXPECT_THROW(a.below(0), std::invalid_argument);
}

TEST(LocalLinearMap, OutputMatchesReferenceFormula) {
  // cutoff so large that every model contributes: the exact formula.
  LocalLinearMap m = random_map(3, 2, 0.7, 40, 1.0, 1, 1e3);
  lga::RandomStream rng(2);
  for (int t = 0; t < 20; ++t) {
    Vector x = randn(rng, 3);
    EXPECT_LT((m.predict(x) - reference_output(m, x)).norm(), 1e-12);
    EXPECT_LT((m.predict_exact(x) - reference_output(m, x)).norm(), 1e-12);
    EXPECT_NEAR(m.weights(x).sum(), 1.0, 1e-12);
  }
}

TEST(LocalLinearMap, JacobianMatchesFiniteDifferences) {
  for (double cutoff : {1e3, 3.0}) {
    LocalLinearMap m = random_map(3, 2, 0.5, 60, 1.0, 3, cutoff);
    lga::RandomStream rng(4);
    for (int t = 0; t < 10; ++t) {
      // At a centre plus a small offset: a nearest centre within r, so the neighbour set is stable
      // under the finite-difference steps.
      Vector x = m.centre(t) + randn(rng, 3, 0.1);
      RowMatrix J = m.jacobian(x);
      const double h = 1e-6;
      for (Index i = 0; i < 3; ++i) {
        Vector xp = x, xm = x;
        xp[i] += h;
        xm[i] -= h;
        Vector fd = (m.predict(xp) - m.predict(xm)) / (2 * h);
        EXPECT_LT((fd - J.col(i)).norm(), 1e-6 * (1 + fd.norm())) << "cutoff " << cutoff << " i " << i;
      }
    }
  }
}

TEST(LocalLinearMap, InsertionKeepsValueAndSlope) {
  LocalLinearMap m = random_map(2, 3, 0.3, 15, 1.0, 5, 1e3);
  lga::RandomStream rng(6);
  int inserted = 0;
  for (int t = 0; t < 30; ++t) {
    Vector x = randn(rng, 2, 0.8);
    const Vector y0 = m.predict(x);
    const RowMatrix J0 = m.jacobian(x);
    const Index n0 = m.size();
    const bool added = m.ensure_model(x);
    EXPECT_EQ(added, m.size() == n0 + 1);
    inserted += added;
    EXPECT_LT((m.predict(x) - y0).norm(), 1e-12 * (1 + y0.norm()));
    EXPECT_LT((m.jacobian(x) - J0).norm(), 1e-10 * (1 + J0.norm()));
    EXPECT_LE(m.nearest_distance(x), 0.3);
  }
  EXPECT_GT(inserted, 3);
  // With the default cutoff, the change is bounded by the truncation (kernels < e^-8 of the largest).
  LocalLinearMap d = random_map(2, 3, 0.3, 15, 1.0, 5, 3.0);
  for (int t = 0; t < 30; ++t) {
    Vector x = randn(rng, 2, 0.8);
    const Vector y0 = d.predict(x);
    d.ensure_model(x);
    EXPECT_LT((d.predict(x) - y0).norm(), 1e-2 * (1 + y0.norm()));
  }
}

TEST(LocalLinearMap, ParameterDerivativesMatchFiniteDifferences) {
  LocalLinearMap m = random_map(3, 2, 0.6, 12, 0.8, 7, 3.0);
  lga::RandomStream rng(8);
  Vector x = m.centre(3) + randn(rng, 3, 0.1);
  Vector u = randn(rng, 2);
  Vector theta = m.parameters();
  Vector g = m.parameter_gradient(x, u);  // (dy/dtheta)^T u
  ASSERT_EQ(g.size(), theta.size());
  for (Index p = 0; p < theta.size(); ++p) {
    Vector tp = theta, tm = theta;
    tp[p] += 1e-5;
    tm[p] -= 1e-5;
    m.set_parameters(tp);
    const double fp = u.dot(m.predict(x));
    m.set_parameters(tm);
    const double fm = u.dot(m.predict(x));
    EXPECT_NEAR((fp - fm) / 2e-5, g[p], 1e-8) << "parameter " << p;
  }
  m.set_parameters(theta);
  // update(x, u, eta) adds eta (dy/dtheta)^T u when no model is inserted.
  const Index n0 = m.size();
  m.update(x, u, 0.3);
  ASSERT_EQ(m.size(), n0);
  EXPECT_LT((m.parameters() - (theta + 0.3 * g)).norm(), 1e-14 * (1 + theta.norm()));
}

TEST(LocalLinearMap, FarFromEveryCentreIsAProperConvexCombination) {
  LocalLinearMap m = random_map(2, 1, 0.05, 30, 1.0, 9, 3.0);
  Vector x(2);
  x << 1e4, -3e4;  // every exp(-d^2/r^2) underflows to 0
  const Vector y = m.predict(x);
  EXPECT_TRUE(y.allFinite());
  const Vector w = m.weights(x);
  EXPECT_NEAR(w.sum(), 1.0, 1e-12);
  EXPECT_TRUE((w.array() >= 0).all());
  EXPECT_TRUE(m.jacobian(x).allFinite());
  // Far away the nearest centre dominates: y is its linear model.
  Index kmin = 0;
  for (Index k = 0; k < m.size(); ++k)
    if ((x - m.centre(k)).norm() < (x - m.centre(kmin)).norm()) kmin = k;
  EXPECT_NEAR(w[kmin], 1.0, 1e-9);
}

TEST(LocalLinearMap, NeighbourSearchModesAgreeWithBruteForce) {
  // 6-D, r = 0.5 (the e^_c setting) and 3-D at r = 0.25 (f^): every search mode finds the same
  // model set as the brute-force scan, so outputs agree to rounding; against the exact sum over
  // all models the difference is the documented truncation (kernels beyond 3r).
  struct Case {
    Index din;
    double r, w;
    Index n;
  };
  for (const Case& cs : {Case{6, 0.5, 1.5, 1500}, Case{3, 0.25, 1.5, 1500}, Case{2, 0.06, 1.0, 800}}) {
    LocalLinearMap m = random_map(cs.din, 2, cs.r, cs.n, cs.w, 11, 3.0);
    lga::RandomStream rng(12);
    double max_trunc = 0;
    for (int t = 0; t < 40; ++t) {
      Vector x = (t % 2 == 0) ? Vector(m.centre(t) + randn(rng, cs.din, 0.3 * cs.r)) : randn(rng, cs.din, cs.w);
      m.set_neighbour_search(LocalLinearMap::NeighbourSearch::Brute);
      const Vector yb = m.predict(x);
      const auto nb = m.neighbours(x);
      for (auto mode : {LocalLinearMap::NeighbourSearch::Auto, LocalLinearMap::NeighbourSearch::OccupiedCells,
                        LocalLinearMap::NeighbourSearch::NeighbourCells}) {
        m.set_neighbour_search(mode);
        EXPECT_EQ(m.neighbours(x), nb) << "din " << cs.din << " mode " << int(mode);
        EXPECT_LT((m.predict(x) - yb).norm(), 1e-12 * (1 + yb.norm()));
      }
      max_trunc = std::max(max_trunc, (yb - m.predict_exact(x)).norm());
    }
    EXPECT_LT(max_trunc, 1e-2) << "din " << cs.din;
    EXPECT_GT(m.n_cells(), 1);
  }
}

TEST(LocalLinearMap, InitialStates) {
  LocalLinearMap m(3, 2, 0.5);
  Vector v(2);
  v << 1.5, -2.0;
  m.set_init(v, 0.0, 0);
  Vector x = Vector::Zero(3);
  EXPECT_EQ(m.size(), 0);
  EXPECT_EQ(m.predict(x), v);  // empty map: the constant
  EXPECT_TRUE(m.jacobian(x).isZero());
  EXPECT_TRUE(m.ensure_model(x));
  EXPECT_EQ(m.offset(0), v);
  EXPECT_TRUE(m.matrix(0).isZero());
  // Random first model: o = init + N(0, sd^2), M ~ N(0, sd^2), reproducible from the seed.
  LocalLinearMap a(3, 2, 0.5), b(3, 2, 0.5);
  a.set_init(v, 0.01, 5);
  b.set_init(v, 0.01, 5);
  a.ensure_model(x);
  b.ensure_model(x);
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_GT((a.offset(0) - v).norm(), 0);
  EXPECT_LT((a.offset(0) - v).norm(), 0.1);
  EXPECT_GT(a.matrix(0).norm(), 0);
  EXPECT_LT(a.matrix(0).norm(), 0.1);
}

TEST(LocalLinearMap, TrainConvergesOnALinearTarget) {
  LocalLinearMap m(2, 1, 0.4);
  lga::RandomStream rng(13);
  auto target = [](const Vector& x) { return Vector::Constant(1, 0.5 + 2.0 * x[0] - x[1]); };
  for (int t = 0; t < 20000; ++t) {
    Vector x(2);
    x << rng.uniform(-1, 1), rng.uniform(-1, 1);
    m.train(x, target(x), 0.3);
  }
  double err = 0;
  for (int t = 0; t < 100; ++t) {
    Vector x(2);
    x << rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9);
    err = std::max(err, std::abs(m.predict(x)[0] - target(x)[0]));
  }
  EXPECT_LT(err, 0.05);
  EXPECT_GT(m.size(), 5);
}

TEST(LocalLinearMap, SaveLoadContinuesBitIdentically) {
  LocalLinearMap m(3, 2, 0.3);
  m.set_init(Vector::Zero(2), 0.01, 3);
  lga::RandomStream rng(14);
  for (int t = 0; t < 300; ++t) m.update(randn(rng, 3, 0.7), randn(rng, 2), 0.1);
  LocalLinearMap c = LocalLinearMap::from_bytes(m.to_bytes());
  EXPECT_TRUE(c == m);
  for (int t = 0; t < 300; ++t) {
    Vector x = randn(rng, 3, 0.7), u = randn(rng, 2);
    m.update(x, u, 0.1);
    c.update(x, u, 0.1);
  }
  EXPECT_TRUE(c == m);
  EXPECT_EQ(c.to_bytes(), m.to_bytes());
  const std::string blob = m.to_bytes();
  EXPECT_THROW(LocalLinearMap::from_bytes(blob.substr(0, blob.size() / 2)), std::invalid_argument);
  EXPECT_THROW(LocalLinearMap::from_bytes("garbage"), std::invalid_argument);
  EXPECT_THROW(LocalLinearMap::from_bytes(blob + "x"), std::invalid_argument);
}

TEST(LocalLinearMap, BadParametersRaise) {
  EXPECT_THROW(LocalLinearMap(0, 1, 0.5), std::invalid_argument);
  EXPECT_THROW(LocalLinearMap(2, 0, 0.5), std::invalid_argument);
  EXPECT_THROW(LocalLinearMap(2, 1, 0.0), std::invalid_argument);
  EXPECT_THROW(LocalLinearMap(2, 1, -1.0), std::invalid_argument);
  EXPECT_THROW(LocalLinearMap(2, 1, NAN), std::invalid_argument);
  EXPECT_THROW(LocalLinearMap(2, 1, 0.5, 1.0), std::invalid_argument);
  LocalLinearMap m(2, 1, 0.5);
  try {
    m.predict(Vector::Zero(3));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("input_dim = 2, got 3"), std::string::npos) << e.what();
  }
  Vector bad = Vector::Zero(2);
  bad[1] = NAN;
  EXPECT_THROW(m.update(bad, Vector::Zero(1), 0.1), std::invalid_argument);
  EXPECT_THROW(m.update(Vector::Zero(2), Vector::Zero(2), 0.1), std::invalid_argument);
  EXPECT_THROW(m.centre(0), std::out_of_range);
  EXPECT_THROW(m.set_init(Vector::Zero(1), -1.0, 0), std::invalid_argument);
}

// The fixed-shape kernels (e^_c's 6 -> 1 with four models per vector, the others unrolled) against
// the formula written out one model at a time with the operations of the header's definition, in
// the brute-force search's candidate order (ascending index): y, o_k and M_k agree bit for bit.
// 4 -> 2 takes the generic loop, whose rounding is the compiler's: agreement to 1e-14 there. The
// unrolled kernels' a·b + c are fused only where the target has FMA (-march=native on an FMA
// machine); a build without it (the sanitizer build, portable wheels) rounds them separately, so
// there too the agreement is to 1e-14.
TEST(LocalLinearMap, KernelsMatchTheOneModelAtATimeFormulaBitForBit) {
#if defined(__FMA__)
  constexpr bool kFusedMultiplyAdd = true;
#else
  constexpr bool kFusedMultiplyAdd = false;
#endif
  const std::vector<std::pair<Index, Index>> shapes = {{6, 1}, {3, 2}, {6, 2}, {3, 1}, {2, 3}, {4, 2}};
  for (const auto& [din, dout] : shapes) {
    const bool fixed = din != 4 && kFusedMultiplyAdd;
    for (Index n : {1, 5, 203}) {  // fewer than, and not a multiple of, four contributing models
      LocalLinearMap m = random_map(din, dout, 0.6, n, 1.0, 40 + din + n);
      m.set_neighbour_search(LocalLinearMap::NeighbourSearch::Brute);
      lga::RandomStream rng(7 + n);
      for (int t = 0; t < 10; ++t) {
        // x within r of a centre: the update inserts no model.
        const Vector x = m.centre(rng.below(static_cast<std::uint64_t>(n))) + randn(rng, din, 0.1);
        const std::vector<Index> nb = m.neighbours(x);
        const Vector phi = m.weights(x);
        Vector y = Vector::Zero(dout);
        for (Index k : nb) {
          const Vector c = m.centre(k), o = m.offset(k);
          const RowMatrix M = m.matrix(k);
          for (Index a = 0; a < dout; ++a) {
            double v = o[a];
            for (Index i = 0; i < din; ++i) v = std::fma(M(a, i), x[i] - c[i], v);  // y_k = o_k + M_k (x - c_k)
            y[a] = std::fma(phi[k], v, y[a]);                                       // y += phi_k y_k
          }
        }
        const Vector got = m.predict(x);
        for (Index a = 0; a < dout; ++a) {
          if (fixed)
            ASSERT_EQ(got[a], y[a]) << din << "->" << dout << " n=" << n;
          else
            ASSERT_NEAR(got[a], y[a], 1e-14 * (1 + std::abs(y[a])));
        }
        // Update: o_k += eta phi_k u, M_k += eta phi_k u (x - c_k)^T, element by element.
        const Vector u = randn(rng, dout);
        const double eta = 0.3;
        LocalLinearMap ref = m;
        for (Index k : nb) {
          const Vector c = m.centre(k);
          Vector o = m.offset(k);
          RowMatrix M = m.matrix(k);
          for (Index a = 0; a < dout; ++a) {
            const double sa = (eta * phi[k]) * u[a];
            o[a] += sa;
            for (Index i = 0; i < din; ++i) M(a, i) = std::fma(sa, x[i] - c[i], M(a, i));
          }
          ref.set_model(k, o, M);
        }
        m.update(x, u, eta);
        ASSERT_EQ(m.size(), ref.size());
        if (fixed)
          ASSERT_TRUE(m == ref) << din << "->" << dout << " n=" << n;
        else
          ASSERT_LT((m.parameters() - ref.parameters()).cwiseAbs().maxCoeff(), 1e-14);
      }
    }
  }
}
