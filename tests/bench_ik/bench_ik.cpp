// IK benchmark: this project's analytic solver (float) against Orocos KDL's numeric
// ChainIkSolverPos_LMA (double, Levenberg-Marquardt) on the same 3-DOF chain and the same
// reachable targets, in the same run. Prints ns per solve, the ratio and each solver's worst
// round-trip error |FK(IK(p)) - p|, both errors measured with KDL's own double-precision FK.
// A benchmark: it prints figures and exits 0 whatever they are (non-zero only if it cannot
// run at all).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

extern "C" {
#include "leg_ik.h"
}

namespace
{

struct Rng {
    uint64_t s;
    uint64_t next()
    {
        uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform(double lo, double hi)
    {
        return lo + (hi - lo) * (static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0));
    }
};

// The chain of kinematics.md in KDL terms: hip Z = rotation about body x, then the abduction
// offset along y; hip X = rotation about y, thigh down; knee = rotation about y, calf down.
KDL::Chain make_chain(const leg_geom_t &g)
{
    KDL::Chain c;
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                              KDL::Frame(KDL::Vector(g.hip[0], g.hip[1], g.hip[2]))));
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotX),
                              KDL::Frame(KDL::Vector(0.0, g.abd_offset, 0.0))));
    c.addSegment(
        KDL::Segment(KDL::Joint(KDL::Joint::RotY), KDL::Frame(KDL::Vector(0.0, 0.0, -g.thigh))));
    c.addSegment(
        KDL::Segment(KDL::Joint(KDL::Joint::RotY), KDL::Frame(KDL::Vector(0.0, 0.0, -g.calf))));
    return c;
}

double now_ns()
{
    using clk = std::chrono::steady_clock;
    return static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(clk::now().time_since_epoch())
            .count());
}

} // namespace

