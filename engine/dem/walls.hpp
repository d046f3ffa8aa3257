// Walls of the hopper as plain data, with free functions for distance and motion. Every wall
// is described in the x-z plane (2D: the plane of motion; 3D: it extends through the depth y),
// except the flat front and back walls of the 3D slab. Motion is a pure function of time, so
// tests can check that a velocity is the derivative of its position.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace hopperflow::dem {

using Vec2 = Eigen::Vector2d;  // (x, z)

// A straight wall from a to b (a finite segment; its ends act as rounded corners).
struct SegmentWall {
  Vec2 a;
  Vec2 b;
};

// Closest point of the segment to p.
inline Vec2 closest_point(const SegmentWall& w, const Vec2& p) {
  const Vec2 ab = w.b - w.a;
  const double t = std::clamp((p - w.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return w.a + t * ab;
}

// A flat plane y = position facing +y (front) or -y (back): the 3D slab's cohesionless walls.
struct PlaneWallY {
  double position = 0.0;  // m
  double facing = 1.0;    // +1: particles live at y > position; -1: at y < position
};

// An oscillating circle (a cylinder along y in 3D), paper section 3.2:
// r(t) = R + A sin(2 pi f (t - t_start)) for t >= t_start, R before (protruding at rest); or,
// flush at rest, R - A before and R - A cos(2 pi f (t - t_start)) after: the same oscillation
// about R entered at its innermost point, so that radius and velocity are continuous at t_start.
struct Vibrator {
  Vec2 centre;           // m
  double R = 0.0;        // mean radius, m (the radius at rest unless flush_at_rest: R - A)
  double A = 0.0;        // amplitude, m
  double f = 0.0;        // frequency, Hz
  double t_start = 0.0;  // s
  Vec2 inward;           // unit normal of its wall pointing into the hopper
  Vec2 wall_point;       // a point of its wall line (for "inside the hopper" tests)
  bool flush_at_rest = false;
};

inline bool oscillating(const Vibrator& v, double t) {
  return v.f > 0.0 && v.A > 0.0 && t >= v.t_start;
}

inline double radius(const Vibrator& v, double t) {
  if (!oscillating(v, t)) return v.flush_at_rest ? v.R - v.A : v.R;
  const double phase = 2.0 * std::numbers::pi * v.f * (t - v.t_start);
  return v.flush_at_rest ? v.R - v.A * std::cos(phase) : v.R + v.A * std::sin(phase);
}

// dr/dt, m/s: the surface's radial velocity, which the contact law sees.
inline double radial_velocity(const Vibrator& v, double t) {
  if (!oscillating(v, t)) return 0.0;
  const double w = 2.0 * std::numbers::pi * v.f;
  const double phase = w * (t - v.t_start);
  return v.A * w * (v.flush_at_rest ? std::sin(phase) : std::cos(phase));
}

// Largest radius the vibrator can reach, m: R + A whatever f, so that contact lists and the fill
// do not depend on the frequency (a run continued from a checkpoint at t_vib with another f is
// the same run as a fresh one at that f).
inline double max_radius(const Vibrator& v) {
  return v.R + v.A;
}

// True if the point q (m) lies on the hopper side of the vibrator's wall line.
inline bool inside_hopper(const Vibrator& v, const Vec2& q) {
  return (q - v.wall_point).dot(v.inward) >= 0.0;
}

// Where a point stands against a body: the signed distance (negative inside), the body's
// outward normal there (unit, pointing towards the point when outside) and the body's point
// that is nearest (outside) or where the point leaves it fastest (inside).
struct BodyDistance {
  // The part of the body's boundary the point is nearest: the arc, a flat face (on the wall line
  // or the orifice level), the corner where the arc meets a face, or the corner of the two faces.
  enum class Feature { arc, face, arc_corner, face_corner };
  double distance = 0.0;  // m
  Vec2 normal = Vec2::Zero();
  Vec2 point = Vec2::Zero();
  Feature feature = Feature::arc;
  int cut = 0;               // the face, or the arc corner's face: 0 the wall line, 1 the orifice
  double corner_sign = 0.0;  // arc corner: +1 at the chord's upper end along the face, -1 lower
};

// What particles touch of a vibrator of radius R (SPEC section 3): its disc cut by the hopper's
// interior, the half-planes above the orifice level (z >= 0) and on the hopper side of the wall
// line. The body is convex, so its nearest point to a particle is unique and moves continuously
// with the particle and with R: nothing below the orifice or behind the wall is ever pushed, and
// no contact switches on deep inside a growing circle.
class VibratorBody {
 public:
  using Feature = BodyDistance::Feature;

  VibratorBody(const Vibrator& v, double R) : c_(v.centre), R_(R) {
    cuts_[0] = {v.wall_point, v.inward};
    cuts_[1] = {Vec2(0.0, 0.0), Vec2(0.0, 1.0)};  // the orifice level
    for (int k = 0; k < 2; ++k) chords_[k] = chord(cuts_[k], cuts_[1 - k]);
  }

  const Vec2& centre() const { return c_; }
  double radius() const { return R_; }

  BodyDistance distance(const Vec2& q) const {
    const Vec2 d = q - c_;
    const double dc = d.norm();
    const double depth[3] = {R_ - dc, side(cuts_[0], q), side(cuts_[1], q)};
    if (depth[0] >= 0.0 && depth[1] >= 0.0 &&
        depth[2] >= 0.0) {  // inside: leave by the nearest face
      int k = 0;
      for (int j = 1; j < 3; ++j)
        if (depth[j] < depth[k]) k = j;
      BodyDistance b;
      b.distance = -depth[k];
      if (k == 0) {
        b.normal = dc > 0.0 ? Vec2(d / dc) : Vec2(cuts_[0].normal);
      } else {
        b.normal = -cuts_[k - 1].normal;
        b.feature = Feature::face;
        b.cut = k - 1;
      }
      b.point = q + depth[k] * b.normal;
      return b;
    }
    // Outside: the nearest of the nearest points of the arc and of the two flat faces.
    BodyDistance best;
    best.distance = std::numeric_limits<double>::infinity();
    auto consider = [&](const Vec2& p, Feature feature, int cut, double corner_sign) {
      const double dist = (q - p).norm();
      if (dist < best.distance) {
        best.distance = dist, best.point = p;
        best.feature = feature, best.cut = cut, best.corner_sign = corner_sign;
      }
    };
    if (dc > 0.0) {
      const Vec2 p = c_ + (R_ / dc) * d;
      if (side(cuts_[0], p) >= 0.0 && side(cuts_[1], p) >= 0.0) consider(p, Feature::arc, 0, 0.0);
    }
    for (int k = 0; k < 2; ++k) {
      const Chord& ch = chords_[k];
      if (!ch.exists) continue;
      const Vec2 u = tangent(cuts_[k]);
      const double s = std::clamp((q - cuts_[k].point).dot(u), ch.lo, ch.hi);
      Feature feature = Feature::face;
      double sign = 0.0;
      if (s == ch.lo || s == ch.hi) {  // an end of the face: a corner
        const bool upper = s == ch.hi;
        feature =
            (upper ? ch.hi_on_arc : ch.lo_on_arc) ? Feature::arc_corner : Feature::face_corner;
        sign = upper ? 1.0 : -1.0;
      }
      consider(cuts_[k].point + s * u, feature, k, sign);
    }
    if (!std::isfinite(best.distance)) return best;  // an empty body (a circle inside its wall)
    best.normal =
        best.distance > 0.0 ? Vec2((q - best.point) / best.distance) : Vec2(cuts_[0].normal);
    return best;
  }

  // The velocity (m/s) of the body's surface at b.point, seen along b.normal, when the radius
  // changes at dr/dt = rdot (m/s). The boundary moves only along its own normal, at the rate it
  // moves there, so the speed along b.normal is -d(distance)/dt at a fixed point, and the
  // surface has no tangential motion:
  // - the arc dilates: its point p moves at (rdot / r)(p - centre), rdot along the normal;
  // - the flat faces are the static wall line and orifice level: at rest;
  // - where the arc meets a face, the corner slides along the face at
  //   V = (r rdot / half chord) along it (it stays on the circle and on the line), and a contact
  //   there moves at (V . n) n: rdot n at the arc's normal, 0 at the face's, so the velocity is
  //   continuous around the corner; the corner of the two faces is at rest.
  Vec2 surface_velocity(const BodyDistance& b, double rdot) const {
    switch (b.feature) {
      case Feature::arc:
        return R_ > 0.0 ? Vec2((rdot / R_) * (b.point - c_)) : Vec2(Vec2::Zero());
      case Feature::face:
      case Feature::face_corner:
        return Vec2::Zero();
      case Feature::arc_corner: {
        const Chord& ch = chords_[b.cut];
        if (!(ch.half > 0.0)) return Vec2::Zero();
        const Vec2 slide = (b.corner_sign * R_ * rdot / ch.half) * tangent(cuts_[b.cut]);
        return slide.dot(b.normal) * b.normal;
      }
    }
    return Vec2::Zero();
  }

 private:
  struct HalfPlane {
    Vec2 point;   // on the boundary line
    Vec2 normal;  // unit, into the half-plane
  };
  struct Chord {  // the part of a cut line that bounds the body: point + s tangent, s in [lo, hi]
    bool exists = false;
    double lo = 0.0, hi = 0.0;
    double half = 0.0;                        // half the disc's chord on the line, m
    bool lo_on_arc = true, hi_on_arc = true;  // the end is where the arc meets the line
  };

  static double side(const HalfPlane& h, const Vec2& q) { return (q - h.point).dot(h.normal); }
  static Vec2 tangent(const HalfPlane& h) { return Vec2(-h.normal.y(), h.normal.x()); }

  // The chord of the disc on the line of `cut`, clipped to the half-plane `other`.
  Chord chord(const HalfPlane& cut, const HalfPlane& other) const {
    Chord ch;
    const double off = side(cut, c_);
    if (std::abs(off) >= R_) return ch;
    const Vec2 u = tangent(cut);
    const double mid = (c_ - cut.point).dot(u);
    ch.half = std::sqrt(R_ * R_ - off * off);
    ch.lo = mid - ch.half;
    ch.hi = mid + ch.half;
    // Along the line, side(other, point + s u) = a + s b >= 0.
    const double a = side(other, cut.point), b = u.dot(other.normal);
    if (b > 0.0 && -a / b > ch.lo) {
      ch.lo = -a / b;
      ch.lo_on_arc = false;
    } else if (b < 0.0 && -a / b < ch.hi) {
      ch.hi = -a / b;
      ch.hi_on_arc = false;
    } else if (b == 0.0 && a < 0.0) {
      return ch;
    }
    ch.exists = ch.lo <= ch.hi;
    return ch;
  }

  Vec2 c_;
  double R_;
  HalfPlane cuts_[2];
  Chord chords_[2];
};

}  // namespace hopperflow::dem
