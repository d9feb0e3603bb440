// Pinocchio's rnea and aba on the biped's URDF, timed in C++ in the same process and
// the same interleaved rounds as lagrangen's inverse_dynamics and forward_dynamics from
// the header generated from that URDF's import (`cargo xtask bench-peers`, step
// `pinocchio-timing`; bench/urdf/steps.rs builds and runs it).
//
// Build (what bench/urdf/steps.rs runs; PREFIX is the venv's cmeel.prefix):
//   g++ -O2 -std=c++17 -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
//     -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
//     -I target/bench-peers/urdf -isystem PREFIX/include -isystem PREFIX/include/eigen3
//     pinocchio_timing.cpp -L PREFIX/lib -Wl,-rpath,PREFIX/lib
//     -lpinocchio_parsers -lpinocchio_default -lboost_filesystem -lm
// With PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION (what Pinocchio's pkg-config file says)
// rnea and aba for double are the explicit instantiations in libpinocchio_default.so,
// compiled as the wheel was built; one call into the library per evaluation.
// lagrangen's functions are the header's static inline ones, each wrapped in a noipa
// function: one out-of-line call per evaluation too.
//
// Usage: pinocchio_timing URDF [ROUNDS]
// 1. pinocchio::urdf::buildModel(URDF): four revolute joints th0..th3 (checked), gravity
//    (0, 0, -9.81), which is the imported model's field a = (0, 9.81). Its joint space
//    inertia is singular: the link between th0 and th1 has no mass and the two joints
//    share their axis and origin, so only th0 + th1 moves anything, and aba on it gives
//    NaN. rnea needs no inverse and runs on it, with th0 moving as lagrangen's
//    prescribed base angle does. aba runs on the model with th0 locked at 0
//    (pinocchio::buildReducedModel): the three joints th1..th3, the same as lagrangen's
//    model with r = rd = th0_ddot = 0.
// 2. N random states (fixed seed): q4 = (th0, th1, th2, th3), v4, a4 in the ranges of
//    xtask/peers/forward_harness.c; for the locked model q3, v3, a3 their last three
//    entries and tau3 = rnea(locked, q3, v3, a3). lagrangen's q = (th1, th2, th3),
//    r = (th0), rd = (th0_dot), a = (0, 9.81, th0_ddot), and for forward_dynamics
//    u = inverse_dynamics(q, qd, qdd, r, rd, a).
// 3. Checks before timing, relative to max(1, |reference|): inverse_dynamics against
//    rnea's rows th1..th3; forward_dynamics(u) against qdd; aba(locked, tau3) against
//    a3; forward_dynamics at r = rd = th0_ddot = 0 with u = tau3 against aba's a3.
//    Exits 1 above the tolerances.
// 4. ROUNDS rounds; in each, the five timed calls in turn (the order rotated every
//    round), each over all N states. Prints the median and fastest round in ns per call.
//
// Output lines read by bench/urdf/steps.rs:
//   version PINOCCHIO_VERSION
//   eigen MAJOR.MINOR.PATCH
//   nq NQ NQ_LOCKED
//   check WHAT max_rel_err tolerance
//   time FUNCTION IMPL median_ns min_ns
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <string>
#include <vector>

#include "wheeled_biped.h"