int main()
{
    leg_geom_t g;
    leg_geom_default(&g);
    g.hip[0] = 0.20f;
    g.hip[1] = 0.12f;
    g.hip[2] = -0.02f;
    g.abd_offset = 0.06f;
    g.thigh = 0.25f;
    g.calf = 0.22f;
    if (leg_geom_check(&g) != LEG_IK_OK) {
        std::printf("bench_ik: bad geometry\n");
        return 1;
    }
    KDL::Chain chain = make_chain(g);
    KDL::ChainFkSolverPos_recursive fk(chain);

    // Reachable targets: feet of random joint angles inside the limits.
    const int n_targets = 2000;
    Rng rng{0xbe4c0001ull};
    std::vector<KDL::Vector> targets;
    std::vector<KDL::JntArray> near_q; // warm start: the target's joints off by 0.02 rad
    std::vector<float> targets_f;
    targets.reserve(n_targets);
    targets_f.reserve(3 * n_targets);
    for (int i = 0; i < n_targets; i++) {
        KDL::JntArray q(3);
        for (unsigned j = 0; j < 3; j++) {
            q(j) = rng.uniform(g.q_min[j] + 0.05, g.q_max[j] - 0.05);
        }
        KDL::Frame f;
        fk.JntToCart(q, f);
        // Both solvers get the same target: the float the node would carry.
        float p[3] = {static_cast<float>(f.p.x()), static_cast<float>(f.p.y()),
                      static_cast<float>(f.p.z())};
        targets.emplace_back(p[0], p[1], p[2]);
        KDL::JntArray w(3);
        for (unsigned j = 0; j < 3; j++) {
            w(j) = q(j) + 0.02;
        }
        near_q.push_back(w);
        targets_f.insert(targets_f.end(), p, p + 3);
    }

    // The machine may be shared: the solvers are timed alternately in rounds over the same
    // targets, and each one's best round (least disturbed) and median round are reported.
    Eigen::Matrix<double, 6, 1> weights;
    weights << 1.0, 1.0, 1.0, 0.0, 0.0, 0.0; // position only: orientation weights 0
    // KDL at its default tolerance and at a tight one, from a cold start; and at its default
    // tolerance warm-started next to the answer, as a controller reusing the previous tick's
    // solution would (KDL's best case).
    const int n_cfg = 3;
    const double eps_list[n_cfg] = {1e-5, 1e-9, 1e-5};
    const bool warm[n_cfg] = {false, false, true};
    KDL::ChainIkSolverPos_LMA lma0(chain, weights, eps_list[0], 500, 1e-15);
    KDL::ChainIkSolverPos_LMA lma1(chain, weights, eps_list[1], 500, 1e-15);
    KDL::ChainIkSolverPos_LMA lma2(chain, weights, eps_list[2], 500, 1e-15);
    KDL::ChainIkSolverPos_LMA *lma[n_cfg] = {&lma0, &lma1, &lma2};
    KDL::JntArray seed(3); // a neutral standing pose: every KDL solve starts cold from it
    seed(0) = 0.0;
    seed(1) = -0.6;
    seed(2) = 1.2;

    const int rounds = 9;
    std::vector<double> t_ours;
    std::vector<double> t_kdl[n_cfg];
    std::vector<float> q_ours(3 * n_targets);
    volatile float sink = 0.0f;
    KDL::JntArray q(3);
    for (int r = 0; r < rounds; r++) {
        double t0 = now_ns();
        const int reps = 5;
        for (int k = 0; k < reps; k++) {
            for (int i = 0; i < n_targets; i++) {
                (void)leg_ik_solve(&g, &targets_f[3 * i], &q_ours[3 * i]);
            }
            sink = sink + q_ours[static_cast<size_t>(k)];
        }
        t_ours.push_back((now_ns() - t0) / (static_cast<double>(reps) * n_targets));
        for (int e = 0; e < n_cfg; e++) {
            double t1 = now_ns();
            for (int i = 0; i < n_targets; i++) {
                (void)lma[e]->CartToJnt(warm[e] ? near_q[i] : seed, KDL::Frame(targets[i]), q);
            }
            t_kdl[e].push_back((now_ns() - t1) / n_targets);
            sink = sink + static_cast<float>(q(0));
        }
    }

    // Accuracy over every target, outside the timing, through KDL's double FK.
    double ours_err = 0.0;
    unsigned flagged = 0;
    for (int i = 0; i < n_targets; i++) {
        float qs[3];
        leg_ik_status_t s = leg_ik_solve(&g, &targets_f[3 * i], qs);
        if ((s & ~LEG_IK_SINGULAR) != 0) {
            flagged++;
        }
        KDL::JntArray qq(3);
        for (unsigned j = 0; j < 3; j++) {
            qq(j) = qs[j];
        }
        KDL::Frame f;
        fk.JntToCart(qq, f);
        ours_err = std::fmax(ours_err, (f.p - targets[i]).Norm());
    }
    double kdl_err[n_cfg] = {0.0, 0.0, 0.0};
    unsigned kdl_fail[n_cfg] = {0, 0, 0};
    for (int e = 0; e < n_cfg; e++) {
        for (int i = 0; i < n_targets; i++) {
            if (lma[e]->CartToJnt(warm[e] ? near_q[i] : seed, KDL::Frame(targets[i]), q) < 0) {
                kdl_fail[e]++;
            }
            KDL::Frame f;
            fk.JntToCart(q, f);
            kdl_err[e] = std::fmax(kdl_err[e], (f.p - targets[i]).Norm());
        }
    }
    auto best = [](std::vector<double> v) { return *std::min_element(v.begin(), v.end()); };
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    double ours_best = best(t_ours);
    double ours_med = median(t_ours);

    std::printf("bench_ik: %d reachable targets, 3-DOF leg (thigh %.2f m, calf %.2f m, "
                "abduction offset %.2f m)\n",
                n_targets, static_cast<double>(g.thigh), static_cast<double>(g.calf),
                static_cast<double>(g.abd_offset));
    std::printf("bench_ik: %d rounds, timed alternately; ns/solve as best round (median)\n",
                rounds);
    std::printf("bench_ik: leg_ik_solve (analytic, float): %9.1f ns (%.1f), worst round-trip "
                "error %.3g um, %u flagged\n",
                ours_best, ours_med, ours_err * 1e6, flagged);
    for (int e = 0; e < n_cfg; e++) {
        const char *start = warm[e] ? "warm" : "cold";
        std::printf("bench_ik: KDL ChainIkSolverPos_LMA eps %.0e %s (double): %9.1f ns (%.1f), "
                    "worst round-trip error %.3g um, %u not converged\n",
                    eps_list[e], start, best(t_kdl[e]), median(t_kdl[e]), kdl_err[e] * 1e6,
                    kdl_fail[e]);
        std::printf("bench_ik: ratio KDL(eps %.0e %s) / leg_ik_solve: %.0fx best, %.0fx median\n",
                    eps_list[e], start, best(t_kdl[e]) / ours_best, median(t_kdl[e]) / ours_med);
    }
    (void)sink;
    return 0;
}
