#include "lga/reaching/object_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lga/byte_stream.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kTol = 1e-12;
constexpr int kMaxTries = 100000;

// Angle of p mapped into [lo, lo + 2 pi).
double angle_from(const Eigen::Vector2d& p, double lo) {
  double a = std::atan2(p.y(), p.x());
  a = lo + std::fmod(std::fmod(a - lo, kTwoPi) + kTwoPi, kTwoPi);
  return a;
}
}  // namespace

void ObjectMotionParams::validate() const {
  require(std::isfinite(r_min) && r_min >= 0.0, "ObjectMotion: r_min must be finite and >= 0, got ", r_min);
  require(std::isfinite(r_max) && r_max > r_min, "ObjectMotion: r_max must be finite and > r_min (", r_min, "), got ",
          r_max);
  require(std::isfinite(angle_min) && std::isfinite(angle_max) && angle_max > angle_min,
          "ObjectMotion: angle_max must be > angle_min, got angle_min=", angle_min, ", angle_max=", angle_max);
  require(angle_max - angle_min <= kTwoPi + 1e-12, "ObjectMotion: angle range must be <= 2 pi, got ",
          angle_max - angle_min);
  require(std::isfinite(speed) && speed > 0.0, "ObjectMotion: speed must be finite and > 0, got ", speed);
  require(std::isfinite(angle_exponent) && angle_exponent > 0.0,
          "ObjectMotion: angle_exponent must be finite and > 0, got ", angle_exponent);
  require(speed < r_max - r_min + (r_max + r_min) * (angle_max - angle_min),
          "ObjectMotion: speed is larger than the region, got ", speed);
}

ObjectMotion::ObjectMotion(const ObjectMotionParams& params, std::uint64_t seed) : params_(params), rng_(seed) {
  params_.validate();
  pos_ = draw_point();
  draw_target();
}

bool ObjectMotion::contains(const Point& p) const {
  const double r = p.norm();
  if (r < params_.r_min - kTol || r > params_.r_max + kTol) return false;
  if (params_.angle_max - params_.angle_min >= kTwoPi - 1e-12) return true;
  const double a = angle_from(p, params_.angle_min - kTol);
  return a <= params_.angle_max + kTol;
}

bool ObjectMotion::segment_inside(const Point& p, const Point& q) const {
  if (!contains(p) || !contains(q)) return false;
  // Radius: |p + t (q - p)| is convex in t, so its maximum is at an endpoint; its minimum is at the
  // orthogonal projection of the origin when that lies inside the segment.
  const Point d = q - p;
  const double dd = d.squaredNorm();
  if (dd > 0.0) {
    const double t = std::clamp(-p.dot(d) / dd, 0.0, 1.0);
    if ((p + t * d).norm() < params_.r_min - kTol) return false;
  }
  // Angle: a sector of opening <= pi is convex (endpoints inside -> segment inside). Otherwise the
  // segment leaves the sector iff it crosses one of the two boundary rays; check them.
  const double open = params_.angle_max - params_.angle_min;
  if (open <= kTwoPi / 2 + 1e-12 || open >= kTwoPi - 1e-12) return true;
  for (double ang : {params_.angle_min, params_.angle_max}) {
    const Point u(std::cos(ang), std::sin(ang));
    // Solve p + t d = s u, t in (0, 1), s > 0.
    const double den = d.x() * u.y() - d.y() * u.x();
    if (std::abs(den) < 1e-15) continue;
    const double t = (u.x() * p.y() - u.y() * p.x()) / den;
    const double s = (p.y() * d.x() - p.x() * d.y()) / den;  // (p x d) / (u x d), u x d = -den
    if (t > 1e-9 && t < 1.0 - 1e-9 && s > 0.0) {
      // Crossing a boundary ray strictly inside the segment: the segment leaves the sector unless
      // it merely touches the ray (then both sides are inside; rare, treat as leaving).
      return false;
    }
  }
  return true;
}

