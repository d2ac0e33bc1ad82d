//! Records the git commit of the build for the manifests, and whether the
//! Volve logs sit beside the repository (the e2e test that reads them is
//! ignored, with its reason, where they do not).
fn main() {
    let volve = std::path::Path::new("../../../shared/data/volve-usrop/usrop-A5-F5.csv");
    println!("cargo:rustc-check-cfg=cfg(volve_data)");
    if volve.exists() {
        println!("cargo:rustc-cfg=volve_data");
    }
    println!("cargo:rerun-if-changed=../../../shared/data/volve-usrop");
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_else(|| "unknown".to_owned());
    println!("cargo:rustc-env=DRILLSWEEP_GIT_COMMIT={commit}");
    println!("cargo:rerun-if-changed=../../.git/HEAD");
    println!("cargo:rerun-if-changed=../../.git/refs/heads");
}
