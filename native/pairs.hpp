// The pairs of bodies that redik keeps apart, read where Pinocchio and coal keep them.
//
// The documented homes are redik/model/collision/distances.py (CollisionPairs: the bounds that spare coal the
// far pairs, which pairs a coal pass measures, what it found) and redik/limits/collision.py (Collisions: the
// velocity damper's rows and the motion bound of the guarantee).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "bounds.hpp"
#include "contract.hpp"
#include "views.hpp"

namespace redik {

// Rows of doubles in memory that another library owns: row i starts at data + i * stride.
struct Rows64 {
    const double* data;
    Index stride;
    const double* operator[](Index i) const { return data + i * stride; }
};

// coal marks a failed GJK/EPA with -DBL_MAX; no real distance is near it.
constexpr double FAILED = -1e300;

class PairKernel {
  public:
    // placements: each geometry's placement as Pinocchio stores an SE3 (rotation column-major, translation);
    // results: each pair's coal result as min_distance, normal (3), nearest point 1 (3), nearest point 2 (3);
    // segments (g, 6) and radii (g,): the bounding capsules; boxes (g, 3): half sides of the boxes, zero for
    // other shapes; first/second: each pair's geometries;
    // joints1/joints2: the joints that move them; supports (njoints, nv); motion (pairs, nv): the motion bounds.
    PairKernel(Rows64 placements, Rows64 results, std::vector<double> segments, std::vector<double> radii,
               std::vector<double> boxes, std::vector<Index> first, std::vector<Index> second, std::vector<Index> joints1,
               std::vector<Index> joints2, std::vector<std::uint8_t> supports, Index nv, std::vector<double> motion,
               double slack)
        : placements_(placements), results_(results), segments_(std::move(segments)), radii_(std::move(radii)),
          boxes_(std::move(boxes)), first_(std::move(first)), second_(std::move(second)), joints1_(std::move(joints1)),
          joints2_(std::move(joints2)), supports_(std::move(supports)), nv_(nv), motion_(std::move(motion)),
          slack_(slack) {
        geometries_ = static_cast<Index>(radii_.size());
        pairs_ = static_cast<Index>(first_.size());
        map_.assign(static_cast<size_t>(geometries_ * geometries_), 0);
        world_.assign(static_cast<size_t>(6 * geometries_), 0.0);
        for (std::vector<double>* buffer : {&lower_, &distance_, &reach_}) buffer->assign(size_t(pairs_), 0.0);
        measured_.assign(static_cast<size_t>(pairs_), 0);
    }

    Index geometries() const { return geometries_; }
    Index pairs() const { return pairs_; }
    Index nv() const { return nv_; }
    const std::vector<Index>& selected() const { return selected_; }
    std::uint8_t* map() { return map_.data(); }
    double* lower() { return lower_.data(); }
    double* distance() { return distance_.data(); }
    std::uint8_t* measured() { return measured_.data(); }
    double* reach() { return reach_.data(); }

    // lower[p] = the pair's largest gap, between its bounding capsules along the direction of their segments'
    // nearest points and between a box and the other's capsule along the box's face normals, minus slack,
    // at the placements now; selects the pairs whose bound is below threshold and, with a margin, those
    // that the last uncertified() motion bound would not certify either, lower - margin <= reach.
    void cull(double threshold, double margin = std::numeric_limits<double>::quiet_NaN()) {
        for (Index g = 0; g < geometries_; ++g) {
            const double* placement = placements_[g];
            const double* local = segments_.data() + 6 * g;
            double* world = world_.data() + 6 * g;
            for (int end = 0; end < 2; ++end)
                for (int a = 0; a < 3; ++a) {
                    double value = placement[9 + a];
                    for (int b = 0; b < 3; ++b) value += placement[a + 3 * b] * local[3 * end + b];
                    world[3 * end + a] = value;
                }
        }
        clear();
        for (Index p = 0; p < pairs_; ++p) {
            const Index one = first_[p], other = second_[p];
            const double* a = world_.data() + 6 * one;
            const double* b = world_.data() + 6 * other;
            double gap = segment_gap(a, a + 3, b, b + 3) - radii_[one] - radii_[other];
            if (is_box(other)) gap = std::max(gap, box_of(other, a, radii_[one]));
            if (is_box(one)) gap = std::max(gap, box_of(one, b, radii_[other]));
            lower_[p] = gap - slack_;
            if (lower_[p] < threshold || lower_[p] - margin <= reach_[p]) add(p);
        }
    }

    void select(const Strided<const std::int64_t>& pairs) {
        clear();
        for (Index k = 0; k < pairs.size; ++k) add(pairs[k]);
    }

    // The selected pairs that the last pass measured closer than within, with their distances; the first
    // selected pair on which coal failed, or -1.
    Index read(double within, std::vector<Index>& pairs, std::vector<double>& distances) const {
        Index failed = -1;
        for (const Index p : selected_) {
            const double d = results_[p][0];
            if (!(d > FAILED) && failed < 0) failed = p;
            if (d < within) {
                pairs.push_back(p);
                distances.push_back(d);
            }
        }
        return failed;
    }

    // The witness points and normals of the listed pairs, (r, 3) each, and their gradients (r, nv) from the
    // world-frame joint Jacobian (6, nv).
    void witness(const View& jacobian, const std::vector<Index>& pairs, double* point1, double* point2,
                 double* normal, double* gradient) const {
        const Index count = static_cast<Index>(pairs.size());
        for (Index i = 0; i < count; ++i) {
            const double* result = results_[pairs[i]];
            for (int k = 0; k < 3; ++k) {
                normal[3 * i + k] = result[1 + k];
                point1[3 * i + k] = result[4 + k];
                point2[3 * i + k] = result[7 + k];
            }
        }
        const Strided<const std::int64_t> joints1{joints1_.data(), pairs_, 1}, joints2{joints2_.data(), pairs_, 1};
        const Strided<const std::int64_t> reported{pairs.data(), count, 1};
        const Supports supports{reinterpret_cast<const bool*>(supports_.data()), nv_, 1};
        collision_gradients(jacobian, nv_, supports, joints1, joints2, reported, {point1, 3, 1},
                            {point2, 3, 1}, {normal, 3, 1}, {gradient, nv_, 1});
    }

