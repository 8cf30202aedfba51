"""The computed-torque step called from Python in the 10 kHz loop of examples/control_loop.rs and
examples/c/control_loop.c: the paper's simulation 2 (1 s) tracked by a controller on each model
(critically damped, 20 Hz) against the distributed plant (RK4, zero-order hold). Prints the
p50, p99 and maximum time of ``asymbot_rs.ComputedTorque.step`` on arrays of 3, in ns.

    python benches/bench_control_step.py
"""

from __future__ import annotations

import time

import numpy as np

import asymbot
import asymbot_rs
from asymbot.control import Gains, paper_reference, rk4_step

RATE = 10_000


def main() -> None:
    mech = asymbot.Mechanism()
    ref, duration, name = paper_reference(2)
    gains = Gains.critically_damped()
    dt = 1.0 / RATE
    tau = np.zeros(3)

    def plant(_t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The distributed model's forward dynamics under the command held (zero-order hold)."""
        return mech.forward_dynamics(q, qd, tau, "distributed")

    print(f"asymbot_rs.ComputedTorque.step at {RATE} Hz over {name} ({duration:g} s), plant: distributed, RK4")
    print("| controller model | calls | p50 [ns] | p99 [ns] | max [ns] |\n|---|---|---|---|---|")
    for model in asymbot_rs.MODELS:
        ctrl = asymbot_rs.ComputedTorque(mech, model, kp=np.asarray(gains.kp), kd=np.asarray(gains.kd))
        q, qd, _ = ref(0.0)
        times = np.empty(round(duration * RATE), dtype=np.int64)
        for i in range(times.size):
            q_des, qd_des, qdd_des = ref(i * dt)
            start = time.perf_counter_ns()
            tau = ctrl.step(q, qd, q_des, qd_des, qdd_des)
            times[i] = time.perf_counter_ns() - start
            q, qd = rk4_step(plant, 0.0, q, qd, dt)
        times.sort()
        print(f"| {model} | {times.size} | {times[times.size // 2]} | {times[times.size * 99 // 100]} | {times[-1]} |")


if __name__ == "__main__":
    main()
