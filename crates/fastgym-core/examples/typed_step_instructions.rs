//! The pure steps of Pendulum (a float64 and a float32 torque, from a float64 state) and
//! MountainCar (Python int actions) run `n` times, for counting their instructions with
//! callgrind (the difference of two counts, `n` = 2,000 and 12,000, over 10,000 steps):
//! the float64 paths of the steps written once over `num::Real`.
//! `valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/typed_step_instructions pendulum64 2000`

use fastgym_core::envs::mountain_car::{MountainCar, State as CarState};
use fastgym_core::envs::num::{Num, Ty};
use fastgym_core::envs::pendulum::{Pendulum, State as PendulumState};
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: typed_step_instructions pendulum64|pendulum32|mountaincar STEPS";
    let n: usize = args.get(2).and_then(|n| n.parse().ok()).expect(usage);
    match args[1].as_str() {
        "pendulum64" | "pendulum32" => {
            let p = Pendulum::default();
            let ty = if args[1] == "pendulum32" { Ty::F32 } else { Ty::F64 };
            let mut s = PendulumState { th: 1.0, thdot: 0.5, ..PendulumState::default() };
            for i in 0..n {
                let u = Num::new(if i & 1 == 0 { 0.0 } else { 1.0 }, ty);
                s = black_box(&p).step(&s, black_box(u)).state;
            }
            black_box(s);
        }
        "mountaincar" => {
            let p = MountainCar::default();
            let mut s = CarState { position: -0.5, ..CarState::default() };
            for i in 0..n {
                let push = Num::new(if i & 1 == 0 { -1.0 } else { 1.0 }, Ty::PyInt);
                s = black_box(&p).step_push(&s, black_box(push)).state;
            }
            black_box(s);
        }
        _ => panic!("{usage}"),
    }
}
