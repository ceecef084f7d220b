//! `vision-in`: not built yet (issue #8). It says so and exits non-zero rather than pretend.

fn main() -> std::process::ExitCode {
    eprintln!("vision-in: not built yet (see issue #8); nothing was started");
    std::process::ExitCode::from(2)
}
