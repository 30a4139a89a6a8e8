//! The `qsrmicro` command line: parses the arguments and hands each command to
//! `qsrmicro::cli`.

use qsrmicro::cli::{self, Cmd};

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let out = match cli::parse().command {
        Cmd::Play(a) => a.run()?,
        Cmd::Bench(a) => a.run()?,
        Cmd::Merge(a) => a.run()?,
        Cmd::Units => cli::measure::units(),
        Cmd::Maps(a) => a.run()?,
        Cmd::Record(a) => a.run()?,
        Cmd::Train(a) => a.run()?,
        Cmd::Compare(a) => a.run()?,
        Cmd::Explain(a) => a.run()?,
        Cmd::Export(a) => a.run()?,
        Cmd::Dagger(a) => a.run()?,
        Cmd::Reproduce(a) => a.run()?,
        Cmd::HumanStudy(a) => a.run()?,
        Cmd::Rl(a) => a.run()?,
        Cmd::Serve(a) => a.run()?,
        Cmd::Bot(a) => a.run()?,
        Cmd::Ui(a) => a.run()?,
        Cmd::Qsrlib(a) => {
            a.run()?;
            String::new()
        }
        Cmd::C45(a) => a.run()?,
    };
    print!("{out}");
    Ok(())
}
