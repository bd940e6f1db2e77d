//! How commands that read models load them: the `--allow-external` flag.

use clap::Args as ClapArgs;
use rigpose::LoadOptions;

/// Loading options shared by every command that reads models.
#[derive(Debug, Clone, ClapArgs)]
pub struct LoadArgs {
    /// Let a model read buffers and images outside its own folder (absolute paths, file: URIs,
    /// ../ paths, symbolic links that lead out). Off by default: a model reads only itself and
    /// the files beside it.
    #[arg(long)]
    pub allow_external: bool,
}

impl LoadArgs {
    /// The library's options for these arguments.
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            allow_external: self.allow_external,
            ..LoadOptions::default()
        }
    }
}
