//! The README's commands are tests: every code block of README.md and harness/README.md is run,
//! in order, in a temporary copy of the repository (the committed files; `target/` and `.venv`
//! linked from this checkout so nothing is rebuilt), with the built `harness` on PATH as an
//! installed one would be. A block that fails fails the test with its text and output.
//!
//! A comment line right before a block's fence adjusts it, and says why:
//! - `<!-- readme-test: skip: REASON -->`: not run (the two top-level commands: CI runs the test
//!   command itself, and the main job's body is run by `harness/tests/relocatable.rs`);
//! - `<!-- readme-test: file: NAME -->`: the block is a file to write (a script, a system file);
//! - `<!-- readme-test: sub: OLD => NEW -->` (repeatable, `;;`-separated after one prefix):
//!   a shortened argument for a long run, e.g. fewer seeds.
//!
//! `sh` blocks run with bash -euo pipefail, `python` blocks with the venv's Python, `toml` blocks
//! must parse. Blocks without a language are prose (trees, output) and are not run. Each skipped
//! block is listed in the test's output with its reason, and the count of skips is fixed below:
//! a new skip fails the test until it is reviewed here.

use std::path::{Path, PathBuf};
use std::process::Command;

const SKIPS_EXPECTED: usize = 1;

struct Block {
    file: String,
    line: usize,
    lang: String,
    text: String,
    skip: Option<String>,
    write_to: Option<String>,
    subs: Vec<(String, String)>,
}

fn blocks(readme: &str, text: &str) -> Vec<Block> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let Some(lang) = lines[i].strip_prefix("```") else {
            i += 1;
            continue;
        };
        let start = i;
        let mut body = String::new();
        i += 1;
        while i < lines.len() && !lines[i].starts_with("```") {
            body.push_str(lines[i]);
            body.push('\n');
            i += 1;
        }
        i += 1;
        let mut b = Block { file: readme.into(), line: start + 1, lang: lang.trim().to_string(), text: body, skip: None, write_to: None, subs: vec![] };
        if let Some(marker) = start.checked_sub(1).and_then(|j| lines[j].trim().strip_prefix("<!-- readme-test:")).and_then(|m| m.strip_suffix("-->")) {
            for part in marker.split(";;").map(str::trim) {
                if let Some(r) = part.strip_prefix("skip:") {
                    b.skip = Some(r.trim().into());
                } else if let Some(f) = part.strip_prefix("file:") {
                    b.write_to = Some(f.trim().into());
                } else if let Some(s) = part.strip_prefix("sub:") {
                    let (old, new) = s.split_once("=>").unwrap_or_else(|| panic!("{readme}:{}: sub needs OLD => NEW", start + 1));
                    b.subs.push((old.trim().into(), new.trim().into()));
                } else {
                    panic!("{readme}:{}: unknown readme-test marker part `{part}`", start + 1);
                }
            }
        }
        out.push(b);
    }
    out
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// The committed files copied into a temporary folder, with target/ and .venv linked.
fn copy_of_repository() -> tempfile::TempDir {
    let dir = tempfile::Builder::new().prefix("readme-test-").tempdir().unwrap();
    let files = Command::new("git").args(["ls-files", "-z", "--cached", "--others", "--exclude-standard"]).current_dir(repo()).output().expect("git ls-files");
    assert!(files.status.success(), "git ls-files: {}", String::from_utf8_lossy(&files.stderr));
    for name in files.stdout.split(|&b| b == 0).filter(|n| !n.is_empty()) {
        let rel = Path::new(std::str::from_utf8(name).unwrap());
        let (from, to) = (repo().join(rel), dir.path().join(rel));
        if from.is_file() {
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            std::fs::copy(&from, &to).unwrap();
        }
    }
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| repo().join("target"));
    let venv = std::env::var_os("VENV").map(PathBuf::from).unwrap_or_else(|| repo().join(".venv"));
    std::os::unix::fs::symlink(target, dir.path().join("target")).unwrap();
    std::os::unix::fs::symlink(venv, dir.path().join(".venv")).unwrap();
    dir
}

fn run_readme(readme: &str) -> Vec<String> {
    let text = std::fs::read_to_string(repo().join(readme)).unwrap();
    let copy = copy_of_repository();
    let root = copy.path();
    let path = format!("{}:{}", root.join("target/release").display(), std::env::var("PATH").unwrap_or_default());
    let mut skipped = Vec::new();
    for b in blocks(readme, &text) {
        let mut body = b.text.clone();
        for (old, new) in &b.subs {
            assert!(body.contains(old.as_str()), "{}:{}: sub `{old}` not in the block", b.file, b.line);
            body = body.replace(old.as_str(), new);
        }
        if let Some(reason) = &b.skip {
            skipped.push(format!("{}:{} not run: {reason}", b.file, b.line));
            continue;
        }
        if let Some(name) = &b.write_to {
            std::fs::write(root.join(name), &body).unwrap();
            continue;
        }
        let output = match b.lang.as_str() {
            "sh" | "bash" => Command::new("bash").args(["-euo", "pipefail", "-c", &body]).current_dir(root).env("PATH", &path).output().unwrap(),
            "python" => Command::new(root.join(".venv/bin/python")).args(["-c", &body]).current_dir(root).env("PATH", &path).output().unwrap(),
            "toml" => {
                if let Err(e) = body.parse::<toml::Table>() {
                    panic!("{}:{}: the TOML block does not parse: {e}\n{body}", b.file, b.line);
                }
                continue;
            }
            _ => continue,
        };
        assert!(
            output.status.success(),
            "{}:{}: the block failed ({})\n--- block\n{body}--- stdout\n{}--- stderr\n{}",
            b.file,
            b.line,
            output.status,
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
    }
    skipped
}

#[test]
fn every_command_in_the_readmes_runs() {
    let mut skipped = run_readme("README.md");
    skipped.extend(run_readme("harness/README.md"));
    for s in &skipped {
        println!("{s}");
    }
    assert_eq!(skipped.len(), SKIPS_EXPECTED, "the blocks not run changed: review them here\n{}", skipped.join("\n"));
}

#[test]
fn markers_are_read() {
    let md = "x\n<!-- readme-test: sub: --seeds 1024 => --seeds 4 ;; sub: a => b -->\n```sh\necho --seeds 1024 a\n```\n<!-- readme-test: skip: why -->\n```sh\nfalse\n```\n```\ntree\n```\n";
    let b = blocks("t.md", md);
    assert_eq!(b.len(), 3);
    assert_eq!(b[0].subs, vec![("--seeds 1024".to_string(), "--seeds 4".to_string()), ("a".to_string(), "b".to_string())]);
    assert_eq!((b[0].line, b[1].skip.as_deref(), b[2].lang.as_str()), (3, Some("why"), ""));
}
