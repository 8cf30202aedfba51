// asymbot.hpp: a header-only C++17 layer over the C API of asymbot (asymbot.h, libasymbot_c).
//
// asymbot::Mechanism owns an AsymbotMechanism (RAII, movable, not copyable); its methods are
// the C calls without the prefix, on std::array<double, 3> (Vec3) and row-major
// std::array<double, 9> (Mat3), the model last as in the Python API. Each call comes twice:
//
//   Vec3 tau = m.inverse_dynamics(q, qd, qdd, asymbot::Model::Distributed);   // throws asymbot::Error
//   int status = m.inverse_dynamics(q, qd, qdd, tau, asymbot::Model::Distributed);  // noexcept, 0 = ok
//
// The throwing calls are for setup and tools; the noexcept ones, which return the status
// (asymbot_last_error_message() says why), allocate nothing and are for real-time code.
// Where Eigen is on the include path (and ASYMBOT_NO_EIGEN is not defined), the throwing
// calls also take and return Eigen::Vector3d and Eigen::Matrix3d. docs/embedding.md shows a
// ros2_control controller calling it.

#ifndef ASYMBOT_HPP
#define ASYMBOT_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include "asymbot.h"

#if !defined(ASYMBOT_NO_EIGEN) && defined(__has_include)
#if __has_include(<Eigen/Core>)
#include <Eigen/Core>
#define ASYMBOT_HAS_EIGEN 1
#endif
#endif

namespace asymbot {

/// A vector of 3 values: q = (q1 m, q2 rad, q3 rad), x (m), tau = (tau1 N, tau2 N m, tau3 N m).
using Vec3 = std::array<double, 3>;
/// A 3x3 matrix, row-major: [3*i+j] = entry (i, j) (of a derivative, d out_i / d in_j).
using Mat3 = std::array<double, 9>;

/// The mass model.
enum class Model : int { Lumped = ASYMBOT_LUMPED, Distributed = ASYMBOT_DISTRIBUTED };

/// A refused call: what() is the library's message, status() its ASYMBOT_STATUS_* code.
class Error : public std::runtime_error {
public:
    Error(int status, const char *message) : std::runtime_error(message), status_(status) {}
    /// The status (ASYMBOT_STATUS_*).
    int status() const noexcept { return status_; }
    /// Its name ("out_of_reach", ...).
    const char *name() const noexcept { return asymbot_status_name(status_); }

private:
    int status_;
};

namespace detail {
/// Throws the Error of a non-zero status.
inline void check(int status) {
    if (status != 0) throw Error(status, asymbot_last_error_message());
}
/// p, or the Error of its status if it is NULL.
template <class T> T *made(T *p, int status) {
    if (p == nullptr) throw Error(status, asymbot_last_error_message());
    return p;
}
/// An owner of a C object freed by `Free`.
template <class T, void (*Free)(T *)> class Owner {
public:
    explicit Owner(T *p) noexcept : p_(p) {}
    Owner(Owner &&o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    Owner &operator=(Owner &&o) noexcept {
        if (this != &o) Free(std::exchange(p_, std::exchange(o.p_, nullptr)));
        return *this;
    }
    Owner(const Owner &) = delete;
    Owner &operator=(const Owner &) = delete;
    ~Owner() { Free(p_); }
    T *get() const noexcept { return p_; }

private:
    T *p_;
};
}  // namespace detail

/// Mechanism parameters (SI units), every field of Table 1 by name; the slender-rod inertias
/// I_AC, I_CE and I_par follow their bars unless set.
class Params {
public:
    /// Table 1 of the paper.
    static Params paper() { return Params(detail::made(asymbot_params_paper(), ASYMBOT_STATUS_INTERNAL_ERROR)); }
    /// The parameter file at `path` (as `asymbot params --out` writes it).
    static Params from_toml(const std::string &path) {
        int status = 0;
        AsymbotParams *p = asymbot_params_from_toml(path.c_str(), &status);
        return Params(detail::made(p, status));
    }
    /// Sets a field (as Python's Params.replace); throws on an unknown name or invalid value.
    void set(const std::string &name, double value) { detail::check(asymbot_params_set(p_.get(), name.c_str(), value)); }
    /// A field; NaN for an unknown name.
    double get(const std::string &name) const noexcept { return asymbot_params_get(p_.get(), name.c_str()); }
    /// The C object.
    const AsymbotParams *c_params() const noexcept { return p_.get(); }

private:
    explicit Params(AsymbotParams *p) noexcept : p_(p) {}
    detail::Owner<AsymbotParams, asymbot_params_free> p_;
};

/// A mechanism: immutable, callable from any number of threads at once.
class Mechanism {
public:
    /// The mechanism of `params` (copied): the SIMD level of its batches read now, its
    /// batches on the calling thread.
    explicit Mechanism(const Params &params) : m_(make(params.c_params())) {}
    /// Table 1 of the paper.
    static Mechanism paper() { return Mechanism(Params::paper()); }
    /// The parameters of the file at `path`.
    static Mechanism from_toml(const std::string &path) { return Mechanism(Params::from_toml(path)); }
    /// A copy whose batches spread over all cores from 4096 samples on (not real-time).
    Mechanism with_threads(bool threads) const {
        int status = 0;
        return Mechanism(detail::made(asymbot_mechanism_with_threads(get(), threads, &status), status));
    }
    /// A copy with another singularity threshold (finite, >= 0).
    Mechanism with_singular_tol(double tol) const {
        int status = 0;
        return Mechanism(detail::made(asymbot_mechanism_with_singular_tol(get(), tol, &status), status));
    }
    /// The SIMD level of the batches ("scalar", "sse2", "avx2", "avx512").
    const char *simd_level() const noexcept { return asymbot_mechanism_simd_level(get()); }
    /// The C object, for the C calls.
    const AsymbotMechanism *get() const noexcept { return m_.get(); }

