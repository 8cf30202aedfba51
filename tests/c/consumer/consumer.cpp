// A program using an installed asymbot.hpp: the inverse dynamics of rust/no_std_check/main.c
// (the same state, printed the same way), through the C++ header.
#include <asymbot.hpp>
#include <cstdio>

int main() {
    const asymbot::Mechanism m = asymbot::Mechanism::paper();
    const asymbot::Vec3 tau = m.inverse_dynamics({0.05, 0.7, 0.9}, {0.2, -0.5, 0.7}, {-1.0, 3.0, 2.0},
                                                 asymbot::Model::Distributed);
    std::printf("0 %a %a %a\n", tau[0], tau[1], tau[2]);
    return 0;
}
