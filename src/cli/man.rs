//! `man`: the man pages, generated from the clap structs.
use super::{note, write_atomic, Cli};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ManArgs {
    /// The page of this subcommand (`render`: shadelab-render(1)); default shadelab(1).
    command: Option<String>,
    /// Write every page into DIR instead: shadelab.1 and shadelab-COMMAND.1 for each subcommand.
    #[arg(long, value_name = "DIR", conflicts_with = "command")]
    dir: Option<PathBuf>,
}

/// `man`: one page on stdout, or every page into --dir.
pub fn run(args: ManArgs) -> Result<()> {
    let pages = shadelab::lab::manpage::pages(<Cli as clap::CommandFactory>::command())?;
    if let Some(dir) = args.dir {
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        for (name, page) in &pages {
            write_atomic(&dir.join(name), page)?;
        }
        note(format!("{} man pages in {}", pages.len(), dir.display()));
        return Ok(());
    }
    let want = args.command.as_ref().map_or("shadelab.1".to_string(), |c| format!("shadelab-{c}.1"));
    let Some((_, page)) = pages.iter().find(|(name, _)| *name == want) else {
        let names: Vec<&str> = pages.iter().skip(1).map(|(n, _)| &n["shadelab-".len()..n.len() - 2]).collect();
        bail!("no man page for \"{}\" (commands: {})", args.command.unwrap_or_default(), names.join(", "));
    };
    std::io::Write::write_all(&mut std::io::stdout(), page)?;
    Ok(())
}