    // -- the scalar calls: throwing, then noexcept returning the status --------------------

    Vec3 forward_kinematics(const Vec3 &q) const { return out1<Vec3>([&](Vec3 &x) { return forward_kinematics(q, x); }); }
    int forward_kinematics(const Vec3 &q, Vec3 &x) const noexcept { return asymbot_forward_kinematics(get(), q.data(), x.data()); }

    std::array<Vec3, 3> forward_kinematics_motion(const Vec3 &q, const Vec3 &qd, const Vec3 &qdd) const {
        return out1<std::array<Vec3, 3>>([&](std::array<Vec3, 3> &o) { return forward_kinematics_motion(q, qd, qdd, o[0], o[1], o[2]); });
    }
    int forward_kinematics_motion(const Vec3 &q, const Vec3 &qd, const Vec3 &qdd, Vec3 &x, Vec3 &xd, Vec3 &xdd) const noexcept {
        return asymbot_forward_kinematics_motion(get(), q.data(), qd.data(), qdd.data(), x.data(), xd.data(), xdd.data());
    }

    Vec3 inverse_kinematics(const Vec3 &x) const { return out1<Vec3>([&](Vec3 &q) { return inverse_kinematics(x, q); }); }
    int inverse_kinematics(const Vec3 &x, Vec3 &q) const noexcept { return asymbot_inverse_kinematics(get(), x.data(), q.data()); }

    std::array<Mat3, 2> jacobians(const Vec3 &q) const {
        return out1<std::array<Mat3, 2>>([&](std::array<Mat3, 2> &o) { return jacobians(q, o[0], o[1]); });
    }
    int jacobians(const Vec3 &q, Mat3 &Jx, Mat3 &Jq) const noexcept { return asymbot_jacobians(get(), q.data(), Jx.data(), Jq.data()); }

    std::array<double, 4> margins(const Vec3 &q) const {
        return out1<std::array<double, 4>>([&](std::array<double, 4> &o) { return margins(q, o); });
    }
    int margins(const Vec3 &q, std::array<double, 4> &margins) const noexcept { return asymbot_margins(get(), q.data(), margins.data()); }

