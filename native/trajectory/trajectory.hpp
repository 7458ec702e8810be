// Trajectories: a target and its velocity at each time, for the controller to track.
//
// The documented home is redik/trajectory.py.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "../core/types.hpp"

namespace redik {

class Trajectory {
  public:
    Trajectory(double start, double end);
    virtual ~Trajectory() = default;
    // The sample at t; throws InvalidInput for a t that is not a finite number within the span.
    Sample at(double t) const;
    virtual Sample sample(double t) const = 0;
    virtual bool compiled() const { return true; }
    double start() const { return start_; }
    double end() const { return end_; }
    // How errors call it (the Python class's name).
    std::string name = "trajectory";

  private:
    double start_, end_;
};

using TrajectoryPtr = std::shared_ptr<const Trajectory>;

// Through points at times, at rest at each: minimum-jerk time scaling between two (or constant speed, linear).
// Points are vectors of one size, or placements interpolated along the constant-twist screw motion.
class Waypoints final : public Trajectory {
  public:
    Waypoints(std::vector<Vector> points, std::vector<double> times, bool linear);
    Waypoints(std::vector<Placement> placements, std::vector<double> times, bool linear);
    Sample sample(double t) const override;

  private:
    // s(tau) and ds/dtau on [0, 1].
    std::pair<double, double> scaling(double tau) const;
    Index segment(double t) const;

    std::vector<Vector> points_, steps_;  // steps: displacements, or the twists log6(A^-1 B) of placements
    std::vector<Placement> placements_;
    std::vector<double> times_;
    bool placed_, linear_;
};

// A circle in space, and how a point goes round it: c + r (cos theta u + sin theta v) at the angle theta.
struct CirclePath {
    Vector3 center;
    double radius;
    Eigen::Matrix<double, 2, 3> axes;  // u and v, the rows: the circle's plane
    double period;  // s per turn
    double phase;   // theta at the start
};

// A point going round a circle, theta = phase + 2 pi (t - start) / period; placements of a fixed orientation
// if one is given.
class Circle final : public Trajectory {
  public:
    Circle(const CirclePath& path, double start, double end, const Matrix3* orientation);
    Sample sample(double t) const override;

  private:
    Vector3 center_, u_, v_;
    double radius_, rate_, phase_;
    bool placed_ = false;
    Matrix3 orientation_ = Matrix3::Identity();
};

}  // namespace redik