    // After a pass over the pairs that cull(threshold) selected: distance = the bound, replaced by coal's
    // distance for the selected pairs, which become the measured ones. Returns the first failed pair (or -1)
    // and whether a pair is closer than margin.
    std::pair<Index, bool> know(double margin) {
        std::copy(lower_.begin(), lower_.end(), distance_.begin());
        std::fill(measured_.begin(), measured_.end(), 0);
        const Index failed = absorb();
        bool inside = false;
        for (Index p = 0; p < pairs_; ++p) inside = inside || distance_[p] < margin;
        return {failed, inside};
    }

    // The velocity damper's rows G dq >= h for the pairs closer than influence (all measured): their
    // indices, G = their gradients (r, nv) and h = -xi (d - margin) / (influence - margin).
    void damper(const View& jacobian, double margin, double influence, double xi, std::vector<Index>& near,
                std::vector<double>& matrix, std::vector<double>& lower) const {
        for (Index p = 0; p < pairs_; ++p)
            if (distance_[p] < influence) near.push_back(p);
        const Index count = static_cast<Index>(near.size());
        std::vector<double> points(static_cast<size_t>(9 * count));
        matrix.assign(static_cast<size_t>(count * nv_), 0.0);
        witness(jacobian, near, points.data(), points.data() + 3 * count, points.data() + 6 * count, matrix.data());
        const double rate = -xi / (influence - margin);
        for (const Index p : near) lower.push_back(rate * (distance_[p] - margin));
    }

    // reach = motion |dq|, each pair's largest change of distance over the step; selects the pairs known only
    // by their bound that this may not certify: not measured, and reach >= distance - margin.
    void uncertified(const Strided<const double>& dq, double margin) {
        clear();
        for (Index p = 0; p < pairs_; ++p) {
            const double* bound = motion_.data() + p * nv_;
            double value = 0.0;
            for (Index v = 0; v < nv_; ++v) value += bound[v] * std::fabs(dq[v]);
            reach_[p] = value;
            if (!measured_[p] && value >= distance_[p] - margin) add(p);
        }
    }

    // After a pass over the selected pairs: their distances are coal's. Returns the first failed pair, or -1.
    Index absorb() {
        Index failed = -1;
        for (const Index p : selected_) {
            const double d = results_[p][0];
            if (!(d > FAILED) && failed < 0) failed = p;
            distance_[p] = d;
            measured_[p] = 1;
        }
        return failed;
    }

    // The fraction of the step that keeps every pair beyond influence from covering its gap to the margin:
    // min (distance - margin) / reach over those with reach > distance - margin, 1 if none. Selects the pairs
    // that this fraction of the motion bound does not certify, fraction reach >= distance - margin, whose
    // floors are min(distance, margin).
    double motion_fraction(double margin, double influence) {
        double fraction = 1.0;
        bool moving = false;
        for (Index p = 0; p < pairs_; ++p) {
            const double gap = distance_[p] - margin;
            if (distance_[p] >= influence && reach_[p] > gap) {
                const double ratio = gap / reach_[p];
                fraction = moving ? std::min(fraction, ratio) : ratio;
                moving = true;
            }
        }
        clear();
        floor_.clear();
        for (Index p = 0; p < pairs_; ++p)
            if (fraction * reach_[p] >= distance_[p] - margin) {
                add(p);
                floor_.push_back(distance_[p] < margin ? distance_[p] : margin);
            }
        return fraction;
    }

    // After a pass over the pairs that motion_fraction selected: whether each keeps its floor; the first
    // failed pair, or -1.
    std::pair<bool, Index> landed() const {
        bool keeps = true;
        Index failed = -1;
        for (size_t k = 0; k < selected_.size(); ++k) {
            const double d = results_[selected_[k]][0];
            if (!(d > FAILED) && failed < 0) failed = selected_[k];
            keeps = keeps && d >= floor_[k];
        }
        return {keeps, failed};
    }

  private:
    bool is_box(Index g) const { return boxes_[3 * g] > 0.0; }
    // The gap between box g and a capsule whose world segment starts at ends (then ends + 3).
    double box_of(Index g, const double* ends, double radius) const {
        const double* placement = placements_[g];
        return box_gap(placement, placement + 9, boxes_.data() + 3 * g, ends, ends + 3, radius);
    }

    void clear() {
        for (const Index p : selected_) map_[static_cast<size_t>(first_[p] * geometries_ + second_[p])] = 0;
        selected_.clear();
    }
    void add(Index p) {
        map_[static_cast<size_t>(first_[p] * geometries_ + second_[p])] = 1;
        selected_.push_back(p);
    }

    Rows64 placements_, results_;
    std::vector<double> segments_, radii_, boxes_;
    std::vector<Index> first_, second_, joints1_, joints2_;
    std::vector<std::uint8_t> supports_;
    Index nv_, geometries_ = 0, pairs_ = 0;
    std::vector<double> motion_;
    double slack_;
    std::vector<std::uint8_t> map_;
    std::vector<double> world_, lower_, distance_, reach_, floor_;
    std::vector<std::uint8_t> measured_;
    std::vector<Index> selected_;
};

}  // namespace redik