    Vec3 constraint_residuals(const Vec3 &q, const Vec3 &x) const {
        return out1<Vec3>([&](Vec3 &phi) { return constraint_residuals(q, x, phi); });
    }
    int constraint_residuals(const Vec3 &q, const Vec3 &x, Vec3 &phi) const noexcept {
        return asymbot_constraint_residuals(get(), q.data(), x.data(), phi.data());
    }

    Mat3 task_jacobian(const Vec3 &q) const { return out1<Mat3>([&](Mat3 &J) { return task_jacobian(q, J); }); }
    int task_jacobian(const Vec3 &q, Mat3 &J) const noexcept { return asymbot_task_jacobian(get(), q.data(), J.data()); }

    Vec3 joint_rates(const Vec3 &q, const Vec3 &xd) const { return out1<Vec3>([&](Vec3 &qd) { return joint_rates(q, xd, qd); }); }
    int joint_rates(const Vec3 &q, const Vec3 &xd, Vec3 &qd) const noexcept { return asymbot_joint_rates(get(), q.data(), xd.data(), qd.data()); }

    Vec3 joint_accelerations(const Vec3 &q, const Vec3 &qd, const Vec3 &xdd) const {
        return out1<Vec3>([&](Vec3 &qdd) { return joint_accelerations(q, qd, xdd, qdd); });
    }
    int joint_accelerations(const Vec3 &q, const Vec3 &qd, const Vec3 &xdd, Vec3 &qdd) const noexcept {
        return asymbot_joint_accelerations(get(), q.data(), qd.data(), xdd.data(), qdd.data());
    }

    Vec3 inverse_dynamics(const Vec3 &q, const Vec3 &qd, const Vec3 &qdd, Model model = Model::Lumped) const {
        return out1<Vec3>([&](Vec3 &tau) { return inverse_dynamics(q, qd, qdd, tau, model); });
    }
    int inverse_dynamics(const Vec3 &q, const Vec3 &qd, const Vec3 &qdd, Vec3 &tau, Model model = Model::Lumped) const noexcept {
        return asymbot_inverse_dynamics(get(), int(model), q.data(), qd.data(), qdd.data(), tau.data());
    }

    Vec3 forward_dynamics(const Vec3 &q, const Vec3 &qd, const Vec3 &tau, Model model = Model::Lumped) const {
        return out1<Vec3>([&](Vec3 &qdd) { return forward_dynamics(q, qd, tau, qdd, model); });
    }
    int forward_dynamics(const Vec3 &q, const Vec3 &qd, const Vec3 &tau, Vec3 &qdd, Model model = Model::Lumped) const noexcept {
        return asymbot_forward_dynamics(get(), int(model), q.data(), qd.data(), tau.data(), qdd.data());
    }

    Mat3 mass_matrix(const Vec3 &q, Model model = Model::Lumped) const {
        return out1<Mat3>([&](Mat3 &M) { return mass_matrix(q, M, model); });
    }
    int mass_matrix(const Vec3 &q, Mat3 &M, Model model = Model::Lumped) const noexcept {
        return asymbot_mass_matrix(get(), int(model), q.data(), M.data());
    }

    Vec3 bias_forces(const Vec3 &q, const Vec3 &qd, Model model = Model::Lumped) const {
        return out1<Vec3>([&](Vec3 &h) { return bias_forces(q, qd, h, model); });
    }
    int bias_forces(const Vec3 &q, const Vec3 &qd, Vec3 &h, Model model = Model::Lumped) const noexcept {
        return asymbot_bias_forces(get(), int(model), q.data(), qd.data(), h.data());
    }

    Vec3 gravity_forces(const Vec3 &q, Model model = Model::Lumped) const {
        return out1<Vec3>([&](Vec3 &G) { return gravity_forces(q, G, model); });
    }
    int gravity_forces(const Vec3 &q, Vec3 &G, Model model = Model::Lumped) const noexcept {
        return asymbot_gravity_forces(get(), int(model), q.data(), G.data());
    }

