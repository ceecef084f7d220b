//! `corvid-sim`: not built yet (issue #7). It says so and exits non-zero rather than pretend.

fn main() -> std::process::ExitCode {
    eprintln!("corvid-sim: not built yet (see issue #7); nothing was started");
    std::process::ExitCode::from(2)
}