ObjectMotion::Point ObjectMotion::draw_point() {
  // Uniform by area: r^2 uniform in [r_min^2, r_max^2], angle uniform.
  const double r2 = rng_.uniform(params_.r_min * params_.r_min, params_.r_max * params_.r_max);
  const double r = std::sqrt(r2);
  if (params_.angle_exponent == 1.0) {
    const double a = rng_.uniform(params_.angle_min, params_.angle_max);
    return Point(r * std::cos(a), r * std::sin(a));
  }
  // phi = mid + half · sign(v) |v|^γ, v ~ U(−1, 1)
  const double v = rng_.uniform(-1.0, 1.0);
  const double mid = 0.5 * (params_.angle_min + params_.angle_max),
               half = 0.5 * (params_.angle_max - params_.angle_min);
  const double a = mid + half * std::copysign(std::pow(std::abs(v), params_.angle_exponent), v);
  return Point(r * std::cos(a), r * std::sin(a));
}

void ObjectMotion::draw_target() {
  for (int i = 0; i < kMaxTries; ++i) {
    const Point t = draw_point();
    if (segment_inside(pos_, t) && (t - pos_).norm() > 1e-9) {
      target_ = t;
      ++targets_;
      return;
    }
  }
  throw std::runtime_error(
      msg("ObjectMotion: no reachable target found in ", kMaxTries, " draws from (", pos_.x(), ", ", pos_.y(), ")"));
}

const ObjectMotion::Point& ObjectMotion::step() {
  double left = params_.speed;  // path length still to travel in this step
  for (int guard = 0; guard < 1000000; ++guard) {
    const Point d = target_ - pos_;
    const double dist = d.norm();
    if (dist > left) {
      pos_ += (left / dist) * d;
      break;
    }
    pos_ = target_;
    left -= dist;
    draw_target();
    if (left <= 0.0) break;
  }
  ++steps_;
  return pos_;
}

// Format 2 added angle_exponent; a format-1 state is one of angle_exponent = 1.
void ObjectMotion::save(ByteWriter& w) const {
  w.put_tag("ObjectMotion/2");
  w.put(params_.r_min);
  w.put(params_.r_max);
  w.put(params_.angle_min);
  w.put(params_.angle_max);
  w.put(params_.speed);
  w.put(params_.angle_exponent);
  rng_.save(w);
  w.put(pos_.x());
  w.put(pos_.y());
  w.put(target_.x());
  w.put(target_.y());
  w.put(steps_);
  w.put(targets_);
}

void ObjectMotion::load(ByteReader& r) {
  const std::string tag = r.get_string("tag");
  if (tag != "ObjectMotion/1" && tag != "ObjectMotion/2")
    r.fail("tag", msg("expected 'ObjectMotion/2', got '", tag.substr(0, 40), "'"));
  ObjectMotionParams p;
  p.r_min = r.get<double>("r_min");
  p.r_max = r.get<double>("r_max");
  p.angle_min = r.get<double>("angle_min");
  p.angle_max = r.get<double>("angle_max");
  p.speed = r.get<double>("speed");
  p.angle_exponent = tag == "ObjectMotion/1" ? 1.0 : r.get<double>("angle_exponent");
  if (p.r_min != params_.r_min || p.r_max != params_.r_max || p.angle_min != params_.angle_min ||
      p.angle_max != params_.angle_max || p.speed != params_.speed || p.angle_exponent != params_.angle_exponent)
    r.fail("params", "the saved ObjectMotion has different parameters");
  RandomStream rng;
  rng.load(r);
  Point pos, tgt;
  pos.x() = r.get<double>("pos");
  pos.y() = r.get<double>("pos");
  tgt.x() = r.get<double>("target");
  tgt.y() = r.get<double>("target");
  const auto steps = r.get<std::int64_t>("steps");
  const auto targets = r.get<std::int64_t>("targets");
  rng_ = rng;
  pos_ = pos;
  target_ = tgt;
  steps_ = steps;
  targets_ = targets;
}

bool ObjectMotion::operator==(const ObjectMotion& o) const {
  return params_.r_min == o.params_.r_min && params_.r_max == o.params_.r_max &&
         params_.angle_min == o.params_.angle_min && params_.angle_max == o.params_.angle_max &&
         params_.speed == o.params_.speed && params_.angle_exponent == o.params_.angle_exponent && rng_ == o.rng_ &&
         pos_ == o.pos_ && target_ == o.target_ && steps_ == o.steps_ && targets_ == o.targets_;
}

}  // namespace lga
