// The bodies that redik keeps apart and their pairs, measured by coal.
//
// The documented homes are redik/model/collision/distances.py (the pairs, their distances and gradients)
// and redik/model/collision/bounds.py (the capsule bounds that spare coal the far pairs). A World is
// immutable and may be shared by threads; each run measures in a State of its own. Only collision/*.cpp
// see coal's headers.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "../model/kinematics.hpp"

namespace coal {
class CollisionGeometry;
}

namespace redik {

// A configuration has two bodies closer than the clearance they must keep.
struct CollisionError : InvalidInput {
    CollisionError(const std::string& message, std::pair<std::string, std::string> pair, double distance)
        : InvalidInput(message), pair(std::move(pair)), distance(distance) {}
    std::pair<std::string, std::string> pair;
    double distance;
};

// An obstacle's pose in the world, which Python may move between two steps.
class Pose {
  public:
    explicit Pose(const Placement& value) : value_(value) {}
    Placement get() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return value_;
    }
    void set(const Placement& value) {
        std::lock_guard<std::mutex> lock(mutex_);
        value_ = value;
    }

  private:
    mutable std::mutex mutex_;
    Placement value_;
};

// A shape as Python describes it (see distances.py): its kind, parameters and, for meshes and hulls, vertices.
struct Shape {
    std::string kind;  // sphere, box, capsule, cylinder, cone, ellipsoid, halfspace, plane, convex, mesh
    Vector parameters;
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> vertices;
    Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> triangles;
    double swept = 0.0;  // coal's swept-sphere radius
};

struct Body {
    std::shared_ptr<coal::CollisionGeometry> shape;
    Index joint = 0;            // 0: fixed to the world
    Placement placement;        // in the joint's frame (a robot's body)
    std::shared_ptr<Pose> pose;  // an obstacle's, or null
    // The bounding capsule in the body's frame (bounds.py), and a box's half sides (zero for other shapes).
    Vector3 segment_start = Vector3::Zero(), segment_end = Vector3::Zero();
    double radius = 0.0;
    Vector3 box = Vector3::Zero();
};

// What one run measures and keeps from one call to the next.
struct PairState {
    PairState();
    ~PairState();
    std::vector<Placement> placed;   // each body's world placement
    Eigen::Matrix<double, 6, Eigen::Dynamic> segments;  // each bounding capsule's ends, in the world
    Vector lower, distance, reach;   // (pairs) the bounds, what is known of each distance, its motion bound
    std::vector<bool> measured;      // whether coal measured the pair at the configuration of `distance`
    std::vector<Index> selected;     // the pairs the next pass measures
    std::vector<double> floors;      // after motion_fraction: each selected pair's floor
    // coal's last result per pair: distance, normal (3), nearest point on the first (3) and second (3) body
    Eigen::Matrix<double, 10, Eigen::Dynamic> results;
    std::unique_ptr<Kinematics> landing;  // the pass of place_at, made on first use
    Kinematics* placed_by = nullptr;      // the pass whose configuration the bodies are placed at
    struct Solvers;                       // coal's per-pair distance functors, complete in world.cpp
    std::unique_ptr<Solvers> solvers;
};

// Where the listed pairs are nearest: the witness points on each body and the normals (r, 3) in the world, and
// the gradients dd/dq (r, nv) of their distances.
struct Witnesses {
    Matrix point1, point2, normal, gradient;
};

class World {
  public:
    // GJK tolerance: see distances.py's TOLERANCE.
    static constexpr double TOLERANCE = 1e-12;
    // EPA tolerance (the depth of overlapping bodies): see distances.py's EPA_TOLERANCE.
    static constexpr double EPA_TOLERANCE = 1e-8;
    // Taken off every capsule bound: above coal's tolerance and the bound's rounding (bounds.py's SLACK).
    static constexpr double SLACK = 1e-9;
    // A configuration is refused for a pair closer than the margin by more than this, in metres: the
    // rounding of a step that lands a pair exactly at its margin (collision.py).
    static constexpr double ROUNDING = 1e-12;

    World(std::shared_ptr<const Robot> robot, std::vector<Body> bodies, std::vector<std::pair<Index, Index>> pairs,
          std::vector<std::pair<std::string, std::string>> names, Matrix motion);
    ~World();

    const Robot& robot() const { return *robot_; }
    const std::shared_ptr<const Robot>& shared_robot() const { return robot_; }
    Index pairs() const { return static_cast<Index>(pairs_.size()); }
    const std::vector<std::pair<std::string, std::string>>& names() const { return names_; }
    std::unique_ptr<PairState> state() const;

    // Place every body: the robot's at the pass's configuration, obstacles at their poses; or at a q that no
    // pass holds (a step's landing), in the state's own pass.
    void place(PairState& state, Kinematics& kinematics) const;
    void place_at(PairState& state, const Vector& q) const;
    // Each pair's capsule bound at the placements now; selects those below threshold and, with a margin, those
    // the last motion bound would not certify either (lower - margin <= reach).
    void cull(PairState& state, double threshold, double margin) const;
    void select(PairState& state, const std::vector<Index>& pairs) const;
    void select_all(PairState& state) const;
    // One coal pass over the selected pairs; throws NumericalError where GJK/EPA fails.
    void run(PairState& state) const;
    // The selected pairs closer than `within`, with their distances, after a pass.
    void read(const PairState& state, double within, std::vector<Index>& pairs, std::vector<double>& distances) const;
    // The witness points, normals (r, 3) and gradients dd/dq (r, nv) of the listed pairs, from the world-frame
    // joint Jacobians of the pass that placed them.
    void witness(const PairState& state, const Matrix6x& joint_jacobians, const std::vector<Index>& pairs,
                 Witnesses& out) const;

    // The state of the guarantee of limits/collisions.cpp, after a pass over the pairs cull() selected:
    // distance = the bound, replaced by coal's for the measured pairs. Returns whether a pair is within margin.
    bool know(PairState& state, double margin) const;
    // reach = motion |dq|; selects the pairs known only by their bound that it may not certify.
    Index uncertified(PairState& state, const Vector& dq, double margin) const;
    // After a pass over the selected pairs: their distances are coal's.
    void absorb(PairState& state) const;
    // The fraction of the step that keeps every pair beyond influence from covering its gap to the margin;
    // selects the pairs that fraction does not certify, with their floors min(distance, margin).
    double motion_fraction(PairState& state, double margin, double influence) const;
    // After a pass over those: whether each keeps its floor.
    bool landed(const PairState& state) const;
    // Throws CollisionError for the closest pair below margin, if any (distances: every pair's).
    void check(double margin, const Vector& distances) const;
    const Vector& distances(const PairState& state) const;

  private:
    double coal_distance(PairState& state, Index pair) const;

    std::shared_ptr<const Robot> robot_;
    std::vector<Body> bodies_;
    std::vector<std::pair<Index, Index>> pairs_;
    std::vector<std::pair<std::string, std::string>> names_;
    Matrix motion_;  // (pairs, nv) Lipschitz bounds: |d(q (+) dq) - d(q)| <= motion |dq|
    std::vector<std::vector<bool>> moves_;  // per body: which tangent coordinates move it
};

// What every coal pass of this process measured, for the benchmarks: the pairs and the seconds spent in coal.
struct CoalWork {
    long long pairs = 0;
    double seconds = 0.0;
};
CoalWork coal_work();
void reset_coal_work();

// Built from a Shape by collision/shapes.cpp; throws InvalidInput for a kind coal lacks here.
std::shared_ptr<coal::CollisionGeometry> make_shape(const Shape& shape);

}  // namespace redik