    std::pair<Mat3, Vec3> dynamics_terms(const Vec3 &q, const Vec3 &qd, Model model = Model::Lumped) const {
        return out1<std::pair<Mat3, Vec3>>([&](std::pair<Mat3, Vec3> &o) { return dynamics_terms(q, qd, o.first, o.second, model); });
    }
    int dynamics_terms(const Vec3 &q, const Vec3 &qd, Mat3 &M, Vec3 &h, Model model = Model::Lumped) const noexcept {
        return asymbot_dynamics_terms(get(), int(model), q.data(), qd.data(), M.data(), h.data());
    }

    /// (d tau/dq, d tau/dqd, d tau/dqdd = M)
    std::array<Mat3, 3> inverse_dynamics_derivatives(const Vec3 &q, const Vec3 &qd, const Vec3 &qdd, Model model = Model::Lumped) const {
        return out1<std::array<Mat3, 3>>(
            [&](std::array<Mat3, 3> &o) { return inverse_dynamics_derivatives(q, qd, qdd, o[0], o[1], o[2], model); });
    }
    int inverse_dynamics_derivatives(const Vec3 &q, const Vec3 &qd, const Vec3 &qdd, Mat3 &dtau_dq, Mat3 &dtau_dqd,
                                     Mat3 &dtau_dqdd, Model model = Model::Lumped) const noexcept {
        return asymbot_inverse_dynamics_derivatives(get(), int(model), q.data(), qd.data(), qdd.data(), dtau_dq.data(),
                                                    dtau_dqd.data(), dtau_dqdd.data());
    }

    /// (d qdd/dq, d qdd/dqd, d qdd/dtau = M^-1)
    std::array<Mat3, 3> forward_dynamics_derivatives(const Vec3 &q, const Vec3 &qd, const Vec3 &tau, Model model = Model::Lumped) const {
        return out1<std::array<Mat3, 3>>(
            [&](std::array<Mat3, 3> &o) { return forward_dynamics_derivatives(q, qd, tau, o[0], o[1], o[2], model); });
    }
    int forward_dynamics_derivatives(const Vec3 &q, const Vec3 &qd, const Vec3 &tau, Mat3 &dqdd_dq, Mat3 &dqdd_dqd,
                                     Mat3 &dqdd_dtau, Model model = Model::Lumped) const noexcept {
        return asymbot_forward_dynamics_derivatives(get(), int(model), q.data(), qd.data(), tau.data(), dqdd_dq.data(),
                                                    dqdd_dqd.data(), dqdd_dtau.data());
    }

    // -- batches of n samples (rows of 3 values, 9 for a matrix, 4 for the margins), noexcept:
    // the status; codes NULL: stop at the first bad sample, else a code per sample and NaN rows

