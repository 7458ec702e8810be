#include "trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "../core/format.hpp"
#include "../model/lie.hpp"

namespace redik {

Trajectory::Trajectory(double start, double end) : start_(start), end_(end) {
    require(!std::isnan(start) && !std::isnan(end) && start <= end, "a trajectory spans [start, end], start <= end");
}

Sample Trajectory::at(double t) const {
    require(std::isfinite(t), "t must be a finite number, got " + format_number(t));
    if (!(start_ <= t && t <= end_))
        throw InvalidInput("t=" + format_number(t) + " is outside the span [" + format_number(start_) + ", " +
                           format_number(end_) + "] of this " + name);
    return sample(t);
}

Waypoints::Waypoints(std::vector<Vector> points, std::vector<double> times, bool linear)
    : Trajectory(times.front(), times.back()), points_(std::move(points)), times_(std::move(times)), placed_(false),
      linear_(linear) {
    require(points_.size() >= 2 && points_.size() == times_.size(), "two or more points, one time each");
    for (size_t k = 0; k + 1 < points_.size(); ++k) {
        require(points_[k].size() == points_[k + 1].size(), "points of one size");
        require(times_[k] < times_[k + 1], "strictly increasing times");
        steps_.push_back(points_[k + 1] - points_[k]);
    }
}

Waypoints::Waypoints(std::vector<Placement> placements, std::vector<double> times, bool linear)
    : Trajectory(times.front(), times.back()), placements_(std::move(placements)), times_(std::move(times)),
      placed_(true), linear_(linear) {
    require(placements_.size() >= 2 && placements_.size() == times_.size(), "two or more placements, one time each");
    for (size_t k = 0; k + 1 < placements_.size(); ++k) {
        require(times_[k] < times_[k + 1], "strictly increasing times");
        steps_.push_back(log6(placements_[k].inverse() * placements_[k + 1]));
    }
}

std::pair<double, double> Waypoints::scaling(double tau) const {
    if (linear_) return {tau, 1.0};
    return {tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau)), 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau)};
}

Index Waypoints::segment(double t) const {
    const auto after = std::upper_bound(times_.begin(), times_.end(), t);
    const Index index = static_cast<Index>(after - times_.begin()) - 1;
    return std::min(std::max<Index>(index, 0), static_cast<Index>(steps_.size()) - 1);
}

Sample Waypoints::sample(double t) const {
    const Index k = segment(t);
    const double duration = times_[static_cast<size_t>(k + 1)] - times_[static_cast<size_t>(k)];
    auto [s, rate] = scaling((t - times_[static_cast<size_t>(k)]) / duration);
    rate /= duration;
    const Vector& step = steps_[static_cast<size_t>(k)];
    Sample out;
    if (!placed_) {
        out.point = points_[static_cast<size_t>(k)] + s * step;
        out.velocity = rate * step;
        return out;
    }
    out.placed = true;
    out.placement = placements_[static_cast<size_t>(k)] * exp6(s * step);
    // The body twist rate * step, turned to world axes.
    const Matrix3& rotation = out.placement.rotation;
    out.velocity.resize(6);
    out.velocity.head<3>() = rate * (rotation * step.head<3>());
    out.velocity.tail<3>() = rate * (rotation * step.tail<3>());
    return out;
}

Circle::Circle(const CirclePath& path, double start, double end, const Matrix3* orientation)
    : Trajectory(start, end),
      center_(path.center),
      u_(path.axes.row(0).transpose()),
      v_(path.axes.row(1).transpose()),
      radius_(path.radius),
      rate_(2.0 * M_PI / path.period),
      phase_(path.phase) {
    require(path.radius > 0.0 && path.period > 0.0, "radius and period must be > 0");
    if (orientation != nullptr) {
        placed_ = true;
        orientation_ = *orientation;
    }
}

Sample Circle::sample(double t) const {
    const double theta = phase_ + rate_ * (t - start());
    const double a = radius_ * std::cos(theta), b = radius_ * std::sin(theta);
    Sample out;
    const Vector3 point = center_ + a * u_ + b * v_;
    const Vector3 velocity = rate_ * (a * v_ - b * u_);
    out.velocity = Vector::Zero(placed_ ? 6 : 3);
    out.velocity.head<3>() = velocity;
    if (placed_) {
        out.placed = true;
        out.placement = {orientation_, point};
    } else {
        out.point = point;
    }
    return out;
}

}  // namespace redik
