// The moving object of the reaching experiment (paper Sec. V "Procedure": "a continuous movement of
// the object in the visual scene"; docs/design/reaching.md §1).
//
// The object o_t moves on straight segments at constant speed (default 0.02 world units per step)
// between random targets. Targets are drawn uniformly by area in the annulus sector
//     r_min <= |o| <= r_max,  angle_min <= atan2(o_y, o_x) <= angle_max
// (default the upper half-annulus 0.4 ... 0.9, angle 0 ... pi): r = sqrt(U(r_min^2, r_max^2)),
// phi = U(angle_min, angle_max). With angle_exponent γ != 1 the target angle is
// phi = mid + half · sign(v) |v|^γ, v = U(−1, 1) (mid, half: the centre and half-width of the angle
// range): γ < 1 puts more targets near the two ends of the range (density ∝ |v|^(1/γ − 1)), so the
// object visits the ends more often, without changing the radius distribution. A straight segment between two points of
// the annulus can cut through the inner disk |o| < r_min (or, for an angle range wider than pi, leave the sector), so a
// target whose segment from the current position does not stay inside the region is rejected and
// redrawn: the object never leaves the region, and targets are uniform by area among the ones
// visible along a straight line. When a step reaches the target with distance to spare, the next
// target is drawn and the remainder of the step continues towards it (exactly `speed` of path per
// step, a continuous path).
//
// Seeded: the whole motion is a function of the seed; its own RandomStream is part of the state
// (save/load), so a resumed run continues the same path bit for bit.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "lga/random_stream.hpp"
#include "lga/types.hpp"

namespace lga {

class ByteReader;
class ByteWriter;

struct ObjectMotionParams {
  double r_min = 0.4;           // inner radius of the annulus (>= 0)
  double r_max = 0.9;           // outer radius (> r_min)
  double angle_min = 0.0;       // angular range [rad] (angle_min < angle_max,
  double angle_max = kPi;       //  angle_max - angle_min <= 2 pi)
  double speed = 0.02;          // path length per step (> 0)
  double angle_exponent = 1.0;  // γ of the target angle (> 0; 1 = uniform, < 1 favours the ends)

  // Throws std::invalid_argument naming the offending field.
  void validate() const;
};

class ObjectMotion {
 public:
  using Point = Eigen::Vector2d;

  explicit ObjectMotion(const ObjectMotionParams& params = ObjectMotionParams(), std::uint64_t seed = 0);

  const ObjectMotionParams& params() const noexcept { return params_; }
  // o_t: the current object position (starts at a random point of the region).
  const Point& position() const noexcept { return pos_; }
  // The target the object currently moves to.
  const Point& target() const noexcept { return target_; }
  // Number of steps taken and targets drawn so far.
  std::int64_t steps() const noexcept { return steps_; }
  std::int64_t targets_drawn() const noexcept { return targets_; }

  // Advance one step (path length `speed`) and return the new position.
  const Point& step();

  // True when p lies in the region (radius and angle range, with a tolerance of 1e-12).
  bool contains(const Point& p) const;
  // True when the straight segment from p to q stays in the region.
  bool segment_inside(const Point& p, const Point& q) const;

  void save(ByteWriter& w) const;
  void load(ByteReader& r);  // requires equal params (checked)
  bool operator==(const ObjectMotion& o) const;

 private:
  Point draw_point();  // uniform by area in the region
  void draw_target();  // a target whose segment from pos_ stays in the region

  ObjectMotionParams params_;
  RandomStream rng_;
  Point pos_, target_;
  std::int64_t steps_ = 0, targets_ = 0;
};

}  // namespace lga