    int forward_kinematics_batch(std::size_t n, const double *q, double *x, std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_forward_kinematics_batch(get(), n, q, x, codes);
    }
    int inverse_kinematics_batch(std::size_t n, const double *x, double *q, std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_inverse_kinematics_batch(get(), n, x, q, codes);
    }
    int forward_kinematics_motion_batch(std::size_t n, const double *q, const double *qd, const double *qdd, double *x,
                                        double *xd, double *xdd, std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_forward_kinematics_motion_batch(get(), n, q, qd, qdd, x, xd, xdd, codes);
    }
    int jacobians_batch(std::size_t n, const double *q, double *Jx, double *Jq, std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_jacobians_batch(get(), n, q, Jx, Jq, codes);
    }
    int margins_batch(std::size_t n, const double *q, double *margins, std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_margins_batch(get(), n, q, margins, codes);
    }
    int constraint_residuals_batch(std::size_t n, const double *q, const double *x, double *phi, std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_constraint_residuals_batch(get(), n, q, x, phi, codes);
    }
    int task_jacobian_batch(std::size_t n, const double *q, double *J, std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_task_jacobian_batch(get(), n, q, J, codes);
    }
    int joint_rates_batch(std::size_t n, const double *q, const double *xd, double *qd, std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_joint_rates_batch(get(), n, q, xd, qd, codes);
    }
    int joint_accelerations_batch(std::size_t n, const double *q, const double *qd, const double *xdd, double *qdd,
                                  std::uint8_t *codes = nullptr) const noexcept {
        return asymbot_joint_accelerations_batch(get(), n, q, qd, xdd, qdd, codes);
    }
    int inverse_dynamics_batch(std::size_t n, const double *q, const double *qd, const double *qdd, double *tau,
                               std::uint8_t *codes = nullptr, Model model = Model::Lumped) const noexcept {
        return asymbot_inverse_dynamics_batch(get(), int(model), n, q, qd, qdd, tau, codes);
    }
    int forward_dynamics_batch(std::size_t n, const double *q, const double *qd, const double *tau, double *qdd,
                               std::uint8_t *codes = nullptr, Model model = Model::Lumped) const noexcept {
        return asymbot_forward_dynamics_batch(get(), int(model), n, q, qd, tau, qdd, codes);
    }
    int mass_matrix_batch(std::size_t n, const double *q, double *M, std::uint8_t *codes = nullptr,
                          Model model = Model::Lumped) const noexcept {
        return asymbot_mass_matrix_batch(get(), int(model), n, q, M, codes);
    }
    int bias_forces_batch(std::size_t n, const double *q, const double *qd, double *h, std::uint8_t *codes = nullptr,
                          Model model = Model::Lumped) const noexcept {
        return asymbot_bias_forces_batch(get(), int(model), n, q, qd, h, codes);
    }
    int gravity_forces_batch(std::size_t n, const double *q, double *G, std::uint8_t *codes = nullptr,
                             Model model = Model::Lumped) const noexcept {
        return asymbot_gravity_forces_batch(get(), int(model), n, q, G, codes);
    }
    int dynamics_terms_batch(std::size_t n, const double *q, const double *qd, double *M, double *h,
                             std::uint8_t *codes = nullptr, Model model = Model::Lumped) const noexcept {
        return asymbot_dynamics_terms_batch(get(), int(model), n, q, qd, M, h, codes);
    }
    int inverse_dynamics_derivatives_batch(std::size_t n, const double *q, const double *qd, const double *qdd,
                                           double *dtau_dq, double *dtau_dqd, double *dtau_dqdd,
                                           std::uint8_t *codes = nullptr, Model model = Model::Lumped) const noexcept {
        return asymbot_inverse_dynamics_derivatives_batch(get(), int(model), n, q, qd, qdd, dtau_dq, dtau_dqd, dtau_dqdd, codes);
    }
    int forward_dynamics_derivatives_batch(std::size_t n, const double *q, const double *qd, const double *tau,
                                           double *dqdd_dq, double *dqdd_dqd, double *dqdd_dtau,
                                           std::uint8_t *codes = nullptr, Model model = Model::Lumped) const noexcept {
        return asymbot_forward_dynamics_derivatives_batch(get(), int(model), n, q, qd, tau, dqdd_dq, dqdd_dqd, dqdd_dtau, codes);
    }

#ifdef ASYMBOT_HAS_EIGEN
    // -- Eigen: the throwing calls on Eigen vectors (any expression of 3 values) -----------

    template <class D> Eigen::Vector3d forward_kinematics(const Eigen::MatrixBase<D> &q) const { return vec(forward_kinematics(arr(q))); }
    template <class D> Eigen::Vector3d inverse_kinematics(const Eigen::MatrixBase<D> &x) const { return vec(inverse_kinematics(arr(x))); }
    template <class D> Eigen::Matrix3d task_jacobian(const Eigen::MatrixBase<D> &q) const { return mat(task_jacobian(arr(q))); }
    template <class D, class E> Eigen::Vector3d joint_rates(const Eigen::MatrixBase<D> &q, const Eigen::MatrixBase<E> &xd) const {
        return vec(joint_rates(arr(q), arr(xd)));
    }
    template <class D, class E, class F>
    Eigen::Vector3d inverse_dynamics(const Eigen::MatrixBase<D> &q, const Eigen::MatrixBase<E> &qd, const Eigen::MatrixBase<F> &qdd,
                                     Model model = Model::Lumped) const {
        return vec(inverse_dynamics(arr(q), arr(qd), arr(qdd), model));
    }
    template <class D, class E, class F>
    Eigen::Vector3d forward_dynamics(const Eigen::MatrixBase<D> &q, const Eigen::MatrixBase<E> &qd, const Eigen::MatrixBase<F> &tau,
                                     Model model = Model::Lumped) const {
        return vec(forward_dynamics(arr(q), arr(qd), arr(tau), model));
    }
    template <class D> Eigen::Matrix3d mass_matrix(const Eigen::MatrixBase<D> &q, Model model = Model::Lumped) const {
        return mat(mass_matrix(arr(q), model));
    }
    template <class D, class E>
    Eigen::Vector3d bias_forces(const Eigen::MatrixBase<D> &q, const Eigen::MatrixBase<E> &qd, Model model = Model::Lumped) const {
        return vec(bias_forces(arr(q), arr(qd), model));
    }
    template <class D> Eigen::Vector3d gravity_forces(const Eigen::MatrixBase<D> &q, Model model = Model::Lumped) const {
        return vec(gravity_forces(arr(q), model));
    }

