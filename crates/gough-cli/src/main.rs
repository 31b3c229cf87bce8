//! `gough`: certified workspace, singularity and MSFS analysis of Gough–Stewart robots.

/// `println!` that returns an error instead of panicking when stdout is closed or full.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($t)*).map_err(crate::common::stdout_error)
    }};
}

mod checkpoint;
mod common;
mod completions;
mod design;
mod design_plot;
mod figures;
#[cfg(feature = "mpi")]
mod mpi;
mod msfs;
mod orientation;
mod output;
mod paving;
mod sweep;
mod sweep_plot;
mod views;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Exit codes (documented in the README).
pub mod exit {
    /// Finished; every box decided or at eps.
    pub const OK: u8 = 0;
    /// Runtime failure (I/O, …).
    pub const FAILURE: u8 = 1;
    /// Bad input: usage, robot file, orientation, region, eps.
    pub const BAD_INPUT: u8 = 2;
    /// Finished on a budget: some boxes are Pending (results still certified).
    pub const INCOMPLETE: u8 = 3;
}

/// An MPI rank other than 0: it prints no warnings (rank 0 prints them once).
pub fn quiet_rank() -> bool {
    #[cfg(feature = "mpi")]
    return mpi::rank_size().0 != 0;
    #[cfg(not(feature = "mpi"))]
    false
}

#[derive(Parser)]
#[command(
    name = "gough",
    version,
    about = "Certified interval analysis of Gough–Stewart (6-UPS) robots: workspace, singularity loci, maximal singularity-free sphere"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Pave the constant-orientation workspace (Alg. A on the leg strokes).
    #[command(mut_arg("method", |a| a.help(paving::WORKSPACE_METHOD_HELP)))]
    Workspace(paving::PaveArgs),
    /// Pave the singularity locus det J = 0 (Alg. A on the sign of det J): inner boxes have
    /// det J > 0, outer boxes det J < 0, boundary boxes (at eps) may contain det J = 0.
    #[command(mut_arg("method", |a| a.help(paving::SINGULARITY_METHOD_HELP)))]
    #[command(mut_arg("mode", |a| a.hide(true)))]
    Singularity(paving::PaveArgs),
    /// Maximal singularity-free sphere: certified bracket (default) or the paper's Alg. B/C.
    Msfs(msfs::MsfsArgs),
    /// Orientation workspace at a point: the largest box or cone of orientations that keeps the
    /// pose in the workspace and non-singular (certified bracket, degrees).
    Orientation(orientation::OrientationArgs),
    /// Runs over a grid (or a list) of orientations: one CSV/JSON row per case, in parallel.
    Sweep {
        #[command(subcommand)]
        cmd: sweep::SweepCmd,
    },
    /// Optimum design over a family of geometries (design file): the certified best member
    /// and design maps.
    Design {
        #[command(subcommand)]
        cmd: design::DesignCmd,
    },
    /// 2D slices (SVG/PNG) of the workspace, singular boxes and MSFS.
    Plot(views::PlotArgs),
    /// 3D export (VTK or PLY) of the boundary covers and the MSFS ball.
    Export(views::ExportArgs),
    /// One offline HTML report with an interactive 3D view.
    #[command(mut_arg("eps", |a| a.help(views::REPORT_EPS_HELP)))]
    Report(views::ReportArgs),
    /// Regenerate the paper's Figs. 3-6 analogues under docs/figures/.
    Figures(figures::FiguresArgs),
    /// Robot description files.
    Robot {
        #[command(subcommand)]
        cmd: RobotCmd,
    },
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) on stdout.
    Completions(completions::CompletionsArgs),
    /// Print the man page gough(1) (roff) on stdout, or write one page per command with --dir.
    Man(completions::ManArgs),
}

#[derive(Subcommand)]
enum RobotCmd {
    /// Validate a robot file and print a summary.
    Check {
        /// Robot description (TOML).
        file: std::path::PathBuf,
    },
}

fn main() -> ExitCode {
    // MPI first (when launched by mpirun / srun): only rank 0 prints, even usage errors.
    #[cfg(feature = "mpi")]
    let mpi_env = mpi::MpiEnv::start();
    #[cfg(feature = "mpi")]
    let quiet = mpi_env.as_ref().is_some_and(mpi::MpiEnv::quiet);
    #[cfg(not(feature = "mpi"))]
    let quiet = false;
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            if !quiet {
                let _ = e.print();
            }
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(exit::BAD_INPUT));
        }
    };
    #[cfg(feature = "mpi")]
    if mpi_env.as_ref().is_some_and(mpi::MpiEnv::parallel)
        && !matches!(
            cli.cmd,
            Cmd::Workspace(_)
                | Cmd::Singularity(_)
                | Cmd::Msfs(_)
                | Cmd::Design {
                    cmd: design::DesignCmd::Optimize(_) | design::DesignCmd::Map(_)
                }
        )
    {
        if !quiet {
            eprintln!(
                "error: only `gough workspace`, `gough singularity`, `gough msfs` and `gough \
                 design optimize | map` run across MPI ranks (for now); run this command \
                 without mpirun, or with one rank"
            );
        }
        return ExitCode::from(exit::BAD_INPUT);
    }
    let r: Result<u8> = match cli.cmd {
        Cmd::Workspace(a) => paving::run(a, paving::Kind::Workspace),
        Cmd::Singularity(a) => paving::run(a, paving::Kind::Singularity),
        Cmd::Msfs(a) => msfs::run(a),
        Cmd::Orientation(a) => orientation::run(a),
        Cmd::Sweep { cmd } => sweep::run(cmd),
        Cmd::Design { cmd } => design::run(cmd),
        Cmd::Plot(a) => views::plot(a),
        Cmd::Export(a) => views::export(a),
        Cmd::Report(a) => views::report(a),
        Cmd::Figures(a) => figures::run(a),
        Cmd::Robot {
            cmd: RobotCmd::Check { file },
        } => common::robot_check(&file),
        Cmd::Completions(a) => completions::completions(&a),
        Cmd::Man(a) => completions::man(&a),
    };
    // Flush what is buffered: a full or closed stdout is an error, not a panic at exit.
    let r = r.and_then(|code| {
        use std::io::Write as _;
        std::io::stdout()
            .flush()
            .map_err(common::stdout_error)
            .map(|()| code)
    });
    match r {
        Ok(code) => ExitCode::from(code),
        Err(e) if common::is_broken_pipe(&e) => ExitCode::from(exit::FAILURE),
        Err(e) => {
            #[cfg(feature = "mpi")]
            let quiet = quiet && !mpi::armed();
            if quiet {
                return ExitCode::from(common::exit_code_for(&e));
            }
            // The chain, without causes that an outer message already quotes.
            let mut msg = String::new();
            for c in e.chain() {
                let t = c.to_string();
                if !msg.contains(&t) {
                    if !msg.is_empty() {
                        msg.push_str(": ");
                    }
                    msg.push_str(&t);
                }
            }
            eprintln!("error: {msg}");
            let code = common::exit_code_for(&e);
            // A rank that fails while the others wait for it ends the whole job.
            #[cfg(feature = "mpi")]
            if let Some(s) = &mpi_env {
                s.abort_if_armed(code);
            }
            ExitCode::from(code)
        }
    }
}
