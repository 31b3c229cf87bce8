//! `gough completions SHELL` and `gough man`: shell completion scripts and the roff man page,
//! generated from the command-line definition (so they always match the options).

use anyhow::{Context, Result};
use clap::{Args, CommandFactory};
use std::io::Write as _;
use std::path::PathBuf;

#[derive(Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

#[derive(Args)]
pub struct ManArgs {
    /// Write gough.1 and one page per subcommand (gough-msfs.1, gough-robot-check.1, …) into
    /// this directory instead of printing gough.1 on stdout.
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
}

/// Prints the completion script of `a.shell` on stdout.
pub fn completions(a: &CompletionsArgs) -> Result<u8> {
    let mut buf = Vec::new();
    clap_complete::generate(a.shell, &mut crate::Cli::command(), "gough", &mut buf);
    print_bytes(&buf)
}

/// Prints the man page gough(1) on stdout, or writes every page into `a.dir`.
pub fn man(a: &ManArgs) -> Result<u8> {
    let cmd = crate::Cli::command();
    if let Some(dir) = &a.dir {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create directory {}", dir.display()))?;
        clap_mangen::generate_to(cmd, dir)
            .with_context(|| format!("cannot write the man pages into {}", dir.display()))?;
        outln!("man pages written to {}", dir.display())?;
        return Ok(crate::exit::OK);
    }
    let mut buf = Vec::new();
    clap_mangen::Man::new(cmd).render(&mut buf)?;
    print_bytes(&buf)
}

/// Writes `buf` to stdout; a closed or full stdout is an error, not a panic.
fn print_bytes(buf: &[u8]) -> Result<u8> {
    std::io::stdout()
        .lock()
        .write_all(buf)
        .map_err(crate::common::stdout_error)?;
    Ok(crate::exit::OK)
}
