//! `completions`: a shell completion script.
use super::Cli;

#[derive(clap::Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    shell: clap_complete::Shell,
}

pub fn run(args: CompletionsArgs) {
    clap_complete::generate(args.shell, &mut <Cli as clap::CommandFactory>::command(), "shadelab", &mut std::io::stdout());
}