    /// The 3 values of an Eigen vector.
    template <class D> static Vec3 arr(const Eigen::MatrixBase<D> &v) {
        static_assert(D::SizeAtCompileTime == 3 || D::SizeAtCompileTime == Eigen::Dynamic, "a vector of 3 values");
        if (v.size() != 3) throw std::invalid_argument("asymbot: a vector of 3 values expected");
        return {v(0), v(1), v(2)};
    }
    /// An Eigen vector of 3 values.
    static Eigen::Vector3d vec(const Vec3 &v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
    /// An Eigen matrix of a row-major one.
    static Eigen::Matrix3d mat(const Mat3 &m) { return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data()); }
#endif

private:
    explicit Mechanism(AsymbotMechanism *m) noexcept : m_(m) {}
    static AsymbotMechanism *make(const AsymbotParams *p) {
        int status = 0;
        return detail::made(asymbot_mechanism_new(p, &status), status);
    }
    /// The output of the noexcept call `f`, or its Error.
    template <class T, class F> static T out1(F f) {
        T out{};
        detail::check(f(out));
        return out;
    }
    detail::Owner<AsymbotMechanism, asymbot_mechanism_free> m_;
};

/// Computed-torque control tau = M(q)(qdd_d + Kd e' + Kp e) + h(q, qd), e = q_d - q, on a copy of
/// a mechanism: immutable, callable from any number of threads at once.
class ComputedTorque {
public:
    /// Gains kp (1/s^2), kd (1/s), finite and >= 0.
    ComputedTorque(const Mechanism &m, const Vec3 &kp, const Vec3 &kd, Model model = Model::Lumped)
        : c_(make(m, kp, kd, model)) {}
    /// The command for the measured (q, qd) and the desired (q_des, qd_des, qdd_des).
    Vec3 step(const Vec3 &q, const Vec3 &qd, const Vec3 &q_des, const Vec3 &qd_des, const Vec3 &qdd_des) const {
        Vec3 tau{};
        detail::check(step(q, qd, q_des, qd_des, qdd_des, tau));
        return tau;
    }
    int step(const Vec3 &q, const Vec3 &qd, const Vec3 &q_des, const Vec3 &qd_des, const Vec3 &qdd_des, Vec3 &tau) const noexcept {
        return asymbot_computed_torque_step(c_.get(), q.data(), qd.data(), q_des.data(), qd_des.data(), qdd_des.data(), tau.data());
    }

private:
    static AsymbotComputedTorque *make(const Mechanism &m, const Vec3 &kp, const Vec3 &kd, Model model) {
        int status = 0;
        return detail::made(asymbot_computed_torque_new(m.get(), int(model), kp.data(), kd.data(), &status), status);
    }
    detail::Owner<AsymbotComputedTorque, asymbot_computed_torque_free> c_;
};

/// The name of a status ("ok", "out_of_reach", ...).
inline const char *status_name(int status) noexcept { return asymbot_status_name(status); }

}  // namespace asymbot

#endif  // ASYMBOT_HPP
