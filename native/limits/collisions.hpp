// Collision avoidance as a hard constraint: the velocity damper's rows, and the guarantee that shortens a step.
//
// The documented home, with the guarantee's proof, is redik/limits/collision.py.
#pragma once

#include "../collision/world.hpp"
#include "limit.hpp"

namespace redik {

class CollisionLimit final : public Limit {
  public:
    // How many times admit() halves a step that coal finds too close, before taking none.
    static constexpr int HALVINGS = 12;

    CollisionLimit(std::shared_ptr<const World> world, double margin, double influence, double xi,
                   bool allow_start_in_collision);
    // The damper's rows G dq >= h, one per pair closer than the influence distance; checks q's margins.
    void rows(Kinematics& kinematics, RowsBuilder& rows, LimitState* state) const override;
    // The fraction of dq that keeps every pair at the margin: the motion bound, then coal at the landing.
    double admit(Kinematics& kinematics, const Vector& dq, const Landing& landing, LimitState* state) const override;
    void check_start(Kinematics& kinematics, LimitState* state) const override;
    // Whether every pair is at least at the margin.
    bool clear(Kinematics& kinematics, LimitState* state) const override;
    std::unique_ptr<LimitState> state() const override;
    const World& world() const { return *world_; }

  private:
    struct State;
    // Every pair's distance at q: coal's where the bounds could be within the influence distance.
    void measure(Kinematics& kinematics, State& state) const;

    std::shared_ptr<const World> world_;
    double margin_, influence_, xi_;
    bool allow_start_;
};

}  // namespace redik
