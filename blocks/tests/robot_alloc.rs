//! The `robot` block's tick does not allocate: a thread-local counting global
//! allocator around 1000 ticks (output + update, with contact, a handle force and
//! commanded torques) driven through `Harness`.

use nalgebra::Vector3;
use pa_graph_blocks::plant::robot::{Robot, RobotParams};
use pa_graph_engine::{BlockKind, BuildCtx, Harness};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the thread-locals may be gone while a thread shuts down.
    if COUNTING.try_with(|c| c.get()).unwrap_or(false) {
        let _ = COUNT.try_with(|n| n.set(n.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    COUNT.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(|n| n.get())
}

#[test]
fn robot_tick_does_not_allocate() {
    let ctx = BuildCtx::new(1e-3, PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    let robot = Robot::build(RobotParams::default(), &ctx).unwrap();
    let mut h = Harness::new(robot, 1e-3);
    // A table 2 mm below the tip: the tool presses into it; the person pushes sideways.
    h.set_vec3("normal", -Vector3::z())
        .set_vec3("point", Vector3::new(0.55, 0.0, 0.348))
        .set("material", &[20000.0, 100.0, 0.2, 0.01])
        .set_vec3("F_h", Vector3::new(3.0, -2.0, -5.0))
        .set("tau", &[1.0, -2.0, 0.5, 1.0, 0.2, -0.3, 0.1]);
    h.tick();
    let n = allocations_during(|| {
        h.run(1000);
    });
    assert!(h.vec3("F_contact").z > 0.0, "the test should exercise contact");
    assert_eq!(n, 0, "{n} allocations in 1000 ticks");
    // The counter works: an allocation is seen.
    assert_eq!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 16]))), 1);
}
