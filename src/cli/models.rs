//! `models`: the model registry as text, markdown or JSON.
use anyhow::Result;

#[derive(clap::Args)]
pub struct ModelsArgs {
    /// The tables of docs/models.md as markdown instead.
    #[arg(long, conflicts_with = "json")]
    markdown: bool,
    /// One JSON array instead: each model's role, name, id, summary, stress ids, keys and guards.
    #[arg(long)]
    json: bool,
}

pub fn run(args: ModelsArgs) -> Result<()> {
    let ModelsArgs { markdown, json } = args;
    if json {
        println!("{}", serde_json::to_string_pretty(&shadelab::models::table::json())?);
    } else if markdown {
        print!("{}", shadelab::models::table::markdown());
    } else {
        for m in shadelab::models::MODELS {
            let how = if m.role == shadelab::models::Role::Brdf { "model" } else { "shading" };
            println!(
                "{how} = \"{}\"  ({}; stress: {})\n    {}",
                m.name,
                m.id,
                m.stress.iter().map(|s| s.id).collect::<Vec<_>>().join(", "),
                m.summary
            );
            for k in shadelab::models::params::describe(m) {
                println!("    {k}");
            }
            println!("    {}", shadelab::models::table::sampler_line(m));
        }
    }
    Ok(())
}
