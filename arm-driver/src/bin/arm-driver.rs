//! `arm-driver`: not built yet (issue #6). It says so and exits non-zero rather than pretend.

fn main() -> std::process::ExitCode {
    eprintln!("arm-driver: not built yet (see issue #6); nothing was started");
    std::process::ExitCode::from(2)
}
