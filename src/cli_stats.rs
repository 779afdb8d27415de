//! `harmesh stats FILE`: counts, topology and quality of a mesh file.

use std::path::PathBuf;

use clap::Args;

use crate::diag::{Error, Result};
use crate::io;
use crate::mesh::stats::MeshStats;

#[derive(Args, Debug)]
pub struct StatsArgs {
    /// The mesh file (.stl or .msh)
    pub file: PathBuf,
    /// Print JSON instead of a table
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &StatsArgs) -> Result<()> {
    let m = io::read_mesh(&a.file)?;
    let s = MeshStats::compute(&m.nodes, &m.triangles, &m.tetrahedra);
    if a.json {
        let mut v = s.to_json();
        v["file"] = serde_json::Value::String(a.file.display().to_string());
        println!(
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| Error::other(e.to_string()))?
        );
    } else {
        println!("{}", a.file.display());
        print!("{}", s.to_text());
    }
    Ok(())
}
