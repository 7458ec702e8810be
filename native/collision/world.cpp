#include "world.hpp"

#include <coal/collision_data.h>
#include <coal/distance.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "../core/format.hpp"
#include "bounds.hpp"

namespace redik {

namespace {
// coal marks a failed GJK/EPA with -DBL_MAX; no real distance is near it.
constexpr double FAILED = -1e300;

coal::Transform3s transform(const Placement& p) { return coal::Transform3s(p.rotation, p.translation); }
}  // namespace

struct PairState::Solvers {
    std::vector<std::unique_ptr<coal::ComputeDistance>> functors;
    coal::DistanceRequest request;
    coal::DistanceResult result;
};

PairState::PairState() = default;
PairState::~PairState() = default;

World::World(std::shared_ptr<const Robot> robot, std::vector<Body> bodies, std::vector<std::pair<Index, Index>> pairs,
             std::vector<std::pair<std::string, std::string>> names, Matrix motion)
    : robot_(std::move(robot)),
      bodies_(std::move(bodies)),
      pairs_(std::move(pairs)),
      names_(std::move(names)),
      motion_(std::move(motion)) {
    const Index count = static_cast<Index>(bodies_.size());
    require(names_.size() == pairs_.size(), "one pair of names per pair");
    require(motion_.rows() == static_cast<Index>(pairs_.size()) && motion_.cols() == robot_->nv(), "motion bounds must be (pairs, nv)");
    for (const auto& [first, second] : pairs_)
        require(0 <= first && first < count && 0 <= second && second < count && first != second,
                "pairs index two distinct bodies");
    for (const Body& body : bodies_) {
        require(body.shape != nullptr, "every body has a shape");
        require(0 <= body.joint && body.joint < robot_->njoints(), "a body's joint must be one of the robot's");
        std::vector<bool> moves(static_cast<size_t>(robot_->nv()));
        for (Index v = 0; v < robot_->nv(); ++v) moves[static_cast<size_t>(v)] = robot_->supports()(body.joint, v);
        moves_.push_back(std::move(moves));
    }
}

World::~World() = default;

std::unique_ptr<PairState> World::state() const {
    auto state = std::make_unique<PairState>();
    const Index count = static_cast<Index>(bodies_.size());
    state->placed.resize(static_cast<size_t>(count));
    state->segments.resize(6, count);
    state->lower.setZero(pairs());
    state->distance.setZero(pairs());
    state->reach.setZero(pairs());
    state->measured.assign(static_cast<size_t>(pairs()), false);
    state->results.setZero(10, pairs());
    state->solvers = std::make_unique<PairState::Solvers>();
    state->solvers->request.gjk_tolerance = TOLERANCE;
    state->solvers->request.epa_tolerance = EPA_TOLERANCE;
    for (const auto& [first, second] : pairs_)
        state->solvers->functors.push_back(std::make_unique<coal::ComputeDistance>(
            bodies_[static_cast<size_t>(first)].shape.get(), bodies_[static_cast<size_t>(second)].shape.get()));
    return state;
}

void World::place(PairState& state, Kinematics& kinematics) const {
    require(&kinematics.robot() == robot_.get(), "the kinematics belong to another robot than these pairs");
    for (size_t b = 0; b < bodies_.size(); ++b) {
        const Body& body = bodies_[b];
        state.placed[b] = body.pose ? body.pose->get() : kinematics.joint_placement(body.joint) * body.placement;
        state.segments.col(static_cast<Index>(b)).head<3>() = state.placed[b].act(body.segment_start);
        state.segments.col(static_cast<Index>(b)).tail<3>() = state.placed[b].act(body.segment_end);
    }
    state.placed_by = &kinematics;
}

void World::place_at(PairState& state, const Vector& q) const {
    if (!state.landing) state.landing = std::make_unique<Kinematics>(robot_);
    state.landing->compute(q);
    place(state, *state.landing);
}

void World::cull(PairState& state, double threshold, double margin) const {
    state.selected.clear();
    for (Index p = 0; p < pairs(); ++p) {
        const auto [one, other] = pairs_[static_cast<size_t>(p)];
        const Body &a = bodies_[static_cast<size_t>(one)], &b = bodies_[static_cast<size_t>(other)];
        const auto sa = state.segments.col(one), sb = state.segments.col(other);
        double gap = segment_gap(sa.head<3>(), sa.tail<3>(), sb.head<3>(), sb.tail<3>()) - a.radius - b.radius;
        if (b.box.squaredNorm() > 0.0)
            gap = std::max(gap, box_gap(state.placed[static_cast<size_t>(other)], b.box, sa.head<3>(), sa.tail<3>(), a.radius));
        if (a.box.squaredNorm() > 0.0)
            gap = std::max(gap, box_gap(state.placed[static_cast<size_t>(one)], a.box, sb.head<3>(), sb.tail<3>(), b.radius));
        state.lower[p] = gap - SLACK;
        // NaN margin: the bound alone decides.
        if (state.lower[p] < threshold || state.lower[p] - margin <= state.reach[p]) state.selected.push_back(p);
    }
}

void World::select(PairState& state, const std::vector<Index>& pairs) const {
    for (const Index p : pairs) require(0 <= p && p < this->pairs(), "pair indices must be below the number of pairs");
    state.selected = pairs;
}

void World::select_all(PairState& state) const {
    state.selected.resize(static_cast<size_t>(pairs()));
    for (Index p = 0; p < pairs(); ++p) state.selected[static_cast<size_t>(p)] = p;
}

double World::coal_distance(PairState& state, Index p) const {
    const auto [one, other] = pairs_[static_cast<size_t>(p)];
    PairState::Solvers& solvers = *state.solvers;
    coal::DistanceResult& result = solvers.result;
    result.clear();
    double distance;
    try {
        distance = (*solvers.functors[static_cast<size_t>(p)])(transform(state.placed[static_cast<size_t>(one)]),
                                                              transform(state.placed[static_cast<size_t>(other)]),
                                                              solvers.request, result);
    } catch (const std::exception& error) {
        distance = -std::numeric_limits<double>::max();
    }
    auto column = state.results.col(p);
    column[0] = distance;
    column.segment<3>(1) = result.normal;
    column.segment<3>(4) = result.nearest_points[0];
    column.segment<3>(7) = result.nearest_points[1];
    return distance;
}

namespace {
std::atomic<long long> measured_pairs{0};
std::atomic<long long> coal_nanoseconds{0};
}  // namespace

CoalWork coal_work() { return {measured_pairs.load(), 1e-9 * static_cast<double>(coal_nanoseconds.load())}; }

void reset_coal_work() {
    measured_pairs = 0;
    coal_nanoseconds = 0;
}

void World::run(PairState& state) const {
    const auto start = std::chrono::steady_clock::now();
    measured_pairs += static_cast<long long>(state.selected.size());
    struct Clock {
        std::chrono::steady_clock::time_point start;
        ~Clock() {
            coal_nanoseconds += std::chrono::duration_cast<std::chrono::nanoseconds>(
                                    std::chrono::steady_clock::now() - start).count();
        }
    } clock{start};
    for (const Index p : state.selected) {
        const double distance = coal_distance(state, p);
        if (!(distance > FAILED) || !std::isfinite(distance)) {
            const Vector& q = state.placed_by ? state.placed_by->q() : Vector();
            throw NumericalError("coal's GJK/EPA failed on the pair ('" + names_[static_cast<size_t>(p)].first +
                                 "', '" + names_[static_cast<size_t>(p)].second + "') at q=" + format_vector(q) +
                                 " (it returned the distance " + format_number(distance) + ")");
        }
    }
}

void World::read(const PairState& state, double within, std::vector<Index>& pairs, std::vector<double>& distances) const {
    for (const Index p : state.selected) {
        const double d = state.results(0, p);
        if (d < within) {
            pairs.push_back(p);
            distances.push_back(d);
        }
    }
}

void World::witness(const PairState& state, const Matrix6x& jacobians, const std::vector<Index>& pairs,
                    Witnesses& out) const {
    const Index count = static_cast<Index>(pairs.size()), nv = robot_->nv();
    out.point1.resize(count, 3);
    out.point2.resize(count, 3);
    out.normal.resize(count, 3);
    out.gradient.setZero(count, nv);
    for (Index i = 0; i < count; ++i) {
        const Index p = pairs[static_cast<size_t>(i)];
        const auto [one, other] = pairs_[static_cast<size_t>(p)];
        const Vector3 n = state.results.col(p).segment<3>(1), p1 = state.results.col(p).segment<3>(4),
                      p2 = state.results.col(p).segment<3>(7);
        out.normal.row(i) = n.transpose();
        out.point1.row(i) = p1.transpose();
        out.point2.row(i) = p2.transpose();
        // d = n . (p2 - p1): each body's point moves with (n; p x n)^T J over the joints that move that body.
        Vector6 dual1, dual2;
        dual1 << n, p1.cross(n);
        dual2 << n, p2.cross(n);
        const auto& moves1 = moves_[static_cast<size_t>(one)];
        const auto& moves2 = moves_[static_cast<size_t>(other)];
        for (Index v = 0; v < nv; ++v) {
            double value = 0.0;
            if (moves2[static_cast<size_t>(v)]) value += dual2.dot(jacobians.col(v));
            if (moves1[static_cast<size_t>(v)]) value -= dual1.dot(jacobians.col(v));
            out.gradient(i, v) = value;
        }
    }
}

bool World::know(PairState& state, double margin) const {
    state.distance = state.lower;
    std::fill(state.measured.begin(), state.measured.end(), false);
    absorb(state);
    return (state.distance.array() < margin).any();
}

Index World::uncertified(PairState& state, const Vector& dq, double margin) const {
    state.selected.clear();
    state.reach = motion_ * dq.cwiseAbs();
    for (Index p = 0; p < pairs(); ++p)
        if (!state.measured[static_cast<size_t>(p)] && state.reach[p] >= state.distance[p] - margin)
            state.selected.push_back(p);
    return static_cast<Index>(state.selected.size());
}

void World::absorb(PairState& state) const {
    for (const Index p : state.selected) {
        state.distance[p] = state.results(0, p);
        state.measured[static_cast<size_t>(p)] = true;
    }
}

double World::motion_fraction(PairState& state, double margin, double influence) const {
    double fraction = 1.0;
    bool moving = false;
    for (Index p = 0; p < pairs(); ++p) {
        const double gap = state.distance[p] - margin;
        if (state.distance[p] >= influence && state.reach[p] > gap) {
            const double ratio = gap / state.reach[p];
            fraction = moving ? std::min(fraction, ratio) : ratio;
            moving = true;
        }
    }
    state.selected.clear();
    state.floors.clear();
    for (Index p = 0; p < pairs(); ++p)
        if (fraction * state.reach[p] >= state.distance[p] - margin) {
            state.selected.push_back(p);
            state.floors.push_back(std::min(state.distance[p], margin));
        }
    return fraction;
}

bool World::landed(const PairState& state) const {
    for (size_t k = 0; k < state.selected.size(); ++k)
        if (!(state.results(0, state.selected[k]) >= state.floors[k])) return false;
    return true;
}

void World::check(double margin, const Vector& distances) const {
    Index closest = -1, inside = 0;
    for (Index p = 0; p < distances.size(); ++p) {
        if (!(distances[p] < margin - ROUNDING)) continue;
        ++inside;
        if (closest < 0 || distances[p] < distances[closest]) closest = p;
    }
    if (closest < 0) return;
    const auto& pair = names_[static_cast<size_t>(closest)];
    const double gap = distances[closest], millimetres = std::fabs(gap) * 1e3;
    char amount[32];
    std::snprintf(amount, sizeof(amount), "%.1f", millimetres);
    char limit[32];
    std::snprintf(limit, sizeof(limit), "%.1f", margin * 1e3);
    const std::string state_text = gap < 0.0 ? std::string("overlap by ") + amount + " mm"
                                             : std::string("are ") + amount + " mm apart";
    throw CollisionError("the start is in collision: '" + pair.first + "' and '" + pair.second + "' " + state_text +
                             ", closer than the margin of " + limit + " mm (" + std::to_string(inside) +
                             " pair(s) are). Start elsewhere, lower margin=, or pass allow_start_in_collision=True "
                             "to be pushed out",
                         pair, gap);
}

const Vector& World::distances(const PairState& state) const { return state.distance; }

}  // namespace redik
