//! `planner-bridge`: not built yet (issue #9). It says so and exits non-zero rather than pretend.

fn main() -> std::process::ExitCode {
    eprintln!("planner-bridge: not built yet (see issue #9); nothing was started");
    std::process::ExitCode::from(2)
}
