//! Every step of whole cycles of the closed loop of docs/mpc.md (`tests/support/mpc_loop.rs`:
//! horizon 20, 0.1 kg the controller does not know), for counting the instructions of a step
//! with callgrind (docs/mpc.md, "What a step costs"):
//!
//! ```text
//! cargo build --release --example mpc_instructions
//! valgrind --tool=callgrind --toggle-collect='*mpc_loop::step*' \
//!     target/release/examples/mpc_instructions [CYCLES]
//! ```
//!
//! and divide the instructions collected by the steps it prints (CYCLES cycles, default 1).

#[path = "../tests/support/adept.rs"]
mod adept;
#[path = "../tests/support/mpc_loop.rs"]
mod mpc_loop;

fn main() {
    let cycles: usize = std::env::args().nth(1).map_or(1, |a| a.parse().expect("CYCLES: a count of cycles"));
    let mut l = mpc_loop::Loop::new(20);
    let steps = cycles * l.n;
    for _ in 0..steps {
        l.period();
    }
    println!("{steps} steps");
}
