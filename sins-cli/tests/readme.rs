//! Every `sins` command the README shows runs as written on the shipped data and exits 0 (inputs
//! from the repository, outputs into a scratch directory).

mod common;

use common::{repo, scratch};

/// The README's `sins …` command lines (continuation lines joined).
fn readme_commands() -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(repo("README.md")).unwrap();
    let mut commands = Vec::new();
    for block in text.split("```sh\n").skip(1) {
        let block = block.split("```").next().unwrap().replace("\\\n", " ");
        for line in block.lines().map(str::trim) {
            if let Some(rest) = line.strip_prefix("sins ") {
                commands.push(rest.split_whitespace().map(String::from).collect());
            }
        }
    }
    commands
}

#[test]
fn the_readme_commands_run_on_the_shipped_data() {
    let commands = readme_commands();
    let names: Vec<&str> = commands.iter().map(|c| c[0].as_str()).collect();
    for sub in [
        "calibrate",
        "ferraris",
        "compensate",
        "align",
        "navigate",
        "integrate",
        "convert",
    ] {
        assert!(names.contains(&sub), "the README shows `sins {sub}`");
    }
    let dir = scratch("readme");
    for args in &commands {
        // Inputs are paths in the repository; outputs (bare names) land in the scratch dir.
        let args: Vec<String> = args
            .iter()
            .map(|a| {
                if a.starts_with("sins-") && a.contains('/') {
                    repo(a).display().to_string()
                } else {
                    a.clone()
                }
            })
            .collect();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_sins"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "sins {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
