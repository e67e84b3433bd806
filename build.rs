//! Records the git commit of the checkout being built (when there is one) so that datasets can
//! say which code wrote them. Not a git checkout, or no git: nothing is recorded.

use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/refs/heads");
    println!("cargo:rerun-if-env-changed=ROTORFAULT_GIT_COMMIT");
    let commit = std::env::var("ROTORFAULT_GIT_COMMIT").ok().or_else(|| {
        Command::new("git")
            .args(["rev-parse", "HEAD"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .and_then(|o| String::from_utf8(o.stdout).ok())
            .map(|s| s.trim().to_string())
    });
    if let Some(c) = commit.filter(|c| !c.is_empty()) {
        println!("cargo:rustc-env=ROTORFAULT_GIT_COMMIT={c}");
    }
    // The build time for `--version` (formatted by the crate): SOURCE_DATE_EPOCH when set
    // (reproducible builds), else now.
    println!("cargo:rerun-if-env-changed=SOURCE_DATE_EPOCH");
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs())
        });
    println!("cargo:rustc-env=ROTORFAULT_BUILD_EPOCH={secs}");
}
