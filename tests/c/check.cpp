// The C++ header against the Python package, bit for bit: the same inputs, outputs and lines
// as tests/c/check.c (tests/test_c_api.py compares both), through asymbot.hpp. With
// ASYMBOT_CHECK_EIGEN (and Eigen on the include path) it also checks that the Eigen overloads
// give the std::array calls' values, and prints "eigen COMPARED MISMATCHES".

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "asymbot.hpp"
#include "check_io.h"

using asymbot::Mat3;
using asymbot::Mechanism;
using asymbot::Model;
using asymbot::Vec3;

namespace {

Vec3 at(const Set &s, int k, std::size_t i) { return {s.a[k][3 * i], s.a[k][3 * i + 1], s.a[k][3 * i + 2]}; }

template <class T, std::size_t N> void write(const std::array<T, N> &v) {
    if constexpr (std::is_same_v<T, double>) {
        put(v.data(), N);
    } else {
        for (const auto &part : v) write(part);
    }
}
void write(const std::pair<Mat3, Vec3> &v) { write(v.first), write(v.second); }

// one throwing call on every sample of s
template <class F> void each(const Set &s, F f) {
    for (std::size_t i = 0; i < s.n; i++) write(f(i));
}

const Model MODELS[] = {Model::Lumped, Model::Distributed};

void scalars(const Mechanism &m, const Set &s) {
    auto q = [&](std::size_t i) { return at(s, Q, i); };
    each(s, [&](std::size_t i) { return m.forward_kinematics(q(i)); });
    each(s, [&](std::size_t i) { return m.forward_kinematics_motion(q(i), at(s, QD, i), at(s, QDD, i)); });
    each(s, [&](std::size_t i) { return m.inverse_kinematics(at(s, X, i)); });
    each(s, [&](std::size_t i) { return m.jacobians(q(i)); });
    each(s, [&](std::size_t i) { return m.margins(q(i)); });
    each(s, [&](std::size_t i) { return m.constraint_residuals(q(i), at(s, X, i)); });
    each(s, [&](std::size_t i) { return m.task_jacobian(q(i)); });
    each(s, [&](std::size_t i) { return m.joint_rates(q(i), at(s, XD, i)); });
    each(s, [&](std::size_t i) { return m.joint_accelerations(q(i), at(s, QD, i), at(s, XDD, i)); });
    for (Model model : MODELS) {
        each(s, [&](std::size_t i) { return m.inverse_dynamics(q(i), at(s, QD, i), at(s, QDD, i), model); });
        each(s, [&](std::size_t i) { return m.forward_dynamics(q(i), at(s, QD, i), at(s, TAU, i), model); });
        each(s, [&](std::size_t i) { return m.mass_matrix(q(i), model); });
        each(s, [&](std::size_t i) { return m.bias_forces(q(i), at(s, QD, i), model); });
        each(s, [&](std::size_t i) { return m.gravity_forces(q(i), model); });
        each(s, [&](std::size_t i) { return m.dynamics_terms(q(i), at(s, QD, i), model); });
        // the noexcept variants write the same values as the throwing ones
        each(s, [&](std::size_t i) {
            std::array<Mat3, 3> d;
            ok(m.inverse_dynamics_derivatives(q(i), at(s, QD, i), at(s, QDD, i), d[0], d[1], d[2], model), "id derivatives", i);
            return d;
        });
        each(s, [&](std::size_t i) { return m.forward_dynamics_derivatives(q(i), at(s, QD, i), at(s, TAU, i), model); });
        const asymbot::ComputedTorque ctrl(m, {400.0, 900.0, 1600.0}, {40.0, 60.0, 80.0}, model);
        each(s, [&](std::size_t i) {
            std::size_t j = (i + 1) % s.n;
            return ctrl.step(q(i), at(s, QD, i), q(j), at(s, QD, j), at(s, QDD, j));
        });
    }
}

void batches(const Mechanism &m, const Set &s, uint8_t *codes) {
    const std::size_t n = s.n;
    std::vector<double> b0(27 * n), b1(27 * n), b2(27 * n);
    double *o0 = b0.data(), *o1 = b1.data(), *o2 = b2.data();
    const double *o[3] = {o0, o1, o2};
    auto done = [&](const char *name, int status, std::size_t w0, std::size_t w1, std::size_t w2) {
        const std::size_t w[3] = {w0, w1, w2};
        batch_done(name, status, n, o, w, codes);
    };
    const double *const *a = s.a;
    done("fk", m.forward_kinematics_batch(n, a[Q], o0, codes), 3, 0, 0);
    done("fk motion", m.forward_kinematics_motion_batch(n, a[Q], a[QD], a[QDD], o0, o1, o2, codes), 3, 3, 3);
    done("ik", m.inverse_kinematics_batch(n, a[X], o0, codes), 3, 0, 0);
    done("jacobians", m.jacobians_batch(n, a[Q], o0, o1, codes), 9, 9, 0);
    done("margins", m.margins_batch(n, a[Q], o0, codes), 4, 0, 0);
    done("constraint residuals", m.constraint_residuals_batch(n, a[Q], a[X], o0, codes), 3, 0, 0);
    done("task jacobian", m.task_jacobian_batch(n, a[Q], o0, codes), 9, 0, 0);
    done("joint rates", m.joint_rates_batch(n, a[Q], a[XD], o0, codes), 3, 0, 0);
    done("joint accelerations", m.joint_accelerations_batch(n, a[Q], a[QD], a[XDD], o0, codes), 3, 0, 0);
    for (Model model : MODELS) {
        done("id", m.inverse_dynamics_batch(n, a[Q], a[QD], a[QDD], o0, codes, model), 3, 0, 0);
        done("fd", m.forward_dynamics_batch(n, a[Q], a[QD], a[TAU], o0, codes, model), 3, 0, 0);
        done("M", m.mass_matrix_batch(n, a[Q], o0, codes, model), 9, 0, 0);
        done("h", m.bias_forces_batch(n, a[Q], a[QD], o0, codes, model), 3, 0, 0);
        done("G", m.gravity_forces_batch(n, a[Q], o0, codes, model), 3, 0, 0);
        done("terms", m.dynamics_terms_batch(n, a[Q], a[QD], o0, o1, codes, model), 9, 3, 0);
        done("id derivatives", m.inverse_dynamics_derivatives_batch(n, a[Q], a[QD], a[QDD], o0, o1, o2, codes, model), 9, 9, 9);
        done("fd derivatives", m.forward_dynamics_derivatives_batch(n, a[Q], a[QD], a[TAU], o0, o1, o2, codes, model), 9, 9, 9);
    }
}

// the status of a throwing call (0 if it returned)
template <class F> int status_of(F f) {
    try {
        f();
        return 0;
    } catch (const asymbot::Error &e) {
        return e.status();
    }
}

void refusals(const Mechanism &m, const char *params_path) {
    const Vec3 zero{0, 0, 0}, home{0.0, 0.78539816339744828, 0.78539816339744828};
    show("unreachable", status_of([&] { m.forward_kinematics({0.29, 0.0, 0.0}); }));
    Vec3 tau;
    show("singular", m.inverse_dynamics({0.0, 2e-7, 2e-7}, zero, zero, tau));
    show("nan", status_of([&] { m.inverse_dynamics({0.0, NAN, 0.8}, zero, zero, Model::Distributed); }));
    // NULL and unknown models cannot be said through the header: its C calls say them
    show("null_input", asymbot_inverse_dynamics(m.get(), ASYMBOT_LUMPED, nullptr, zero.data(), zero.data(), tau.data()));
    show("null_output", asymbot_mass_matrix(m.get(), ASYMBOT_LUMPED, home.data(), nullptr));
    show("null_mechanism", asymbot_forward_kinematics(nullptr, home.data(), tau.data()));
    Mat3 mm;
    show("unknown_model", m.mass_matrix(home, mm, Model(7)));
    double rows[6] = {0.0, 0.8, 0.8, 0.0, 0.7, 0.9};
    show("overlap", m.forward_kinematics_batch(2, rows, rows + 3));
    show("null_batch", m.inverse_dynamics_batch(1, home.data(), zero.data(), nullptr, tau.data()));
    asymbot::Params p = asymbot::Params::paper();
    show("unknown_parameter", status_of([&] { p.set("m9", 1.0); }));
    show("invalid_parameter", status_of([&] { p.set("a2", -0.3); }));
    std::printf("get\t%.17g\t%d\n", p.get("a2"), int(std::isnan(p.get("m9"))));
    show("missing_file", status_of([&] { asymbot::Params::from_toml("no/such/file.toml"); }));
    show("file", status_of([&] { Mechanism::from_toml(params_path); }));
    int status = -1;
    AsymbotComputedTorque *c = asymbot_computed_torque_new(m.get(), ASYMBOT_LUMPED, zero.data(), nullptr, &status);
    show("null_gain", c == nullptr ? status : -1);
}

#ifdef ASYMBOT_CHECK_EIGEN
// the Eigen overloads against the std::array calls, on every sample
void eigen(const Mechanism &m, const Set &s) {
    std::size_t compared = 0, mismatches = 0;
    auto same = [&](const auto &e, const auto &a) {
        for (std::size_t k = 0; k < a.size(); k++) {
            // Eigen's matrices are read row by row, as the row-major arrays
            double v = e(Eigen::Index(k / e.cols()), Eigen::Index(k % e.cols()));
            mismatches += v != a[k];
            compared++;
        }
    };
    for (std::size_t i = 0; i < s.n; i++) {
        Vec3 qa = at(s, Q, i), qda = at(s, QD, i), qdda = at(s, QDD, i);
        Eigen::Vector3d q(qa[0], qa[1], qa[2]), qd(qda[0], qda[1], qda[2]), qdd(qdda[0], qdda[1], qdda[2]);
        same(m.forward_kinematics(q), m.forward_kinematics(qa));
        same(m.inverse_kinematics(m.forward_kinematics(q)), m.inverse_kinematics(m.forward_kinematics(qa)));
        same(m.task_jacobian(q), m.task_jacobian(qa));
        same(m.joint_rates(q, qd), m.joint_rates(qa, qda));
        for (Model model : MODELS) {
            same(m.inverse_dynamics(q, qd, qdd, model), m.inverse_dynamics(qa, qda, qdda, model));
            same(m.forward_dynamics(q, qd, qdd, model), m.forward_dynamics(qa, qda, qdda, model));
            same(m.mass_matrix(q, model), m.mass_matrix(qa, model));
            same(m.bias_forces(q, qd, model), m.bias_forces(qa, qda, model));
            same(m.gravity_forces(2.0 * q - q, model), m.gravity_forces(qa, model));
        }
    }
    std::printf("eigen\t%zu\t%zu\n", compared, mismatches);
}
#endif

}  // namespace

int main(int argc, char **argv) {
    Set good, mixed;
    double *in = read_inputs(argc, argv, &good, &mixed);
    try {
        const Mechanism m = Mechanism::from_toml(argv[1]);
        std::printf("simd\t%s\n", m.simd_level());
        scalars(m, good);
        std::vector<uint8_t> codes(mixed.n);
        batches(m, good, nullptr);
        batches(m, mixed, codes.data());
        batches(m, mixed, nullptr);
        refusals(m, argv[1]);
#ifdef ASYMBOT_CHECK_EIGEN
        eigen(m, good);
#endif
    } catch (const asymbot::Error &e) {
        std::fprintf(stderr, "%s: %s\n", e.name(), e.what());
        return 1;
    }
    std::fclose(out);
    std::free(in);
    return 0;
}