namespace {

constexpr int N = 1000;
constexpr int MAX_ROUNDS = 1001;
constexpr double ID_TOL = 1e-10;
constexpr double FD_TOL = 1e-9;
constexpr double PI = 3.14159265358979323846;

volatile double sink;

std::uint64_t rng_state = 0x6c616772616e6765ULL; // the seed of forward_harness.c

double uniform(double lo, double hi) {
    // splitmix64
    std::uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return lo + (hi - lo) * (static_cast<double>(z >> 11) * 0x1.0p-53);
}

struct State {
    Eigen::VectorXd q4, v4, a4;       // Pinocchio's four joints th0, th1, th2, th3
    Eigen::VectorXd q3, v3, a3, tau3; // the model with th0 locked: th1, th2, th3
    double q[3], qd[3], qdd[3], r[1], rd[1], a[3], u[3]; // lagrangen's
};

std::vector<State> S;
wheeled_biped_coeffs_t K;

__attribute__((noipa)) void lg_id(const State &s, double tau[3]) {
    wheeled_biped_inverse_dynamics(&K, s.q, s.qd, s.qdd, s.r, s.rd, s.a, tau);
}

__attribute__((noipa)) void lg_fd(const State &s, double qdd[3]) {
    wheeled_biped_forward_dynamics(&K, s.q, s.qd, s.u, s.r, s.rd, s.a, qdd);
}

double rel_err(double x, double ref) { return std::fabs(x - ref) / std::fmax(1.0, std::fabs(ref)); }

double now_ns() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

const pinocchio::Model *MODEL, *LOCKED;
pinocchio::Data *DATA, *LOCKED_DATA;

void make_states() {
    wheeled_biped_params_t p = wheeled_biped_default_params();
    wheeled_biped_coeffs(&p, &K);
    S.resize(N);
    for (State &s : S) {
        s.q4.resize(4), s.v4.resize(4), s.a4.resize(4);
        for (int j = 0; j < 4; j++) {
            s.q4[j] = uniform(-PI, PI);
            s.v4[j] = uniform(-10.0, 10.0);
            s.a4[j] = uniform(-50.0, 50.0);
        }
        for (int i = 0; i < 3; i++) s.q[i] = s.q4[i + 1], s.qd[i] = s.v4[i + 1], s.qdd[i] = s.a4[i + 1];
        s.r[0] = s.q4[0], s.rd[0] = s.v4[0];
        s.a[0] = 0.0, s.a[1] = 9.81, s.a[2] = s.a4[0];
        wheeled_biped_inverse_dynamics(&K, s.q, s.qd, s.qdd, s.r, s.rd, s.a, s.u);
        s.q3 = s.q4.tail(3), s.v3 = s.v4.tail(3), s.a3 = s.a4.tail(3);
        s.tau3 = pinocchio::rnea(*LOCKED, *LOCKED_DATA, s.q3, s.v3, s.a3);
    }
}

bool check() {
    double id = 0, fd = 0, aba = 0, fd_aba = 0;
    for (const State &s : S) {
        double tau[3], qdd[3];
        lg_id(s, tau);
        lg_fd(s, qdd);
        const Eigen::VectorXd tau4 = pinocchio::rnea(*MODEL, *DATA, s.q4, s.v4, s.a4);
        const Eigen::VectorXd a3 = pinocchio::aba(*LOCKED, *LOCKED_DATA, s.q3, s.v3, s.tau3);
        // lagrangen's model with the base angle still at 0, as in the locked model.
        const double r0[1] = {0.0}, rd0[1] = {0.0}, a0[3] = {0.0, 9.81, 0.0}, u[3] = {s.tau3[0], s.tau3[1], s.tau3[2]};
        double qdd0[3];
        wheeled_biped_forward_dynamics(&K, s.q, s.qd, u, r0, rd0, a0, qdd0);
        for (int i = 0; i < 3; i++) {
            id = std::max(id, rel_err(tau[i], tau4[i + 1]));
            fd = std::max(fd, rel_err(qdd[i], s.qdd[i]));
            aba = std::max(aba, rel_err(a3[i], s.a3[i]));
            fd_aba = std::max(fd_aba, rel_err(qdd0[i], a3[i]));
        }
    }
    std::printf("check inverse_dynamics-vs-rnea %.3g %.0e\n", id, ID_TOL);
    std::printf("check forward_dynamics-of-inverse_dynamics %.3g %.0e\n", fd, FD_TOL);
    std::printf("check aba-of-rnea %.3g %.0e\n", aba, FD_TOL);
    std::printf("check forward_dynamics-vs-aba %.3g %.0e\n", fd_aba, FD_TOL);
    return id <= ID_TOL && fd <= FD_TOL && aba <= FD_TOL && fd_aba <= FD_TOL;
}

// One round of one function over all N states: ns per call.
double bench_rnea() {
    double acc = 0, t0 = now_ns();
    for (const State &s : S) acc += pinocchio::rnea(*MODEL, *DATA, s.q4, s.v4, s.a4)[3];
    double t1 = now_ns();
    sink = sink + acc;
    return (t1 - t0) / N;
}

double bench_rnea_locked() {
    double acc = 0, t0 = now_ns();
    for (const State &s : S) acc += pinocchio::rnea(*LOCKED, *LOCKED_DATA, s.q3, s.v3, s.a3)[2];
    double t1 = now_ns();
    sink = sink + acc;
    return (t1 - t0) / N;
}

double bench_aba() {
    double acc = 0, t0 = now_ns();
    for (const State &s : S) acc += pinocchio::aba(*LOCKED, *LOCKED_DATA, s.q3, s.v3, s.tau3)[2];
    double t1 = now_ns();
    sink = sink + acc;
    return (t1 - t0) / N;
}

double bench_lg_id() {
    double acc = 0, t0 = now_ns();
    for (const State &s : S) {
        double out[3];
        lg_id(s, out);
        acc += out[0] + out[1] + out[2];
    }
    double t1 = now_ns();
    sink = sink + acc;
    return (t1 - t0) / N;
}

double bench_lg_fd() {
    double acc = 0, t0 = now_ns();
    for (const State &s : S) {
        double out[3];
        lg_fd(s, out);
        acc += out[0] + out[1] + out[2];
    }
    double t1 = now_ns();
    sink = sink + acc;
    return (t1 - t0) / N;
}

struct Bench {
    const char *function, *impl;
    double (*run)();
};

const Bench BENCHES[] = {
    {"rnea", "pinocchio", bench_rnea},
    {"rnea", "pinocchio-th0-locked", bench_rnea_locked},
    {"inverse_dynamics", "lagrangen", bench_lg_id},
    {"aba", "pinocchio-th0-locked", bench_aba},
    {"forward_dynamics", "lagrangen", bench_lg_fd},
};
constexpr int NBENCH = sizeof BENCHES / sizeof BENCHES[0];

void time_all(int rounds) {
    static double t[NBENCH][MAX_ROUNDS];
    for (const Bench &b : BENCHES) b.run(); // warm-up
    for (int r = 0; r < rounds; r++) {
        for (int j = 0; j < NBENCH; j++) {
            int b = (j + r) % NBENCH;
            t[b][r] = BENCHES[b].run();
        }
    }
    for (int b = 0; b < NBENCH; b++) {
        std::sort(t[b], t[b] + rounds);
        std::printf("time %s %s %.2f %.2f\n", BENCHES[b].function, BENCHES[b].impl, t[b][rounds / 2], t[b][0]);
    }
}

} // namespace

