#include "collisions.hpp"

#include <cmath>
#include <limits>

namespace redik {

struct CollisionLimit::State final : LimitState {
    std::unique_ptr<PairState> pairs;
    std::uint64_t known = 0;  // the stamp of the pass whose distances `pairs` holds
};

CollisionLimit::CollisionLimit(std::shared_ptr<const World> world, double margin, double influence, double xi,
                               bool allow_start_in_collision)
    : Limit("collisions"),
      world_(std::move(world)),
      margin_(margin),
      influence_(influence),
      xi_(xi),
      allow_start_(allow_start_in_collision) {
    require(margin_ >= 0.0 && influence_ > margin_ && xi_ > 0.0 && xi_ <= (influence_ - margin_) * (1.0 + 1e-12),
            "margin >= 0, influence > margin and 0 < xi <= influence - margin");
}

std::unique_ptr<LimitState> CollisionLimit::state() const {
    auto state = std::make_unique<State>();
    state->pairs = world_->state();
    return state;
}

void CollisionLimit::measure(Kinematics& kinematics, State& state) const {
    PairState& pairs = *state.pairs;
    world_->place(pairs, kinematics);
    // With the pairs that may be within the influence distance, those that the last step's motion bound did
    // not certify: a step is usually like the one before, and admit would measure them in a pass of their
    // own. Measuring a pair only adds what coal knows; no decision changes.
    world_->cull(pairs, influence_, margin_);
    world_->run(pairs);
    const bool inside = world_->know(pairs, margin_);
    if (inside && !allow_start_) world_->check(margin_, world_->distances(pairs));
    state.known = kinematics.stamp();
}

void CollisionLimit::rows(Kinematics& kinematics, RowsBuilder& rows, LimitState* state) const {
    State& s = static_cast<State&>(*state);
    measure(kinematics, s);
    const Vector& distance = world_->distances(*s.pairs);
    std::vector<Index> near;
    for (Index p = 0; p < distance.size(); ++p)
        if (distance[p] < influence_) near.push_back(p);
    if (near.empty()) return;
    Witnesses witnesses;
    world_->witness(*s.pairs, kinematics.joint_jacobians(), near, witnesses);
    const double rate = -xi_ / (influence_ - margin_);
    Vector lower(static_cast<Index>(near.size()));
    std::vector<std::pair<std::string, std::string>> names;
    for (size_t k = 0; k < near.size(); ++k) {
        lower[static_cast<Index>(k)] = rate * (distance[near[k]] - margin_);
        names.push_back(world_->names()[static_cast<size_t>(near[k])]);
    }
    rows.append(witnesses.gradient, lower, std::move(names));
}

double CollisionLimit::admit(Kinematics& kinematics, const Vector& dq, const Landing& landing, LimitState* state) const {
    State& s = static_cast<State&>(*state);
    PairState& pairs = *s.pairs;
    if (s.known != kinematics.stamp()) measure(kinematics, s);
    // Pairs known by a bound only, which the bound may not certify: coal decides (collision.py).
    if (world_->uncertified(pairs, dq, margin_) > 0) {
        if (pairs.placed_by != &kinematics || pairs.placed_by->stamp() != kinematics.stamp())
            world_->place(pairs, kinematics);
        world_->run(pairs);
        world_->absorb(pairs);
    }
    // Pairs beyond the influence distance shorten the step until none can cover its gap; coal checks the others.
    double fraction = world_->motion_fraction(pairs, margin_, influence_);
    const bool unsure = !pairs.selected.empty();
    for (int halving = 0; halving <= HALVINGS; ++halving) {
        if (!unsure) return fraction;
        world_->place_at(pairs, landing(fraction));
        world_->run(pairs);
        if (world_->landed(pairs)) return fraction;
        fraction *= 0.5;
    }
    return 0.0;
}

void CollisionLimit::check_start(Kinematics& kinematics, LimitState* state) const {
    if (allow_start_) return;
    State& s = static_cast<State&>(*state);
    world_->place(*s.pairs, kinematics);
    world_->select_all(*s.pairs);
    world_->run(*s.pairs);
    world_->absorb(*s.pairs);
    world_->check(margin_, world_->distances(*s.pairs));
}

}  // namespace redik

namespace redik {

bool CollisionLimit::clear(Kinematics& kinematics, LimitState* state) const {
    State& s = static_cast<State&>(*state);
    world_->place(*s.pairs, kinematics);
    world_->cull(*s.pairs, margin_, std::numeric_limits<double>::quiet_NaN());
    world_->run(*s.pairs);
    std::vector<Index> near;
    std::vector<double> distances;
    world_->read(*s.pairs, margin_ - World::ROUNDING, near, distances);
    return near.empty();
}

}  // namespace redik
