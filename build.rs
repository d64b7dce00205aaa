//! Records the git commit the crate is built from (for `summary.json`'s
//! provenance), when it is built from a git checkout with git installed;
//! otherwise nothing, and the provenance says `null`.

fn main() {
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/index");
    let out = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output();
    if let Ok(o) = out
        && o.status.success()
    {
        let commit = String::from_utf8_lossy(&o.stdout).trim().to_string();
        if commit.len() == 40 && commit.bytes().all(|b| b.is_ascii_hexdigit()) {
            println!("cargo:rustc-env=PN_AVOID_GIT_COMMIT={commit}");
        }
    }
}