int main(int argc, char **argv) {
    if (argc < 2 || argc > 3) {
        std::fprintf(stderr, "usage: pinocchio_timing URDF [ROUNDS]\n");
        return 2;
    }
    int rounds = argc > 2 ? std::atoi(argv[2]) : 31;
    if (rounds < 1 || rounds > MAX_ROUNDS) {
        std::fprintf(stderr, "pinocchio_timing: ROUNDS must be 1 to %d\n", MAX_ROUNDS);
        return 2;
    }
    pinocchio::Model model;
    try {
        pinocchio::urdf::buildModel(std::string(argv[1]), model);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "pinocchio_timing: cannot load %s: %s\n", argv[1], e.what());
        return 1;
    }
    const std::vector<std::string> expected = {"universe", "th0", "th1", "th2", "th3"};
    if (model.names != expected || model.nq != 4 || model.nv != 4) {
        std::fprintf(stderr, "pinocchio_timing: %s: expected the joints th0, th1, th2, th3, one coordinate each\n",
                     argv[1]);
        return 1;
    }
    model.gravity.linear(Eigen::Vector3d(0.0, 0.0, -9.81));
    const std::vector<pinocchio::JointIndex> lock = {model.getJointId("th0")};
    pinocchio::Model locked = pinocchio::buildReducedModel(model, lock, Eigen::VectorXd::Zero(model.nq).eval());
    const std::vector<std::string> expected_locked = {"universe", "th1", "th2", "th3"};
    if (locked.names != expected_locked || locked.nq != 3) {
        std::fprintf(stderr, "pinocchio_timing: locking th0 did not leave the joints th1, th2, th3\n");
        return 1;
    }
    locked.gravity = model.gravity;
    pinocchio::Data data(model), locked_data(locked);
    MODEL = &model, DATA = &data, LOCKED = &locked, LOCKED_DATA = &locked_data;
    std::printf("version %s\n", PINOCCHIO_VERSION);
    std::printf("eigen %d.%d.%d\n", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
    std::printf("nq %d %d\n", model.nq, locked.nq);
    make_states();
    if (!check()) {
        std::fprintf(stderr, "pinocchio_timing: DISAGREEMENT before timing (see the check lines)\n");
        return 1;
    }
    time_all(rounds);
    return 0;
}
