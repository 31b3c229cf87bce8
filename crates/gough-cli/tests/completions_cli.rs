//! `gough completions SHELL` and `gough man`: generated from the command-line definition, so
//! they name every subcommand; a bad shell name is a usage error.

mod support;
use support::{code, gough, gough_in, stderr, stdout};

/// Every subcommand of `gough` (and `robot check`).
const SUBCOMMANDS: [&str; 12] = [
    "workspace",
    "singularity",
    "msfs",
    "orientation",
    "plot",
    "export",
    "report",
    "figures",
    "robot",
    "check",
    "completions",
    "man",
];

#[test]
fn bash_completion_names_every_subcommand() {
    let o = gough(&["completions", "bash"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("complete -F _gough"),
        "not a bash completion script"
    );
    for c in SUBCOMMANDS {
        assert!(s.contains(c), "the bash completion does not mention {c}");
    }
    // Options too, e.g. `gough msfs --ball-in-region`.
    assert!(s.contains("--ball-in-region") && s.contains("--region"));
}

#[test]
fn every_shell_gets_a_script() {
    for (shell, mark) in [
        ("zsh", "#compdef gough"),
        ("fish", "complete -c gough"),
        ("elvish", "edit:completion:arg-completer[gough]"),
        ("powershell", "Register-ArgumentCompleter"),
    ] {
        let o = gough(&["completions", shell]);
        assert_eq!(code(&o), 0, "{shell}: {}", stderr(&o));
        assert!(stdout(&o).contains(mark), "{shell}: no {mark:?}");
        assert!(stdout(&o).contains("msfs"), "{shell}");
    }
}

#[test]
fn a_bad_shell_name_exits_2() {
    let o = gough(&["completions", "tcsh"]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("invalid value 'tcsh'"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).is_empty());
    let o = gough(&["completions"]);
    assert_eq!(code(&o), 2);
}

#[test]
fn man_page_is_roff_with_every_command() {
    let o = gough(&["man"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.starts_with(".ie") || s.contains("\n.TH"),
        "no .TH: {s:.200}"
    );
    assert!(s.contains(".TH gough 1"), "{s:.300}");
    assert!(s.contains(".SH SUBCOMMANDS"));
    for c in SUBCOMMANDS.iter().filter(|c| **c != "check") {
        assert!(
            s.contains(&format!("gough\\-{c}(1)")),
            "the man page does not name {c}"
        );
    }
}

#[test]
fn man_dir_writes_one_page_per_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let o = gough_in(&["man", "--dir", "pages"], dir.path());
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let pages = dir.path().join("pages");
    for name in [
        "gough.1",
        "gough-msfs.1",
        "gough-robot-check.1",
        "gough-completions.1",
    ] {
        let t = std::fs::read_to_string(pages.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(t.contains(".TH"), "{name}");
    }
    let msfs = std::fs::read_to_string(pages.join("gough-msfs.1")).unwrap();
    assert!(msfs.contains("ball\\-in\\-region"), "{msfs:.400}");
}
